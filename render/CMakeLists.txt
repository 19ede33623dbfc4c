# SPDX-License-Identifier: MIT
# Headless avatar renderer (OSMesa) and video/PNG output (libavcodec; PNG and the
# captions through cairo).
# No GL, OSMesa or FFmpeg type appears in a public header.
#
# signts_render_gl: the avatar mesh and its GL 1.x drawing (GlAvatar), images and
# the scene. It links no GL library: signts_render brings OSMesa, the viewer
# window (signts-view) brings libGL through GLFW. The two must not meet in one
# executable: both export the gl* entry points.
add_library(signts_render_gl STATIC
  src/avatar.cpp
  src/caption.cpp
  src/face.cpp
  src/gl_avatar.cpp
  src/gl_lights.cpp
  src/hand.cpp
  src/image.cpp
  src/mesh.cpp
  src/scene.cpp)
target_compile_features(signts_render_gl PUBLIC cxx_std_20)
target_include_directories(signts_render_gl PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(signts_render_gl PUBLIC signts::codec PRIVATE PkgConfig::CAIRO $<BUILD_INTERFACE:signts_warnings>)
signts_install_library(signts_render_gl render_gl)

add_library(signts_render
  src/frame_sink.cpp
  src/png_sinks.cpp
  src/renderer.cpp
  src/scene_file.cpp
  src/stream_renderer.cpp
  src/video_sink.cpp)
add_library(signts::render ALIAS signts_render)
target_compile_features(signts_render PUBLIC cxx_std_20)
target_include_directories(signts_render PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(signts_render PUBLIC signts::codec signts_render_gl
                      PRIVATE PkgConfig::OSMESA PkgConfig::FFMPEG $<BUILD_INTERFACE:signts_warnings>)
signts_install_library(signts_render render)
