# SPDX-License-Identifier: MIT
signts_add_test_binary(signts_live_tests
  datagram_test.cpp
  frame_source_test.cpp
  loopback_test.cpp
  loss_test.cpp
  cli_live_test.cpp
  view_test.cpp
  unit_source_test.cpp
  session_gate_test.cpp)
target_link_libraries(signts_live_tests PRIVATE signts::live signts_render_gl nlohmann_json::nlohmann_json)
# frame_source.hpp is private to live/.
target_include_directories(signts_live_tests PRIVATE ${PROJECT_SOURCE_DIR}/live/src)
add_dependencies(signts_live_tests signts)
if(TARGET signts-view)
  add_dependencies(signts_live_tests signts-view)
endif()
