// SPDX-License-Identifier: MIT
// Untrusted bytes never crash: random and mutated streams through every
// reader (packet reader, PSI, PES, demux, bitrate analyzer).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "mux_check.hpp"
#include "signts/ts/bitrate.hpp"

using namespace signts::ts;
using namespace signts::ts::test;

namespace {
// What the readers made of one input. Every outcome is checked against the
// properties a damaged input may not break: an error names where it happened,
// and whatever was produced is consistent (units in packet order, inside the
// input, rates that add up to the TS rate).
struct Outcome {
  bool opened = false;
  std::size_t units = 0;
  std::size_t packets = 0;
};

Outcome feed_everything(const std::vector<std::uint8_t>& bytes, const std::string& what) {
  Outcome o;
  MemorySource src(bytes);
  auto reader = PacketReader::open(src);
  if (!reader) {
    EXPECT_FALSE(reader.error().detail.empty()) << what;
    EXPECT_FALSE(reader.error().where.empty()) << what << ": " << reader.error().message();
    return o;
  }
  o.opened = true;
  BitrateAnalyzer a(BitrateConfig{});
  MotionDemuxer d(DemuxConfig{.pid = 0x102});
  std::vector<DemuxedUnit> out;
  for (;;) {
    auto p = reader->next();
    if (!p) {
      EXPECT_FALSE(p.error().where.empty()) << what << ": " << p.error().message();
      break;
    }
    if (*p == nullptr) break;
    ++o.packets;
    a.feed((*p)->packet(), (*p)->index);
    d.feed((*p)->packet(), (*p)->index, out);
  }
  d.finish(out);
  o.units = out.size();
  EXPECT_LE(o.packets, bytes.size() / kPacketSize) << what;
  std::uint64_t last = 0;
  for (const auto& u : out) {
    EXPECT_LE(u.first_packet_index, u.last_packet_index) << what;
    EXPECT_GE(u.first_packet_index, last) << what << ": units out of packet order";
    EXPECT_LT(u.last_packet_index, o.packets) << what;
    EXPECT_LE(u.payload.size(), (u.last_packet_index - u.first_packet_index + 1) * kPacketSize) << what;
    last = u.first_packet_index;
  }
  EXPECT_EQ(d.stats().units, out.size()) << what;
  const BitrateReport r = a.report();
  EXPECT_EQ(r.packets, o.packets) << what;
  std::uint64_t counted = 0;
  double sum = 0;
  for (const auto& pid : r.pids) {
    counted += pid.packets;
    sum += pid.avg_bps;
    EXPECT_TRUE(std::isfinite(pid.avg_bps) && pid.avg_bps >= 0) << what << " PID " << pid.pid;
    EXPECT_LE(pid.min_bps, pid.max_bps + 1e-6) << what << " PID " << pid.pid;
  }
  EXPECT_EQ(counted, o.packets) << what;
  if (r.time_base == TimeBase::Pcr) {
    EXPECT_GT(r.ts_bps, 0.0) << what;
    EXPECT_NEAR(sum, r.ts_bps, r.ts_bps * 1e-6) << what;
  } else {
    EXPECT_EQ(r.ts_bps, 0.0) << what;
  }
  return o;
}
}  // namespace

TEST(Robustness, MutatedMuxOutputGivesLocatedErrorsOrConsistentOutput) {
  auto base = run_mux(make_cbr_stream(CbrSpec{.periods = 60}), make_units(20, 25), MuxConfig{});
  ASSERT_TRUE(base);
  // The undamaged stream gives every unit back: the checks above can see units.
  EXPECT_EQ(feed_everything(base->bytes, "unmutated").units, 20u);
  std::mt19937 rng(1234);
  std::size_t units_seen = 0;
  for (int round = 0; round < 40; ++round) {
    auto b = base->bytes;
    const int flips = 1 + round * 5;
    for (int k = 0; k < flips; ++k) b[rng() % b.size()] = static_cast<std::uint8_t>(rng());
    if (round % 7 == 3) b.resize(rng() % b.size());
    units_seen += feed_everything(b, "round " + std::to_string(round)).units;
  }
  // Light damage must not lose everything: most units survive a few flipped bytes.
  EXPECT_GT(units_seen, 100u);
}

TEST(Robustness, RandomPacketsWithSyncBytesGiveConsistentReports) {
  std::mt19937 rng(99);
  for (int round = 0; round < 20; ++round) {
    std::vector<std::uint8_t> b(188 * 200);
    for (auto& x : b) x = static_cast<std::uint8_t>(rng());
    for (std::size_t i = 0; i < b.size(); i += 188) {
      b[i] = 0x47;
      b[i + 1] &= 0x1F;  // low PIDs: PAT, CAT, PMT-ish
      if (round % 2) b[i + 2] = static_cast<std::uint8_t>(rng() % 4);
    }
    const Outcome o = feed_everything(b, "round " + std::to_string(round));
    EXPECT_TRUE(o.opened) << "round " << round << ": every packet starts with a sync byte";
    EXPECT_EQ(o.packets, 200u) << "round " << round;
  }
}
