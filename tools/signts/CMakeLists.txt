# SPDX-License-Identifier: MIT
add_executable(signts
  main.cpp
  codec_options.cpp
  info_describe.cpp
  cmd_generate.cpp
  cmd_encode.cpp
  cmd_decode.cpp
  cmd_eval.cpp
  cmd_info.cpp
  # more command files are listed below by their owners (keep one line each)
)
target_include_directories(signts PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(signts PRIVATE signts::codec signts_tools_common
  # more libraries are listed below by their owners
  $<BUILD_INTERFACE:signts_warnings>)
