// SPDX-License-Identifier: MIT
#include "signts/ts/bitrate_plot.hpp"

#include <gtest/gtest.h>

using namespace signts::ts;

namespace {
WindowSample window(double t, std::vector<std::pair<std::uint16_t, double>> rates) {
  WindowSample w;
  w.span = WindowRef{t, t + 1, 0, 0};
  w.pid_bps = std::move(rates);
  return w;
}
}  // namespace

TEST(PlotCollector, KeepsAtMostMaxPointsAndFillsAbsentPidsWithZero) {
  PlotCollector c(16);
  for (int i = 0; i < 1000; ++i)
    c.add(window(i, i < 10 ? std::vector<std::pair<std::uint16_t, double>>{{0x100, 5e5}}
                           : std::vector<std::pair<std::uint16_t, double>>{{0x100, 5e5}, {0x101, 1e5}}));
  BitrateReport r;
  r.pids = {PidStats{.pid = 0x100, .kind = PidKind::Video}, PidStats{.pid = 0x101, .kind = PidKind::Motion}};
  auto s = c.series(r, {Budget{kNullPid, true, 2e5}});
  ASSERT_EQ(s.size(), 2u);
  EXPECT_LE(s[0].points.size(), 16u);
  EXPECT_GE(s[0].points.size(), 8u);
  EXPECT_NEAR(s[0].points.back().second, 5e5, 1);
  EXPECT_EQ(s[1].budget_bps, 2e5);
  EXPECT_EQ(s[1].label, "0x0101 motion");
}

TEST(BitratePlot, DrawsDeterministicPng) {
  PlotSeries s{0x100, "0x0100 video", {{0, 1e6}, {1, 2e6}, {2, 1.5e6}}, 1.8e6};
  const RgbImage a = render_bitrate_plot({s}, "TEST"), b = render_bitrate_plot({s}, "TEST");
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_EQ(a.rgb.size(), static_cast<std::size_t>(a.width * a.height * 3));
  std::size_t coloured = 0;
  for (std::size_t i = 0; i + 2 < a.rgb.size(); i += 3) coloured += a.rgb[i] == 31 && a.rgb[i + 1] == 119;
  EXPECT_GT(coloured, 500u);  // the series line and its legend are drawn
  auto png = encode_png(a);
  ASSERT_TRUE(png);
  const std::vector<std::uint8_t> magic{0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  EXPECT_TRUE(std::equal(magic.begin(), magic.end(), png->begin()));
  EXPECT_EQ(*png, *encode_png(b));
}

TEST(BitratePlot, EmptySeriesStillDrawsAxes) {
  const RgbImage a = render_bitrate_plot({}, "EMPTY");
  EXPECT_GT(a.width, 0);
  EXPECT_TRUE(encode_png(a));
}
