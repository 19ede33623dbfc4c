# SPDX-License-Identifier: MIT
add_library(signts_tools_common STATIC common/cli.cpp)
target_include_directories(signts_tools_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(signts_tools_common PUBLIC signts::core nlohmann_json::nlohmann_json
                      PRIVATE $<BUILD_INTERFACE:signts_warnings>)
add_subdirectory(signts)
