// SPDX-License-Identifier: MIT
// signts::report: the window collector, the format from the extension, and the
// chart bytes (PNG through cairo, SVG with its text) for made-up series.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "signts/core/file.hpp"
#include "signts/report/bitrate_chart.hpp"

namespace signts::report {
namespace {

ts::WindowSample window(double t, std::vector<std::pair<std::uint16_t, double>> rates) {
  ts::WindowSample w;
  w.span = ts::WindowRef{t, t + 1, 0, 0};
  w.pid_bps = std::move(rates);
  return w;
}

std::uint32_t be32(const std::vector<std::uint8_t>& b, std::size_t at) {
  return (std::uint32_t{b[at]} << 24) | (std::uint32_t{b[at + 1]} << 16) | (std::uint32_t{b[at + 2]} << 8) |
         b[at + 3];
}

ChartSeries video() {
  return {0x100, "0x0100 video", {{1, 1e6}, {2, 2e6}, {3, 1.5e6}}, 1.5e6, ts::WindowRef{1.2, 2.2, 0, 2.1e6},
          2.5e6};
}
ChartSeries motion() {
  return {0x101, "0x0101 motion", {{1, 9e4}, {2, 1.1e5}, {3, 1e5}}, 1e5, ts::WindowRef{1.5, 2.5, 9, 1.2e5},
          2e5};
}

TEST(WindowCollector, KeepsAtMostMaxPointsAndFillsAbsentPidsWithZero) {
  WindowCollector c(16);
  for (int i = 0; i < 1000; ++i)
    c.add(window(i, i < 10 ? std::vector<std::pair<std::uint16_t, double>>{{0x100, 5e5}}
                           : std::vector<std::pair<std::uint16_t, double>>{{0x100, 5e5}, {0x101, 1e5}}));
  ts::BitrateReport r;
  r.windows = 990;
  r.pids = {ts::PidStats{.pid = 0x100, .kind = ts::PidKind::Video, .avg_bps = 5e5},
            ts::PidStats{.pid = 0x101,
                         .kind = ts::PidKind::Motion,
                         .avg_bps = 9.9e4,
                         .max_bps = 1e5,
                         .max_window = ts::WindowRef{20, 21, 7, 1e5}}};
  auto s = c.series(r, {ts::Budget{ts::kNullPid, true, 2e5}});
  ASSERT_EQ(s.size(), 2u);
  EXPECT_LE(s[0].points.size(), 16u);
  EXPECT_GE(s[0].points.size(), 8u);
  EXPECT_NEAR(s[0].points.back().second, 5e5, 1);
  EXPECT_NEAR(s[1].points.front().second, 0.5e5, 0.5e5);  // the absent start counts as 0
  EXPECT_FALSE(s[0].budget_bps);
  EXPECT_EQ(s[1].budget_bps, 2e5);
  EXPECT_EQ(s[1].label, "0x0101 motion");
  EXPECT_EQ(s[1].avg_bps, 9.9e4);
  ASSERT_TRUE(s[1].peak);
  EXPECT_EQ(s[1].peak->start_s, 20);
  EXPECT_FALSE(s[0].peak);  // no window: no peak to mark
}

TEST(ChartFormat, ComesFromTheExtensionInAnyCase) {
  EXPECT_EQ(*chart_format_for("a/b.png"), ChartFormat::Png);
  EXPECT_EQ(*chart_format_for("B.PNG"), ChartFormat::Png);
  EXPECT_EQ(*chart_format_for("x.Svg"), ChartFormat::Svg);
  for (const char* bad : {"chart.jpg", "chart", "dir.png/chart", "chart.png.txt", ".svg.pdf"}) {
    auto f = chart_format_for(bad);
    ASSERT_FALSE(f) << bad;
    EXPECT_EQ(f.error().code, core::ErrorCode::InvalidArgument);
    EXPECT_NE(f.error().message().find(bad), std::string::npos) << f.error().message();
    EXPECT_NE(f.error().message().find(".png or .svg"), std::string::npos);
  }
}

TEST(BitrateChart, PngIsDeterministicSizedByTheLegendAndAntialiased) {
  auto a = draw_bitrate_chart({video(), motion()}, ChartFormat::Png);
  ASSERT_TRUE(a) << a.error().message();
  EXPECT_EQ(*a, *draw_bitrate_chart({video(), motion()}, ChartFormat::Png));
  const std::vector<std::uint8_t> magic{0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  ASSERT_GT(a->size(), 33u);
  EXPECT_TRUE(std::equal(magic.begin(), magic.end(), a->begin()));
  EXPECT_EQ(std::string(a->begin() + 12, a->begin() + 16), "IHDR");
  EXPECT_EQ(be32(*a, 16), 1000u);
  const std::uint32_t h2 = be32(*a, 20);
  auto one =
      draw_bitrate_chart({video()}, ChartFormat::Png, {.title = "T", .width = 640, .plot_height = 300});
  ASSERT_TRUE(one);
  EXPECT_EQ(be32(*one, 16), 640u);
  EXPECT_EQ(h2 - be32(*one, 20), 120u + 21u);  // 120 px less plot, one legend row less
  EXPECT_NE(*one, *a);
}

TEST(BitrateChart, SvgCarriesTitleLegendAndBudgetAsText) {
  auto svg = draw_bitrate_chart({video(), motion()}, ChartFormat::Svg, {.title = "Bitrate of <x&y>.ts"});
  ASSERT_TRUE(svg) << svg.error().message();
  const std::string s(svg->begin(), svg->end());
  EXPECT_EQ(s.rfind("<?xml", 0), 0u);
  EXPECT_NE(s.find("<title>Bitrate of &lt;x&amp;y&gt;.ts</title>"), std::string::npos) << s.substr(0, 400);
  EXPECT_NE(
      s.find("0x0101 motion: average 100.0 kbit/s, peak 120.0 kbit/s in 1.50-2.50 s, budget 200.0 kbit/s"),
      std::string::npos);
  EXPECT_NE(s.find("0x0100 video: average 1500.0 kbit/s"), std::string::npos);
  EXPECT_NE(s.find("stroke-dasharray"), std::string::npos);  // budget and average lines
  EXPECT_NE(s.find("</svg>"), std::string::npos);
}

TEST(BitrateChart, BudgetBrokenByThePeakIsSaidInTheLegend) {
  ChartSeries m = motion();
  m.budget_bps = 1.1e5;
  auto svg = draw_bitrate_chart({m}, ChartFormat::Svg);
  ASSERT_TRUE(svg);
  EXPECT_NE(std::string(svg->begin(), svg->end()).find("budget 110.0 kbit/s (peak over)"), std::string::npos);
}

TEST(BitrateChart, EmptySeriesStillDrawsAxesAndBadSizesAreRefused) {
  EXPECT_TRUE(draw_bitrate_chart({}, ChartFormat::Png));
  auto svg = draw_bitrate_chart({}, ChartFormat::Svg);
  ASSERT_TRUE(svg);
  EXPECT_NE(std::string(svg->begin(), svg->end()).find("no timed PID to show"), std::string::npos);
  EXPECT_FALSE(draw_bitrate_chart({video()}, ChartFormat::Png, {.width = 10}));
  EXPECT_FALSE(draw_bitrate_chart({video()}, ChartFormat::Png, {.plot_height = 100000}));
  ChartSeries zero{0x200, "0x0200 data", {{1, 0}, {2, 0}}, 0, std::nullopt, std::nullopt};
  EXPECT_TRUE(draw_bitrate_chart({zero, video()}, ChartFormat::Png));  // 0 on a linear axis
}

TEST(BitrateChart, WriteChoosesTheFormatAndLeavesNothingOnError) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / "signts_chart_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  ASSERT_TRUE(write_bitrate_chart((dir / "c.svg").string(), {motion()}));
  ASSERT_TRUE(write_bitrate_chart((dir / "c.png").string(), {motion()}));
  EXPECT_EQ(core::read_file((dir / "c.svg").string())->at(0), '<');
  EXPECT_EQ(core::read_file((dir / "c.png").string())->at(1), 'P');
  auto bad = write_bitrate_chart((dir / "c.gif").string(), {motion()});
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, core::ErrorCode::InvalidArgument);
  EXPECT_FALSE(write_bitrate_chart((dir / "missing" / "c.png").string(), {motion()}));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()),
            2);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace signts::report
