# SPDX-License-Identifier: MIT
# signts::report - charts of the analyses (the bitrate chart of
# `signts bitrate --plot`), drawn with cairo as PNG or SVG. The TS library
# stays free of cairo and libpng: only programs that draw charts link this.
add_library(signts_report
  src/bitrate_chart.cpp
  src/window_collector.cpp)
add_library(signts::report ALIAS signts_report)
target_compile_features(signts_report PUBLIC cxx_std_20)
target_include_directories(signts_report PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(signts_report PUBLIC signts::ts
  PRIVATE PkgConfig::CAIRO $<BUILD_INTERFACE:signts_warnings>)
signts_install_library(signts_report report)
