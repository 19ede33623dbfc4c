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
  cmd_mux.cpp
  cmd_demux.cpp
  cmd_bitrate.cpp
  cmd_render.cpp
  cmd_export.cpp
  cmd_import.cpp
  cmd_train.cpp
)
target_include_directories(signts PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(signts PRIVATE signts::codec signts_tools_common
  # more libraries are listed below by their owners
  signts::ts
  signts::render
  signts::import
  $<BUILD_INTERFACE:signts_warnings>)
