# SPDX-License-Identifier: MIT
signts_add_test_binary(signts_ts_tests
  packet_test.cpp
  packet_reader_test.cpp
  continuity_test.cpp
  pes_test.cpp
  section_test.cpp
  psi_tables_test.cpp
  bitrate_test.cpp
  mux_test.cpp
  mux_real_test.cpp
  mux_fallback_test.cpp
  mux_live_test.cpp
  carriage_test.cpp
  robustness_test.cpp
  cli_ts_test.cpp
  tr101290_test.cpp)
target_link_libraries(signts_ts_tests PRIVATE signts::ts)
