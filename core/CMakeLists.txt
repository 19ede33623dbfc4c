# SPDX-License-Identifier: MIT
add_library(signts_core
  src/crc32.cpp
  src/error.cpp
  src/file.cpp
  src/temporary_registry.cpp)
add_library(signts::core ALIAS signts_core)
target_compile_features(signts_core PUBLIC cxx_std_20)
target_include_directories(signts_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(signts_core PRIVATE $<BUILD_INTERFACE:signts_warnings>)
signts_install_library(signts_core core)
