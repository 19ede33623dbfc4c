// SPDX-License-Identifier: MIT
// A mutated input TS and a fixed motion stream -> mux_motion(). When the mux
// succeeds, nulls were replaced 1:1 (or, in MuxMode::Auto on an input without
// nulls, the motion packets inserted) and demuxing its output gives back every
// PES it says it delivered, byte for byte. The same input read from a file
// through the pinned read-ahead ring (decision 0016: records rewritten in the
// lent blocks; tiny blocks, so that records, carries and held blocks cross
// block ends) gives the same result and the same bytes. Sizes 0 mod 3
// re-sign (MuxConfig::replace_motion).
#include "fuzz_target.hpp"
#include "signts/ts/demux.hpp"
#include "signts/ts/mux.hpp"
#include "ts_file_input.hpp"

using namespace signts::ts;
using signts::core::Result;

namespace {
struct VectorSink final : PacketSink {
  std::vector<std::uint8_t> bytes;
  Result<void> write(std::span<const std::uint8_t> record) override {
    bytes.insert(bytes.end(), record.begin(), record.end());
    return {};
  }
};

std::vector<MotionUnit> fixed_units() {
  std::vector<MotionUnit> units;
  for (int i = 0; i < 4; ++i) {
    MotionUnit u;
    u.payload.assign(static_cast<std::size_t>(150 + 90 * i), static_cast<std::uint8_t>(0x30 + i));
    u.pts_offset_90k = 3600 * i;  // 25 frames/s
    units.push_back(std::move(u));
  }
  return units;
}

std::uint64_t packets_on(std::span<const std::uint8_t> ts, std::uint16_t pid) {
  MemorySource src(ts);
  auto reader = PacketReader::open(src);
  std::uint64_t n = 0;
  if (!reader) return n;
  for (auto p = reader->next(); p && *p; p = reader->next()) n += raw_pid((*p)->packet()) == pid;
  return n;
}

void check_round_trip(std::span<const std::uint8_t> input, const std::vector<std::uint8_t>& out,
                      const MuxStats& st, const std::vector<MotionUnit>& units) {
  // The PID was taken later in the input: no claim (unless it is a motion
  // stream taken out, whose packets all became null packets).
  if (packets_on(input, st.pid) != 0 && st.replaced_pids.empty()) return;
  MemorySource src(out);
  auto reader = PacketReader::open(src, st.format);
  FUZZ_CHECK(reader);
  std::vector<std::vector<std::uint8_t>> got;
  auto demuxed = demux_motion(*reader, DemuxConfig{.pid = st.pid}, [&](DemuxedUnit&& u) -> Result<void> {
    got.push_back(std::move(u.payload));
    return {};
  });
  FUZZ_CHECK(demuxed);
  FUZZ_CHECK(got.size() == st.pes_count);
  for (std::size_t i = 0; i < got.size(); ++i) FUZZ_CHECK(got[i] == units[st.units_skipped + i].payload);
}

// The input as a file, muxed through FileSource with pinned read-ahead blocks.
void check_pinned_file(std::span<const std::uint8_t> input, const MuxConfig& config,
                       const std::vector<MotionUnit>& units, const Result<MuxStats>& want,
                       const std::vector<std::uint8_t>& want_bytes) {
  signts::fuzz::ReadAheadInput file(input, 4 + input.size() % 3);
  if (file.reader() == nullptr) return;
  VectorSink sink;
  auto st = mux_motion(*file.reader(), units_from(units), sink, config);
  FUZZ_CHECK(static_cast<bool>(st) == static_cast<bool>(want));
  if (!st) {
    FUZZ_CHECK(st.error().code == want.error().code);
    return;
  }
  FUZZ_CHECK(st->packets_out == want->packets_out && st->pes_count == want->pes_count &&
             st->units_skipped == want->units_skipped && st->pid == want->pid);
  FUZZ_CHECK(sink.bytes == want_bytes);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::vector<MotionUnit> units = fixed_units();
  const auto input = signts::fuzz::bytes(data, size);
  MemorySource src(input);
  auto reader = PacketReader::open(src);
  if (!reader) return 0;
  VectorSink sink;
  MuxConfig config;
  config.truncate_at_end = true;
  // Odd sizes: MuxMode::Auto (signts mux's default), which inserts into an
  // input without null packets in its first second, or (sizes 3 mod 4, with a
  // rate announced as signts mux does) with too few to carry that rate.
  if (size % 2 == 1) config.mode = MuxMode::Auto;
  if (size % 4 == 3) config.max_bitrate_bps = 64'000;
  // Sizes 0 mod 3: re-signing (--replace-motion), which makes the packets of
  // a motion stream the PMT registers null packets and may take its PID.
  config.replace_motion = size % 3 == 0;
  auto st = mux_motion(*reader, units_from(units), sink, config);
  check_pinned_file(input, config, units, st, sink.bytes);
  if (!st) return 0;
  FUZZ_CHECK(st->mode == "replace_nulls" || (config.mode == MuxMode::Auto && st->mode == "insert"));
  FUZZ_CHECK(st->packets_out == st->packets_in + (st->mode == "insert" ? st->motion_packets : 0));
  FUZZ_CHECK(config.replace_motion || (st->replaced_pids.empty() && st->replaced_packets == 0));
  FUZZ_CHECK(sink.bytes.size() == st->packets_out * st->format.record_size);
  // Every unit is delivered, left at the end (truncate_at_end) or skipped at
  // the start (too late for the first PMT that can announce the PID).
  FUZZ_CHECK(st->units_skipped + st->pes_count + st->units_left == units.size());
  check_round_trip(input, sink.bytes, *st, units);
  return 0;
}
