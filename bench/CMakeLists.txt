# SPDX-License-Identifier: MIT
# Google Benchmark programs (SIGNTS_BUILD_BENCH=ON; `make bench`). Timings never gate CI.
function(signts_add_bench name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE benchmark::benchmark benchmark::benchmark_main
                        $<BUILD_INTERFACE:signts_warnings>)
endfunction()

signts_add_bench(signts_codec_bench codec_bench.cpp)
target_link_libraries(signts_codec_bench PRIVATE signts::codec)
# more benchmarks are added below by their owners
signts_add_bench(signts_ts_bench ts_bench.cpp)
target_link_libraries(signts_ts_bench PRIVATE signts::ts)
signts_add_bench(signts_bitrate_bench bitrate_bench.cpp)
target_link_libraries(signts_bitrate_bench PRIVATE signts::ts)
signts_add_bench(signts_render_bench render_bench.cpp)
target_link_libraries(signts_render_bench PRIVATE signts::render)
signts_add_bench(signts_codec_v23_bench codec_v23_bench.cpp)
target_link_libraries(signts_codec_v23_bench PRIVATE signts::codec)
target_include_directories(signts_codec_v23_bench PRIVATE ${PROJECT_SOURCE_DIR}/codec/src)
signts_add_bench(signts_live_bench live_bench.cpp)
target_link_libraries(signts_live_bench PRIVATE signts::live)
signts_add_bench(signts_codec_v4_bench codec_v4_bench.cpp)
target_link_libraries(signts_codec_v4_bench PRIVATE signts::codec signts::import)
target_compile_definitions(signts_codec_v4_bench PRIVATE SIGNTS_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples")
