// SPDX-License-Identifier: MIT
// The carriage rules module (signts/ts/carriage.hpp): PTS per frame, header
// cadence, v4 packing, the announced rate.
#include "signts/ts/carriage.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "signts/ts/pes.hpp"

using namespace signts::ts;

namespace {
std::vector<std::vector<std::uint8_t>> aus(std::size_t n, std::size_t size) {
  std::vector<std::vector<std::uint8_t>> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i].assign(size, static_cast<std::uint8_t>(i));
  return v;
}
std::vector<std::size_t> frames(std::size_t n, std::size_t per_au) {
  std::vector<std::size_t> f(n);
  for (std::size_t i = 0; i < n; ++i) f[i] = i * per_au;
  return f;
}
const std::vector<std::uint8_t> kHeader = {1, 0, 4, 'S', 'G', 'N', 'T'};
}  // namespace

TEST(Carriage, HeaderOncePerIntervalWithThePtsOfItsAccessUnit) {
  const auto u = carry_units(kHeader, aus(60, 50), frames(60, 1), CarriageRules{25, 1, 25, 0});
  ASSERT_EQ(u.size(), 63u);  // 60 AUs + headers before frames 0, 25, 50
  std::size_t headers = 0;
  for (std::size_t i = 0; i < u.size(); ++i) {
    if (!u[i].random_access) continue;
    ++headers;
    EXPECT_EQ(u[i].payload, kHeader);
    ASSERT_LT(i + 1, u.size());
    EXPECT_EQ(u[i].pts_offset_90k, u[i + 1].pts_offset_90k) << "a header shares its AU's PTS";
  }
  EXPECT_EQ(headers, 3u);
  EXPECT_EQ(u.back().pts_offset_90k, 59 * 3600);
  EXPECT_EQ(frame_pts_offset(1, 30000, 1001), 3003);
}

TEST(Carriage, PackingKeepsTheFirstPtsAndStaysWithinTheDelay) {
  auto u = carry_units(kHeader, aus(50, 20), frames(50, 1), CarriageRules{25, 1, 25, 120, PackMode::Whole});
  std::size_t bytes = 0;
  for (const MotionUnit& m : u) bytes += m.payload.size();
  EXPECT_EQ(bytes, 50u * 20 + 2 * kHeader.size()) << "nothing lost or added";
  EXPECT_LT(u.size(), 20u) << "40 ms units packed up to 120 ms: 4 to a PES";
  for (std::size_t i = 1; i < u.size(); ++i) EXPECT_GT(u[i].pts_offset_90k, u[i - 1].pts_offset_90k);
  EXPECT_EQ(u[0].pts_offset_90k, 0);
  EXPECT_EQ(u[1].pts_offset_90k, 4 * 3600);  // frames 0-3 (120 ms) in the first PES
  auto unpacked = carry_units(kHeader, aus(50, 20), frames(50, 1), CarriageRules{25, 1, 25, 0});
  EXPECT_EQ(unpacked.size(), 52u);
}

TEST(Carriage, AnnouncedRateIsTheSchedulePeakInUnitsOf400) {
  const auto u = carry_units(kHeader, aus(100, 400), frames(100, 1), CarriageRules{25, 1, 25, 0});
  auto r = announced_bitrate(u);
  ASSERT_TRUE(r);
  EXPECT_EQ(std::fmod(*r, 400.0), 0.0);
  // 3 packets per AU (400 + 14 bytes), 25 per second, plus a header packet each second.
  EXPECT_GE(*r, 76 * 1504.0);
  EXPECT_LE(*r, 78 * 1504.0 * 1.10 + 400);  // + 10 % of catch-up room
  EXPECT_FALSE(announced_bitrate(std::vector<MotionUnit>{}));
}

// Where v4 packing cuts (docs/format/ts-carriage.md §1.1): the fewest TS
// packets under the delay limit. 55-byte units (11 kbit/s at 25 fps): cutting
// by time alone puts four in a PES (14 + 220 bytes: two packets per 160 ms);
// three fill one packet (179 of 184 bytes: one packet per 120 ms).
TEST(Carriage, PackingCutsWhereItNeedsTheFewestPackets) {
  const auto sizes = aus(48, 55);
  auto u = carry_units(kHeader, sizes, frames(48, 1), CarriageRules{25, 1, 0, 120, PackMode::Whole});
  std::size_t packets = 0, bytes = 0;
  for (std::size_t i = 0; i < u.size(); ++i) {
    packets += pes_packet_count(u[i].payload.size());
    bytes += u[i].payload.size();
    if (i > 0) {
      EXPECT_GT(u[i].pts_offset_90k, u[i - 1].pts_offset_90k);
    }
    const std::int64_t next = i + 1 < u.size() ? u[i + 1].pts_offset_90k : 48 * 3600;
    EXPECT_LE(next - u[i].pts_offset_90k, 4 * 3600) << "a PES spans at most 120 ms of frames (" << i << ")";
  }
  EXPECT_EQ(bytes, kHeader.size() + 48 * 55u);
  // By time alone: 12 PES of four frames, two packets each.
  EXPECT_EQ(packets, 17u) << "the header and frames 0-1 (one packet), then 46 frames three or two to a PES";
  // Never more packets than cutting by time alone, on irregular sizes too.
  std::vector<std::vector<std::uint8_t>> irregular;
  for (std::size_t i = 0; i < 200; ++i) irregular.emplace_back(20 + (i * 53) % 160, 0);
  auto dp = carry_units(kHeader, irregular, frames(200, 1), CarriageRules{25, 1, 25, 120, PackMode::Whole});
  std::size_t dp_packets = 0, time_packets = 0;
  for (const MotionUnit& m : dp) dp_packets += pes_packet_count(m.payload.size());
  auto unpacked = carry_units(kHeader, irregular, frames(200, 1), CarriageRules{25, 1, 25, 0});
  for (std::size_t i = 0; i < unpacked.size();) {  // greedy by time
    std::size_t b = 0, j = i;
    for (; j < unpacked.size() && unpacked[j].pts_offset_90k - unpacked[i].pts_offset_90k <= 4 * 3600; ++j)
      b += unpacked[j].payload.size();
    time_packets += pes_packet_count(b);
    i = j;
  }
  EXPECT_LT(dp_packets, time_packets);
}

// The live packer's cut (ts-carriage.md §1.1, where to cut live): of the window's prefixes, the
// one that wastes the fewest bytes of TS payload per frame, the longer on a tie.
TEST(Carriage, LivePackTakeWastesTheFewestBytesPerFrame) {
  using W = std::vector<PackItem>;
  // 100-byte units: 1 -> 70 bytes wasted a frame, 2 -> 77, 3 -> 18, 4 -> 34.5.
  EXPECT_EQ(live_pack_take(W{{100}, {100}, {100}, {100}}, 4), 3u);
  // A header (0 frames) stays with its access unit: header + AU 40, + 2 AUs 62.
  EXPECT_EQ(live_pack_take(W{{30, true}, {100}, {100}}, 4), 2u);
  // 170 + 14 fills one packet, 170 + 184 + 14 two: no waste either way, the longer.
  EXPECT_EQ(live_pack_take(W{{170}, {184}}, 4), 2u);
  EXPECT_EQ(live_pack_take(W{{100}, {100}}, 1), 1u);                       // one frame a PES
  EXPECT_EQ(live_pack_take(W{{50000}, {20000}}, 4), 1u);                   // over kMaxPackedPayload
  EXPECT_EQ(live_pack_take(W{{100}, {100}, {100}, {100}, {100}}, 4), 3u);  // at most 4 frames looked at
  EXPECT_EQ(live_pack_take(W{{30, true}}, 4), 1u);                         // a header alone
}

// pack_units_live: what the live mux sends, cut as the units arrive. Every PES
// spans at most 120 ms of frames and starts at a header when it holds one; the
// bytes and their order are kept; it needs no more packets than cutting by time
// alone (the live rule before), and no fewer than the file path's optimum.
TEST(Carriage, LivePackingCutsAsTheUnitsArriveNearTheFewestPackets) {
  std::vector<std::vector<std::uint8_t>> irregular;
  for (std::size_t i = 0; i < 300; ++i)
    irregular.emplace_back(15 + (i * 53) % 190, static_cast<std::uint8_t>(i));
  const auto unpacked = carry_units(kHeader, irregular, frames(300, 1), CarriageRules{25, 1, 25, 0});
  auto live = unpacked;
  pack_units_live(live, 120, 25, 1, PackMode::Whole);
  auto file = unpacked;
  pack_units(file, 120);
  std::vector<std::uint8_t> all_in, all_out;
  for (const MotionUnit& u : unpacked) all_in.insert(all_in.end(), u.payload.begin(), u.payload.end());
  std::size_t live_packets = 0, file_packets = 0, time_packets = 0, next_unit = 0;
  for (std::size_t i = 0; i < live.size(); ++i) {
    all_out.insert(all_out.end(), live[i].payload.begin(), live[i].payload.end());
    live_packets += pes_packet_count(live[i].payload.size());
    const std::int64_t next = i + 1 < live.size() ? live[i + 1].pts_offset_90k : 300 * 3600;
    EXPECT_LE(next - live[i].pts_offset_90k, 4 * 3600) << "PES " << i << ": at most 4 frames";
    if (i > 0) {
      EXPECT_GT(live[i].pts_offset_90k, live[i - 1].pts_offset_90k);
    }
    // The units it holds, in order: a header only as the first.
    for (std::size_t bytes = 0; bytes < live[i].payload.size(); ++next_unit) {
      ASSERT_LT(next_unit, unpacked.size());
      EXPECT_TRUE(!unpacked[next_unit].random_access || bytes == 0)
          << "PES " << i << " holds a header after its start";
      bytes += unpacked[next_unit].payload.size();
    }
  }
  EXPECT_EQ(all_out, all_in);
  for (const MotionUnit& u : file) file_packets += pes_packet_count(u.payload.size());
  for (std::size_t i = 0; i < unpacked.size();) {  // by time: a header starts a PES, at most 4 frames
    std::size_t b = unpacked[i].payload.size(), f = !unpacked[i].random_access, j = i + 1;
    for (; j < unpacked.size() && !unpacked[j].random_access && f < 4; ++j, ++f)
      b += unpacked[j].payload.size();
    time_packets += pes_packet_count(b);
    i = j;
  }
  EXPECT_LE(live_packets, time_packets);
  EXPECT_GE(live_packets, file_packets);
  EXPECT_LT(live_packets, time_packets) << "irregular sizes: a better cut than by time exists";
}
