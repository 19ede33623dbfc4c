# SPDX-License-Identifier: MIT
signts_add_test_binary(signts_live_tests
  datagram_test.cpp
  frame_source_test.cpp
  loopback_test.cpp
  loss_test.cpp
  cli_live_test.cpp)
target_link_libraries(signts_live_tests PRIVATE signts::live)
# frame_source.hpp is private to live/.
target_include_directories(signts_live_tests PRIVATE ${PROJECT_SOURCE_DIR}/live/src)
add_dependencies(signts_live_tests signts)
