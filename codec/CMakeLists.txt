# SPDX-License-Identifier: MIT
# The motion codec library: skeleton, BoneSet, BAF files, the stream format and
# the codecs. It knows nothing about transport streams.
add_library(signts_codec
  src/baf.cpp
  src/bone_set.cpp
  src/clip.cpp
  src/codec.cpp
  src/encode_warnings.cpp
  src/evaluate.cpp
  src/generator.cpp
  src/rotation.cpp
  src/skeleton.cpp
  src/stream.cpp
  src/stream_decoder.cpp
  src/v1/v1_codec.cpp
  src/v1/v1_frame.cpp
  # more codec sources are listed below by their owners
  src/v2/v2_codec.cpp
  src/v2/v2_frame.cpp
  src/v2/v2_tables.cpp
  src/v2/v2_training.cpp
  src/v3/lzfg.cpp
  src/v3/v3_codec.cpp
  src/v4/range_coder.cpp
  src/v4/v4_decoder.cpp
  src/v4/v4_encoder.cpp
  src/v4/v4_model.cpp
  src/v4/v4_params.cpp
  src/v4/v4_rate.cpp
  )
# docs/format/v4.md §6: the v4 reconstruction is exact IEEE binary32
# arithmetic; no fused multiply-add may change it between encoder and decoder.
# The v4 coder is also the hottest code of `signts eval` and the receivers: -O3
# (inlining of the residual and range-coder paths) whatever the build type but
# Debug, and -fno-math-errno (sqrt and lround inline: errno is never read).
# Both keep IEEE semantics (no -ffast-math), so the reconstruction is the same
# bit for bit (golden vectors).
set_source_files_properties(src/v4/v4_decoder.cpp src/v4/v4_encoder.cpp src/v4/v4_model.cpp
                            PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno;$<$<NOT:$<CONFIG:Debug>>:-O3>")
set_source_files_properties(src/v4/range_coder.cpp src/v4/v4_rate.cpp
                            PROPERTIES COMPILE_OPTIONS "$<$<NOT:$<CONFIG:Debug>>:-O3>")
add_library(signts::codec ALIAS signts_codec)
target_compile_features(signts_codec PUBLIC cxx_std_20)
target_include_directories(signts_codec PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(signts_codec PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(signts_codec PUBLIC signts::core glm::glm
                      PRIVATE $<BUILD_INTERFACE:signts_warnings>)
signts_install_library(signts_codec codec)
# The version of project(), in one place: only version.cpp sees it.
target_sources(signts_codec PRIVATE src/version.cpp)
set_source_files_properties(src/version.cpp PROPERTIES
  COMPILE_DEFINITIONS "SIGNTS_VERSION=\"${PROJECT_VERSION}\"")
# The developer tool that measures v4 revision 4's initial context probabilities
# (codec/src/v4/v4_context_init.inc; scripts/v4-train-contexts.sh runs it).
if(SIGNTS_BUILD_TOOLS)
  add_executable(v4-train-contexts tools/v4_train_contexts.cpp)
  target_include_directories(v4-train-contexts PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(v4-train-contexts PRIVATE signts::codec $<BUILD_INTERFACE:signts_warnings>)
endif()
