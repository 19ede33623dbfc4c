# SPDX-License-Identifier: MIT
# The example programs, built against an installed signts:
#   cmake -S samples/cpp -B build-samples -DCMAKE_PREFIX_PATH=/where/signts/is/installed
#   cmake --build build-samples
cmake_minimum_required(VERSION 3.20)
project(signts_samples LANGUAGES CXX)
find_package(signts 0.1 CONFIG REQUIRED)

add_executable(01_encode 01_encode.cpp)
target_link_libraries(01_encode PRIVATE signts::codec signts::import)

add_executable(02_mux_to_ts 02_mux_to_ts.cpp)
target_link_libraries(02_mux_to_ts PRIVATE signts::codec signts::import signts::ts)

add_executable(03_demux_decode 03_demux_decode.cpp)
target_link_libraries(03_demux_decode PRIVATE signts::codec signts::ts)
