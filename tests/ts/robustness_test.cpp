// SPDX-License-Identifier: MIT
// Untrusted bytes never crash: random and mutated streams through every
// reader (packet reader, PSI, PES, demux, bitrate analyzer).
#include <gtest/gtest.h>

#include <random>

#include "mux_check.hpp"
#include "signts/ts/bitrate.hpp"

using namespace signts::ts;
using namespace signts::ts::test;

namespace {
void feed_everything(const std::vector<std::uint8_t>& bytes) {
  MemorySource src(bytes);
  auto reader = PacketReader::open(src);
  if (!reader) return;
  BitrateAnalyzer a(BitrateConfig{});
  MotionDemuxer d(DemuxConfig{.pid = 0x102});
  std::vector<DemuxedUnit> out;
  for (;;) {
    auto p = reader->next();
    if (!p || *p == nullptr) break;
    a.feed((*p)->packet(), (*p)->index);
    d.feed((*p)->packet(), (*p)->index, out);
  }
  d.finish(out);
  (void)a.report();
}
}  // namespace

TEST(Robustness, MutatedMuxOutputNeverCrashesAnyReader) {
  auto base = run_mux(make_cbr_stream(CbrSpec{.periods = 60}), make_units(20, 25), MuxConfig{});
  ASSERT_TRUE(base);
  std::mt19937 rng(1234);
  for (int round = 0; round < 40; ++round) {
    auto b = base->bytes;
    const int flips = 1 + round * 5;
    for (int k = 0; k < flips; ++k) b[rng() % b.size()] = static_cast<std::uint8_t>(rng());
    if (round % 7 == 3) b.resize(rng() % b.size());
    feed_everything(b);
  }
  SUCCEED();
}

TEST(Robustness, RandomPacketsWithSyncBytesNeverCrash) {
  std::mt19937 rng(99);
  for (int round = 0; round < 20; ++round) {
    std::vector<std::uint8_t> b(188 * 200);
    for (auto& x : b) x = static_cast<std::uint8_t>(rng());
    for (std::size_t i = 0; i < b.size(); i += 188) {
      b[i] = 0x47;
      b[i + 1] &= 0x1F;  // low PIDs: PAT, CAT, PMT-ish
      if (round % 2) b[i + 2] = static_cast<std::uint8_t>(rng() % 4);
    }
    feed_everything(b);
  }
  SUCCEED();
}
