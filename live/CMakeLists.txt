# SPDX-License-Identifier: MIT
# Live signing over UDP: the seed's Transmitter and Receiver (docs/format/udp.md).
# Knows the codec's stream layer and sockets; nothing about TS. It uses the
# renderer's scene value types (render/include/signts/render/scene.hpp) as
# header-only types and does not link the renderer.
add_library(signts_live
  src/datagram.cpp
  src/frame_source.cpp
  src/reassembly.cpp
  src/receiver.cpp
  src/session_gate.cpp
  src/transmitter.cpp
  src/udp_socket.cpp
  src/unit_source.cpp)
add_library(signts::live ALIAS signts_live)
find_package(Threads REQUIRED)
target_compile_features(signts_live PUBLIC cxx_std_20)
target_include_directories(signts_live PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/render/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(signts_live PUBLIC signts::codec signts::ts Threads::Threads
                      PRIVATE $<BUILD_INTERFACE:signts_warnings>)
signts_install_library(signts_live live)
