// SPDX-License-Identifier: MIT
// Arbitrary bytes -> demux_motion() (packet reader, PSI, PES assembly, PTS
// unwrapping). Units come out in packet order and within the input. The same
// input read from a file through read-ahead blocks of a few hundred bytes
// gives the same units and counts.
#include <vector>

#include "fuzz_target.hpp"
#include "signts/ts/demux.hpp"
#include "ts_file_input.hpp"

using namespace signts::ts;
using signts::core::Result;

namespace {
struct Demuxed {
  bool made = false;  // the file could be made
  bool ok = false;
  std::vector<std::vector<std::uint8_t>> payloads;
  std::vector<std::int64_t> pts;
  DemuxStats stats;
};

Demuxed from_file(std::span<const std::uint8_t> input) {
  Demuxed d;
  signts::fuzz::ReadAheadInput file(input);
  if (file.reader() == nullptr) return d;
  d.made = true;
  auto stats = demux_motion(*file.reader(), DemuxConfig{}, [&](DemuxedUnit&& u) -> Result<void> {
    d.payloads.push_back(std::move(u.payload));
    d.pts.push_back(u.pts.ticks);
    return {};
  });
  d.ok = static_cast<bool>(stats);
  if (stats) d.stats = *stats;
  return d;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  MemorySource src(signts::fuzz::bytes(data, size));
  auto reader = PacketReader::open(src);
  if (!reader) return 0;
  Demuxed mem;
  std::uint64_t units = 0, last_index = 0;
  const auto packets = size / kPacketSize + 1;
  auto stats = demux_motion(*reader, DemuxConfig{}, [&](DemuxedUnit&& u) -> Result<void> {
    FUZZ_CHECK(u.first_packet_index <= u.last_packet_index);
    FUZZ_CHECK(u.last_packet_index < packets);
    // Each PES's units after the last PES's; a unit a split PES finished
    // (continued) began in an earlier PES and ends in a later one.
    if (u.continued) {
      FUZZ_CHECK(units == 0 || u.last_packet_index > last_index);
    } else {
      FUZZ_CHECK(units == 0 || u.first_packet_index > last_index);
      last_index = u.last_packet_index;
    }
    FUZZ_CHECK(u.payload.size() <= 3 + 65535);  // a PES payload, or one unit (type, length, payload)
    ++units;
    mem.payloads.push_back(u.payload);
    mem.pts.push_back(u.pts.ticks);
    return {};
  });
  if (stats) {
    FUZZ_CHECK(stats->units == units);
    FUZZ_CHECK(stats->pid_packets <= stats->packets_in);
  }
  const Demuxed file = from_file(signts::fuzz::bytes(data, size));
  if (file.made) {
    FUZZ_CHECK(file.ok == static_cast<bool>(stats));
    FUZZ_CHECK(file.payloads == mem.payloads && file.pts == mem.pts);
    if (stats)
      FUZZ_CHECK(file.stats.packets_in == stats->packets_in && file.stats.pid_packets == stats->pid_packets &&
                 file.stats.cc_errors == stats->cc_errors && file.stats.pes_dropped == stats->pes_dropped);
  }
  return 0;
}
