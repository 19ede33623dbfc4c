# SPDX-License-Identifier: MIT
# Fuzz targets (docs/design/fuzzing.md). One <target>_fuzz.cpp per untrusted
# entry point, each linked two ways:
#  - normal build (any compiler): with regression_main.cpp as fuzz_replay_<target>,
#    registered as the ctest tests fuzz_replay.<target> (every corpus file once)
#    and fuzz_bounded.<target> (the same under `ulimit -v`, item 4 of issue 11);
#  - SIGNTS_BUILD_FUZZERS=ON (clang; `make fuzz`): with libFuzzer as <target>_fuzz.
option(SIGNTS_BUILD_FUZZERS "Build libFuzzer targets (clang only; see make fuzz)" OFF)

set(SIGNTS_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
# Address-space limit of the fuzz_bounded tests, KiB. The replay itself needs
# about 30 MiB; a reader that trusts a hostile count asks for far more.
set(SIGNTS_FUZZ_AS_LIMIT_KB 262144)
# Codecs with a .sgn decoder target sgn_v<N> (codec_id N, corpus/sgn_v<N>/).
# A new codec adds its id here and a seed corpus directory.
set(SIGNTS_FUZZ_CODECS 1 2 3 4)

# signts_add_fuzz_target(<target> SOURCE <file> LIBS <libs...> [DEFINES <defs...>])
function(signts_add_fuzz_target target)
  cmake_parse_arguments(F "" "SOURCE" "LIBS;DEFINES" ${ARGN})
  if(SIGNTS_BUILD_FUZZERS)
    set(exe ${target}_fuzz)
    add_executable(${exe} ${F_SOURCE})
    target_compile_options(${exe} PRIVATE -fsanitize=fuzzer)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    set(exe fuzz_replay_${target})
    add_executable(${exe} ${F_SOURCE} regression_main.cpp)
    target_link_libraries(${exe} PRIVATE $<BUILD_INTERFACE:signts_warnings>)
  endif()
  target_link_libraries(${exe} PRIVATE ${F_LIBS})
  target_compile_definitions(${exe} PRIVATE ${F_DEFINES})
  set(dir ${SIGNTS_FUZZ_CORPUS}/${target})
  if(SIGNTS_BUILD_FUZZERS)
    # libFuzzer runs the given files once and exits.
    add_test(NAME fuzz_replay.${target} COMMAND ${exe} -runs=0 ${dir})
  else()
    add_test(NAME fuzz_replay.${target} COMMAND ${exe} ${dir})
    # ASan reserves terabytes of address space, so ulimit -v is for plain builds.
    if(NOT SIGNTS_SANITIZE MATCHES "address")
      add_test(NAME fuzz_bounded.${target}
               COMMAND sh -c "ulimit -v ${SIGNTS_FUZZ_AS_LIMIT_KB} && exec \"$0\" \"$1\""
                       $<TARGET_FILE:${exe}> ${dir})
      set_tests_properties(fuzz_bounded.${target} PROPERTIES LABELS "fuzz-regression" TIMEOUT 120)
    endif()
  endif()
  set_tests_properties(fuzz_replay.${target} PROPERTIES LABELS "fuzz-regression" TIMEOUT 120)
endfunction()

if(TARGET signts_ts)  # areas left out with SIGNTS_SKIP_AREAS have no targets
  foreach(t ts_psi pes_assembler motion_demux mux bitrate)
    signts_add_fuzz_target(${t} SOURCE ${t}_fuzz.cpp LIBS signts::ts)
  endforeach()
endif()
foreach(t baf tables_file)
  signts_add_fuzz_target(${t} SOURCE ${t}_fuzz.cpp LIBS signts::codec)
endforeach()
foreach(n ${SIGNTS_FUZZ_CODECS})
  signts_add_fuzz_target(sgn_v${n} SOURCE sgn_decode_fuzz.cpp LIBS signts::codec DEFINES SIGNTS_FUZZ_CODEC=${n})
endforeach()
if(TARGET signts_import)
  foreach(t bvh pose keypoint_json import)
    signts_add_fuzz_target(${t} SOURCE ${t}_fuzz.cpp LIBS signts::import)
  endforeach()
endif()
