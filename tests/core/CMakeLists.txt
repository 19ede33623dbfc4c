# SPDX-License-Identifier: MIT
signts_add_test_binary(signts_core_tests
  bit_io_test.cpp
  crc32_test.cpp
  error_test.cpp
  file_test.cpp)
target_link_libraries(signts_core_tests PRIVATE signts::core)
