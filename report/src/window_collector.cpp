// SPDX-License-Identifier: MIT
// Per-PID series of the tumbling windows, bounded in memory.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <string>

#include "signts/report/bitrate_chart.hpp"

namespace signts::report {

WindowCollector::WindowCollector(std::size_t max_points)
    : max_points_(std::max<std::size_t>(2, max_points)) {}

void WindowCollector::add(const ts::WindowSample& w) {
  for (const auto& [pid, bps] : w.pid_bps)
    if (std::none_of(pids_.begin(), pids_.end(), [p = pid](const auto& e) { return e.first == p; }))
      pids_.emplace_back(pid, Acc{});
  for (auto& [pid, acc] : pids_) {
    double v = 0;  // a PID absent from the window had no packets in it
    for (const auto& [p, bps] : w.pid_bps)
      if (p == pid) v = bps;
    acc.t += (w.span.start_s + w.span.end_s) / 2;  // a window's rate is shown at its middle
    acc.v += v;
    if (++acc.pending < acc.merge) continue;
    acc.points.emplace_back(acc.t / static_cast<double>(acc.pending),
                            acc.v / static_cast<double>(acc.pending));
    acc.t = acc.v = 0;
    acc.pending = 0;
    if (acc.points.size() < max_points_) continue;
    for (std::size_t i = 0; i + 1 < acc.points.size(); i += 2)  // halve: merge neighbours
      acc.points[i / 2] = {(acc.points[i].first + acc.points[i + 1].first) / 2,
                           (acc.points[i].second + acc.points[i + 1].second) / 2};
    acc.points.resize(acc.points.size() / 2);
    acc.merge *= 2;
  }
}

std::vector<ChartSeries> WindowCollector::series(const ts::BitrateReport& report,
                                                 const std::vector<ts::Budget>& budgets,
                                                 bool include_null) const {
  std::vector<ChartSeries> out;
  for (const auto& [pid, acc] : pids_) {
    const ts::PidStats* p = report.find(pid);
    if (p == nullptr || (pid == ts::kNullPid && !include_null) || acc.points.empty()) continue;
    ChartSeries s;
    s.pid = pid;
    char label[48];
    std::snprintf(label, sizeof label, "0x%04X %s", pid, std::string(ts::to_string(p->kind)).c_str());
    s.label = label;
    s.points = acc.points;
    s.avg_bps = p->avg_bps;
    if (report.windows > 0 && p->max_window.end_s > p->max_window.start_s) s.peak = p->max_window;
    for (const ts::Budget& b : budgets)
      if (b.motion ? p->kind == ts::PidKind::Motion : b.pid == pid) s.budget_bps = b.bps;
    out.push_back(std::move(s));
  }
  std::sort(out.begin(), out.end(), [](const ChartSeries& a, const ChartSeries& b) { return a.pid < b.pid; });
  return out;
}

// Here, not in bitrate_chart.cpp: a program that only checks the name
// (the signts binary) does not pull in cairo.
core::Result<ChartFormat> chart_format_for(std::string_view path) {
  const std::size_t dot = path.rfind('.');
  const std::size_t slash = path.find_last_of("/\\");
  std::string ext;
  if (dot != std::string_view::npos && (slash == std::string_view::npos || dot > slash))
    for (char c : path.substr(dot)) ext += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".png") return ChartFormat::Png;
  if (ext == ".svg") return ChartFormat::Svg;
  return core::Error(core::ErrorCode::InvalidArgument,
                     std::string(path) + ": a chart is written as .png or .svg, chosen by the extension (" +
                         (ext.empty() ? std::string("none") : "'" + ext + "'") + " given)");
}

}  // namespace signts::report
