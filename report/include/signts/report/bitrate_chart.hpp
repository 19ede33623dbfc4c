// SPDX-License-Identifier: MIT
#pragma once
// The bitrate chart of `signts bitrate --plot` (docs/tools/bitrate.md), drawn
// with cairo: real fonts, antialiasing, PNG or SVG. The numbers come from the
// TS library's public report (signts/ts/bitrate.hpp): the tumbling windows an
// analysis streams out (WindowSample) and the per-PID statistics of its
// BitrateReport (average, peak sliding window, budgets). No cairo type appears
// here, so users of signts::report need no cairo headers.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "signts/core/result.hpp"
#include "signts/ts/bitrate.hpp"

namespace signts::report {

enum class ChartFormat : std::uint8_t { Png, Svg };

/// The format a file name asks for: ".png" or ".svg", any case. Errors:
/// InvalidArgument naming the extension and the two that are accepted.
core::Result<ChartFormat> chart_format_for(std::string_view path);

/// One PID on the chart.
struct ChartSeries {
  std::uint16_t pid = 0;
  std::string label;                              ///< e.g. "0x0100 video"
  std::vector<std::pair<double, double>> points;  ///< (middle of the window s, bit/s), in time order
  double avg_bps = 0;                             ///< PidStats::avg_bps
  std::optional<ts::WindowRef> peak;              ///< PidStats::max_window (sliding), if any window was timed
  std::optional<double> budget_bps;               ///< the budget that applies to the PID
};

/// Collects the tumbling windows of an analysis (the WindowSink of
/// ts::analyze_bitrate) into per-PID series of at most `max_points` points:
/// when full, neighbouring points are merged pairwise, so memory stays bounded
/// for any input length.
class WindowCollector {
 public:
  explicit WindowCollector(std::size_t max_points = 2000);
  void add(const ts::WindowSample& w);
  /// Series for the PIDs of `report` in PID order, each with its average, peak
  /// window and budget. The null PID only with `include_null`.
  std::vector<ChartSeries> series(const ts::BitrateReport& report, const std::vector<ts::Budget>& budgets,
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
};

struct ChartOptions {
  std::string title = "Bitrate";
  int width = 1000;                  ///< pixels (PNG) or points (SVG)
  int plot_height = 420;             ///< the plot area and its axes; the legend adds a row per series
  std::string font = "DejaVu Sans";  ///< fontconfig family; fontconfig substitutes when it is missing
};

/// How the rate axis is scaled: linear, or logarithmic when the averages on
/// the chart differ by more than `kLogAxisRatio` (a 200 kbit/s motion PID
/// beside a 10 Mbit/s video PID would otherwise lie flat on the time axis).
inline constexpr double kLogAxisRatio = 20.0;

/// The chart as file bytes. The same series and options give the same bytes.
/// Errors: InvalidArgument (a size out of 200..8000), Io (cairo failed).
core::Result<std::vector<std::uint8_t>> draw_bitrate_chart(const std::vector<ChartSeries>& series,
                                                           ChartFormat format,
                                                           const ChartOptions& options = {});

/// Draws the chart in the format of `path`'s extension and writes it
/// atomically. Errors: InvalidArgument (extension), Io.
core::Result<void> write_bitrate_chart(const std::string& path, const std::vector<ChartSeries>& series,
                                       const ChartOptions& options = {});

}  // namespace signts::report
