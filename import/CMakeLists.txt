# SPDX-License-Identifier: MIT
# Motion importers: BVH, .pose and OpenPose/MMPose JSON onto the 78-bone
# avatar (retargeting, keypoint fitting, gap filling, smoothing, resampling),
# and BVH export of our own skeleton. See docs/format/import.md.
add_library(signts_import
  src/bvh_reader.cpp
  src/bvh_export.cpp
  src/pose_reader.cpp
  src/pose_export.cpp
  src/json_reader.cpp
  src/rig_map.cpp
  src/rig_guess.cpp
  src/retarget.cpp
  src/keypoint_layout.cpp
  src/keypoint_fit.cpp
  src/clip_filters.cpp
  src/importer.cpp
  src/frame_math.cpp
  src/text_tokens.cpp)
add_library(signts::import ALIAS signts_import)
target_compile_features(signts_import PUBLIC cxx_std_20)
target_include_directories(signts_import PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(signts_import PUBLIC signts::codec
                      PRIVATE nlohmann_json::nlohmann_json $<BUILD_INTERFACE:signts_warnings>)
signts_install_library(signts_import import)
