# SPDX-License-Identifier: MIT
signts_add_test_binary(signts_ts_tests
  packet_test.cpp
  packet_reader_test.cpp
  read_ahead_test.cpp
  continuity_test.cpp
  pes_test.cpp
  section_test.cpp
  psi_tables_test.cpp
  bitrate_test.cpp
  pcr_timeline_test.cpp
  mux_test.cpp
  mux_real_test.cpp
  mux_fallback_test.cpp
  mux_live_test.cpp
  carriage_test.cpp
  split_carriage_test.cpp
  robustness_test.cpp
  cli_ts_test.cpp
  tr101290_test.cpp
  pacing_test.cpp
  udp_io_test.cpp
  file_output_test.cpp)
target_link_libraries(signts_ts_tests PRIVATE signts::ts signts::codec)

# Pipes and TS over UDP, real processes and sockets on 127.0.0.1 (ctest -L net).
add_executable(signts_net_tests net_io_test.cpp)
target_link_libraries(signts_net_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json signts::codec
                      $<BUILD_INTERFACE:signts_warnings>)
target_compile_definitions(signts_net_tests PRIVATE ${SIGNTS_TEST_DEFS})
target_include_directories(signts_net_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)
add_dependencies(signts_net_tests signts)
gtest_discover_tests(signts_net_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 120 LABELS net)
