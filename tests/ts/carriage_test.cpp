// SPDX-License-Identifier: MIT
// The carriage rules module (signts/ts/carriage.hpp): PTS per frame, header
// cadence, v4 packing, the announced rate.
#include "signts/ts/carriage.hpp"

#include <gtest/gtest.h>

#include <cmath>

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
  auto u = carry_units(kHeader, aus(50, 20), frames(50, 1), CarriageRules{25, 1, 25, 120});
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
  EXPECT_LE(*r, 78 * 1504.0 * 1.02 + 400);
  EXPECT_FALSE(announced_bitrate(std::vector<MotionUnit>{}));
}
