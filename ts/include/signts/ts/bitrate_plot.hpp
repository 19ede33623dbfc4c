// SPDX-License-Identifier: MIT
#pragma once
// A bitrate-over-time chart drawn into an RGB buffer (a built-in 5x7 bitmap
// font for the labels) and written as PNG with libpng. One line per PID, a
// dashed line at each budget, kbit/s on a linear axis, seconds below.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "signts/core/result.hpp"
#include "signts/ts/bitrate.hpp"

namespace signts::ts {

struct PlotSeries {
  std::uint16_t pid = 0;
  std::string label;                              ///< e.g. "0x0100 video"
  std::vector<std::pair<double, double>> points;  ///< (time s, bit/s)
  std::optional<double> budget_bps;
};

/// Collects the tumbling windows of an analysis into per-PID series with at
/// most `max_points` points each (older points are merged pairwise when full,
/// so memory stays bounded for any input length).
class PlotCollector {
 public:
  explicit PlotCollector(std::size_t max_points = 2000) : max_points_(max_points) {}
  void add(const WindowSample& w);
  /// Series for the PIDs of `report` (named from it), with budgets attached.
  std::vector<PlotSeries> series(const BitrateReport& report, const std::vector<Budget>& budgets,
                                 bool include_null = false) const;

 private:
  struct Acc {
    std::vector<std::pair<double, double>> points;
    std::size_t merge = 1;  // windows per point
    std::size_t pending = 0;
    double t = 0, v = 0;
  };
  std::size_t max_points_;
  std::vector<std::pair<std::uint16_t, Acc>> pids_;
  std::vector<double> times_;  // window end times seen (to fill zeros for absent PIDs)
};

struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  ///< width * height * 3, row-major
};

/// Draws the chart. Deterministic: the same series give the same pixels.
RgbImage render_bitrate_plot(const std::vector<PlotSeries>& series, const std::string& title,
                             int width = 1000, int height = 560);
/// PNG bytes of an image (8-bit RGB, no interlace). Errors: Io (libpng failure).
core::Result<std::vector<std::uint8_t>> encode_png(const RgbImage& image);

}  // namespace signts::ts
