// SPDX-License-Identifier: MIT
#include "signts/ts/bitrate_plot.hpp"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "bitmap_font.hpp"

namespace signts::ts {

using core::Error;
using core::ErrorCode;
using core::Result;

void PlotCollector::add(const WindowSample& w) {
  for (const auto& [pid, bps] : w.pid_bps)
    if (std::none_of(pids_.begin(), pids_.end(), [p = pid](const auto& e) { return e.first == p; }))
      pids_.emplace_back(pid, Acc{});
  for (auto& [pid, acc] : pids_) {
    double v = 0;  // a PID absent from the window had no packets in it
    for (const auto& [p, bps] : w.pid_bps)
      if (p == pid) v = bps;
    acc.t += w.span.end_s;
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

std::vector<PlotSeries> PlotCollector::series(const BitrateReport& report, const std::vector<Budget>& budgets,
                                              bool include_null) const {
  std::vector<PlotSeries> out;
  for (const auto& [pid, acc] : pids_) {
    const PidStats* p = report.find(pid);
    if (p == nullptr || (pid == kNullPid && !include_null) || acc.points.empty()) continue;
    PlotSeries s;
    s.pid = pid;
    char label[48];
    std::snprintf(label, sizeof label, "0x%04X %s", pid, std::string(to_string(p->kind)).c_str());
    s.label = label;
    s.points = acc.points;
    for (const Budget& b : budgets)
      if (b.motion ? p->kind == PidKind::Motion : b.pid == pid) s.budget_bps = b.bps;
    out.push_back(std::move(s));
  }
  std::sort(out.begin(), out.end(), [](const PlotSeries& a, const PlotSeries& b) { return a.pid < b.pid; });
  return out;
}

namespace {
struct Rgb {
  std::uint8_t r, g, b;
};
constexpr Rgb kPalette[] = {{31, 119, 180}, {214, 39, 40},   {44, 160, 44},   {255, 127, 14}, {148, 103, 189},
                            {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
constexpr Rgb kAxis{60, 60, 60}, kGrid{225, 225, 225}, kText{20, 20, 20};

class Canvas {
 public:
  Canvas(int w, int h) { img_.width = w, img_.height = h, img_.rgb.assign(std::size_t(w) * h * 3, 255); }
  void pixel(int x, int y, Rgb c) {
    if (x < 0 || y < 0 || x >= img_.width || y >= img_.height) return;
    std::uint8_t* p = &img_.rgb[(std::size_t(y) * img_.width + x) * 3];
    p[0] = c.r, p[1] = c.g, p[2] = c.b;
  }
  void line(int x0, int y0, int x1, int y1, Rgb c, int thick = 1, int dash = 0) {  // Bresenham
    const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0), sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
    int err = dx + dy, n = 0;
    for (;;) {
      if (dash == 0 || (n++ / dash) % 2 == 0)
        for (int t = 0; t < thick; ++t) pixel(x0, y0 + t, c);
      if (x0 == x1 && y0 == y1) break;
      const int e2 = 2 * err;
      if (e2 >= dy) err += dy, x0 += sx;
      if (e2 <= dx) err += dx, y0 += sy;
    }
  }
  void rect(int x0, int y0, int x1, int y1, Rgb c) {
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) pixel(x, y, c);
  }
  int text(int x, int y, const std::string& s, Rgb c, int scale = 1) {
    for (char ch : s) {
      const auto& rows = detail::glyph(ch);
      for (int r = 0; r < detail::kGlyphHeight; ++r)
        for (int col = 0; col < detail::kGlyphWidth; ++col)
          if (rows[r] & (0x10 >> col))
            rect(x + col * scale, y + r * scale, x + col * scale + scale - 1, y + r * scale + scale - 1, c);
      x += detail::kGlyphAdvance * scale;
    }
    return x;
  }
  RgbImage take() { return std::move(img_); }

 private:
  RgbImage img_;
};

// A round axis maximum: 1, 2 or 5 x 10^k at or above v.
double nice_ceiling(double v) {
  if (v <= 0) return 1;
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= v) return m * p;
  return 10 * p;
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, v >= 100 || v == std::floor(v) ? "%.0f" : "%.1f", v);
  return b;
}
}  // namespace

RgbImage render_bitrate_plot(const std::vector<PlotSeries>& series, const std::string& title, int width,
                             int height) {
  Canvas c(width, height);
  const int left = 70, right = width - 190, top = 40, bottom = height - 40;
  double tmax = 0, vmax = 0;
  for (const PlotSeries& s : series) {
    for (const auto& [t, v] : s.points) tmax = std::max(tmax, t), vmax = std::max(vmax, v);
    if (s.budget_bps) vmax = std::max(vmax, *s.budget_bps);
  }
  tmax = nice_ceiling(tmax);
  vmax = nice_ceiling(vmax * 1.05 / 1000) * 1000;  // kbit/s axis
  auto X = [&](double t) { return left + static_cast<int>(std::lround((right - left) * t / tmax)); };
  auto Y = [&](double v) { return bottom - static_cast<int>(std::lround((bottom - top) * v / vmax)); };
  c.text(left, 12, title, kText, 2);
  for (int k = 0; k <= 5; ++k) {  // grid and labels
    const double v = vmax * k / 5, t = tmax * k / 5;
    c.line(left, Y(v), right, Y(v), kGrid);
    c.line(X(t), top, X(t), bottom, kGrid);
    const std::string vl = fmt(v / 1000);
    c.text(left - 8 - 6 * static_cast<int>(vl.size()), Y(v) - 3, vl, kText);
    c.text(X(t) - 3 * static_cast<int>(fmt(t).size()), bottom + 8, fmt(t), kText);
  }
  c.line(left, top, left, bottom, kAxis);
  c.line(left, bottom, right, bottom, kAxis);
  c.text(8, top - 14, "KBIT/S", kText);
  c.text((left + right) / 2 - 40, bottom + 24, "TIME (S)", kText);
  for (std::size_t i = 0; i < series.size(); ++i) {
    const PlotSeries& s = series[i];
    const Rgb col = kPalette[i % std::size(kPalette)];
    for (std::size_t k = 1; k < s.points.size(); ++k)
      c.line(X(s.points[k - 1].first), Y(s.points[k - 1].second), X(s.points[k].first), Y(s.points[k].second),
             col, 2);
    if (s.points.size() == 1)
      c.rect(X(s.points[0].first) - 2, Y(s.points[0].second) - 2, X(s.points[0].first) + 2,
             Y(s.points[0].second) + 2, col);
    if (s.budget_bps) c.line(left, Y(*s.budget_bps), right, Y(*s.budget_bps), col, 1, 6);
    const int ly = top + static_cast<int>(i) * 14;
    c.rect(right + 12, ly, right + 24, ly + 6, col);
    c.text(right + 30, ly, s.label + (s.budget_bps ? " (BUDGET --)" : ""), kText);
  }
  return c.take();
}

Result<std::vector<std::uint8_t>> encode_png(const RgbImage& img) {
  png_image pi{};
  pi.version = PNG_IMAGE_VERSION;
  pi.width = static_cast<png_uint_32>(img.width);
  pi.height = static_cast<png_uint_32>(img.height);
  pi.format = PNG_FORMAT_RGB;
  png_alloc_size_t size = 0;
  if (!png_image_write_to_memory(&pi, nullptr, &size, 0, img.rgb.data(), 0, nullptr))
    return core::Error(core::ErrorCode::Io, std::string("PNG encoding failed: ") + pi.message);
  std::vector<std::uint8_t> out(size);
  if (!png_image_write_to_memory(&pi, out.data(), &size, 0, img.rgb.data(), 0, nullptr))
    return core::Error(core::ErrorCode::Io, std::string("PNG encoding failed: ") + pi.message);
  out.resize(size);
  return out;
}

}  // namespace signts::ts
