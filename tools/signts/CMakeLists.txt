# SPDX-License-Identifier: MIT
add_executable(signts
  main.cpp
  cmd_generate.cpp
  # more command files are listed below by their owners (keep one line each)
)
target_include_directories(signts PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(signts PRIVATE signts::codec signts_tools_common
  # more libraries are listed below by their owners
  $<BUILD_INTERFACE:signts_warnings>)
