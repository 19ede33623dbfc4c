# SPDX-License-Identifier: MIT
# Headless avatar renderer (OSMesa) and video/PNG output (libavcodec, libpng).
# No GL, OSMesa or FFmpeg type appears in a public header.
add_library(signts_render
  src/avatar.cpp
  src/face.cpp
  src/font.cpp
  src/frame_sink.cpp
  src/gl_lights.cpp
  src/hand.cpp
  src/image.cpp
  src/mesh.cpp
  src/png_sinks.cpp
  src/renderer.cpp
  src/scene.cpp
  src/scene_file.cpp
  src/stream_renderer.cpp
  src/video_sink.cpp)
add_library(signts::render ALIAS signts_render)
target_compile_features(signts_render PUBLIC cxx_std_20)
target_include_directories(signts_render PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(signts_render PUBLIC signts::codec
                      PRIVATE PkgConfig::OSMESA PkgConfig::FFMPEG PNG::PNG $<BUILD_INTERFACE:signts_warnings>)
signts_install_library(signts_render render)
