# SPDX-License-Identifier: MIT
if(NOT TARGET signts_render)  # SIGNTS_BUILD_RENDER=OFF
  return()
endif()
signts_add_test_binary(signts_render_tests
  cli_test.cpp
  image_test.cpp
  renderer_test.cpp
  scene_test.cpp
  sink_test.cpp)
target_link_libraries(signts_render_tests PRIVATE signts::render nlohmann_json::nlohmann_json)
# The CLI cases run the signts binary (SIGNTS_BIN).
if(TARGET signts)
  add_dependencies(signts_render_tests signts)
endif()
