# SPDX-License-Identifier: MIT
# signts::ts - MPEG-2 TS library: packets, PES, PSI (through libdvbpsi),
# timing, bitrate analysis, motion mux and demux. Knows nothing of the codec,
# and links neither libpng nor cairo (charts are in signts::report).
add_library(signts_ts
  src/transport/packet.cpp
  src/transport/packet_reader.cpp
  src/transport/read_ahead.cpp
  src/transport/continuity.cpp
  src/pes/pes_header.cpp
  src/pes/pes_packetizer.cpp
  src/pes/pes_assembler.cpp
  src/psi/section_assembler.cpp
  src/psi/descriptors.cpp
  src/psi/dvbpsi_decode.cpp
  src/psi/dvbpsi_generate.cpp
  src/psi/program_map.cpp
  src/timing/bitrate_analyzer.cpp
  src/timing/bitrate_check.cpp
  src/timing/pcr_timeline.cpp
  src/mux/pcr_clock.cpp
  src/mux/motion_scheduler.cpp
  src/mux/pmt_rewriter.cpp
  src/mux/carriage.cpp
  src/mux/mux_engine.cpp
  src/mux/mux_probe.cpp
  src/mux/mux_plan.cpp
  src/mux/mux_emit.cpp
  src/mux/mux_live.cpp
  src/io/udp.cpp
  src/io/file_output.cpp
  src/io/pacing.cpp
  src/demux/motion_demuxer.cpp)
add_library(signts::ts ALIAS signts_ts)
target_compile_features(signts_ts PUBLIC cxx_std_20)
target_include_directories(signts_ts PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
find_package(Threads REQUIRED)
target_link_libraries(signts_ts PUBLIC signts::core
  PRIVATE PkgConfig::DVBPSI Threads::Threads $<BUILD_INTERFACE:signts_warnings>)
signts_install_library(signts_ts ts)
