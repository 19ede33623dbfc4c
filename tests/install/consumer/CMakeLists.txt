# SPDX-License-Identifier: MIT
# Built by the install test against the installed package alone: a program on
# signts::ts only (its ELF is checked for libpng and cairo), and one that draws
# a chart through signts::report (cairo comes in through the package).
cmake_minimum_required(VERSION 3.20)
project(signts_consumer LANGUAGES CXX)
find_package(signts 0.1 CONFIG REQUIRED)
add_executable(ts_only ${CMAKE_CURRENT_SOURCE_DIR}/../../report/ts_only_probe.cpp)
target_link_libraries(ts_only PRIVATE signts::ts)
add_executable(chart chart.cpp)
target_link_libraries(chart PRIVATE signts::report)
