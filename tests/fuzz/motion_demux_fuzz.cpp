// SPDX-License-Identifier: MIT
// Arbitrary bytes -> demux_motion() (packet reader, PSI, PES assembly, PTS
// unwrapping). Units come out in packet order and within the input.
#include "fuzz_target.hpp"
#include "signts/ts/demux.hpp"

using namespace signts::ts;
using signts::core::Result;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  MemorySource src(signts::fuzz::bytes(data, size));
  auto reader = PacketReader::open(src);
  if (!reader) return 0;
  std::uint64_t units = 0, last_index = 0;
  const auto packets = size / kPacketSize + 1;
  auto stats = demux_motion(*reader, DemuxConfig{}, [&](DemuxedUnit&& u) -> Result<void> {
    FUZZ_CHECK(u.first_packet_index <= u.last_packet_index);
    FUZZ_CHECK(u.last_packet_index < packets);
    FUZZ_CHECK(units == 0 || u.first_packet_index > last_index);
    FUZZ_CHECK(u.payload.size() <= 65536);
    last_index = u.last_packet_index;
    ++units;
    return {};
  });
  if (stats) {
    FUZZ_CHECK(stats->units == units);
    FUZZ_CHECK(stats->pid_packets <= stats->packets_in);
  }
  return 0;
}
