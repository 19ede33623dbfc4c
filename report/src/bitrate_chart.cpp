// SPDX-License-Identifier: MIT
// The bitrate chart, drawn with cairo onto an image surface (PNG, written by
// cairo's PNG writer) or an SVG surface. Layout, top to bottom: title, plot
// (rate per window, average, budget, peak window), time axis, legend with one
// row per PID and a key to the line styles.
#include "signts/report/bitrate_chart.hpp"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <memory>

#include "signts/core/file.hpp"

namespace signts::report {
namespace {

using core::Error;
using core::ErrorCode;
using core::Result;

struct Rgb {
  double r, g, b;
};
// Tableau 10: distinguishable, also for the common colour-vision deficiencies.
constexpr Rgb kPalette[] = {{0.122, 0.467, 0.706}, {0.839, 0.153, 0.157}, {0.173, 0.627, 0.173},
                            {1.000, 0.498, 0.055}, {0.580, 0.404, 0.741}, {0.549, 0.337, 0.294},
                            {0.890, 0.467, 0.761}, {0.498, 0.498, 0.498}, {0.737, 0.741, 0.133},
                            {0.090, 0.745, 0.812}};
constexpr Rgb kText{0.10, 0.10, 0.10}, kAxis{0.30, 0.30, 0.30}, kGrid{0.88, 0.88, 0.88};

constexpr double kTitleSize = 17, kTickSize = 12, kLegendSize = 13, kRowHeight = 21;
constexpr double kLeft = 86, kRight = 28, kTop = 48, kBelowPlot = 52;

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
std::string kbit(double bps) { return fmt(bps >= 1e7 ? "%.0f" : "%.1f", bps / 1000) + " kbit/s"; }

// A round step of about range / n: 1, 2 or 5 x 10^k.
double nice_step(double range, int n) {
  if (range <= 0) return 1;
  const double raw = range / n, p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}
std::string tick_text(double v, double step) {
  return fmt(step >= 1 || v == 0 ? "%.0f" : step >= 0.1 ? "%.1f" : step >= 0.01 ? "%.2f" : "%.3g", v);
}

// The legend line of a series, shared by the drawing and the SVG description.
std::string legend_text(const ChartSeries& s) {
  std::string t = s.label + ": average " + kbit(s.avg_bps);
  if (s.peak)
    t += ", peak " + kbit(s.peak->bps) + " in " + fmt("%.2f", s.peak->start_s) + "-" +
         fmt("%.2f", s.peak->end_s) + " s";
  if (s.budget_bps) {
    t += ", budget " + kbit(*s.budget_bps);
    if (s.peak && s.peak->bps > *s.budget_bps) t += " (peak over)";
  }
  return t;
}

std::string xml_escape(std::string_view s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        if (static_cast<unsigned char>(c) >= 0x20 || c == '\n' || c == '\t') o += c;
    }
  }
  return o;
}

// The rate axis: linear from 0, or log10 between two decades.
struct RateAxis {
  bool log = false;
  double lo = 0, hi = 1, step = 1;  // bit/s; step only for linear
  double frac(double bps) const {   // 0 at the bottom, 1 at the top
    if (!log) return bps / hi;
    return (std::log10(std::max(bps, lo)) - std::log10(lo)) / (std::log10(hi) - std::log10(lo));
  }
};

RateAxis rate_axis(const std::vector<ChartSeries>& series) {
  double vmax = 0, avg_lo = 0, avg_hi = 0;
  for (const ChartSeries& s : series) {
    for (const auto& pt : s.points) vmax = std::max(vmax, pt.second);
    if (s.peak) vmax = std::max(vmax, s.peak->bps);
    if (s.budget_bps) vmax = std::max(vmax, *s.budget_bps);
    if (s.avg_bps > 0) {
      avg_lo = avg_lo == 0 ? s.avg_bps : std::min(avg_lo, s.avg_bps);
      avg_hi = std::max(avg_hi, s.avg_bps);
    }
  }
  RateAxis a;
  if (avg_lo > 0 && avg_hi / avg_lo > kLogAxisRatio) {
    a.log = true;
    double lo = avg_lo;
    for (const ChartSeries& s : series)
      if (s.budget_bps && *s.budget_bps > 0) lo = std::min(lo, *s.budget_bps);
    a.lo = std::pow(10.0, std::floor(std::log10(lo / 2)));  // room below the smallest average
    a.hi = std::pow(10.0, std::ceil(std::log10(vmax * 1.05)));
    return a;
  }
  const double top = std::max(vmax * 1.08, 1000.0);
  a.step = nice_step(top, 5);
  a.hi = std::ceil(top / a.step) * a.step;
  return a;
}

class Painter {
 public:
  explicit Painter(cairo_t* cr, const std::string& font) : cr_(cr), font_(font) {
    cairo_font_options_t* o = cairo_font_options_create();
    cairo_font_options_set_antialias(o, CAIRO_ANTIALIAS_GRAY);
    cairo_font_options_set_hint_metrics(o, CAIRO_HINT_METRICS_OFF);  // the same layout in PNG and SVG
    cairo_font_options_set_hint_style(o, CAIRO_HINT_STYLE_SLIGHT);
    cairo_set_font_options(cr_, o);
    cairo_font_options_destroy(o);
    cairo_set_antialias(cr_, CAIRO_ANTIALIAS_GRAY);
  }
  void colour(Rgb c, double alpha = 1) { cairo_set_source_rgba(cr_, c.r, c.g, c.b, alpha); }
  void font(double size, bool bold = false) {
    cairo_select_font_face(cr_, font_.c_str(), CAIRO_FONT_SLANT_NORMAL,
                           bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr_, size);
  }
  double width_of(const std::string& t) {
    cairo_text_extents_t e;
    cairo_text_extents(cr_, t.c_str(), &e);
    return e.x_advance;
  }
  // align: 0 left, 0.5 centre, 1 right of x; y is the baseline.
  void text(double x, double y, const std::string& t, double align = 0) {
    cairo_move_to(cr_, x - align * width_of(t), y);
    cairo_show_text(cr_, t.c_str());
  }
  void line(double x0, double y0, double x1, double y1, double width,
            std::initializer_list<double> dash = {}) {
    cairo_set_line_width(cr_, width);
    cairo_set_dash(cr_, dash.begin(), static_cast<int>(dash.size()), 0);
    cairo_move_to(cr_, x0, y0);
    cairo_line_to(cr_, x1, y1);
    cairo_stroke(cr_);
    cairo_set_dash(cr_, nullptr, 0, 0);
  }
  void rect(double x, double y, double w, double h) {
    cairo_rectangle(cr_, x, y, w, h);
    cairo_fill(cr_);
  }
  void dot(double x, double y, double r) {
    cairo_arc(cr_, x, y, r, 0, 2 * M_PI);
    cairo_fill(cr_);
  }
  cairo_t* cr() { return cr_; }

 private:
  cairo_t* cr_;
  std::string font_;
};

int total_height(const std::vector<ChartSeries>& series, const ChartOptions& o) {
  return static_cast<int>(kTop + o.plot_height + kBelowPlot + kRowHeight * (series.size() + 1) + 14);
}

void draw(cairo_t* cr, const std::vector<ChartSeries>& series, const ChartOptions& o) {
  Painter p(cr, o.font);
  const double width = o.width, x0 = kLeft, x1 = width - kRight, y0 = kTop, y1 = kTop + o.plot_height;
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);

  double tmax = 0;
  for (const ChartSeries& s : series) {
    for (const auto& pt : s.points) tmax = std::max(tmax, pt.first);
    if (s.peak) tmax = std::max(tmax, s.peak->end_s);
  }
  const double tstep = nice_step(std::max(tmax, 1.0), 8);
  tmax = std::max(tstep, std::ceil(tmax / tstep - 1e-9) * tstep);
  const RateAxis axis = rate_axis(series);
  auto X = [&](double t) { return x0 + (x1 - x0) * t / tmax; };
  auto Y = [&](double bps) { return y1 - (y1 - y0) * std::clamp(axis.frac(bps), 0.0, 1.0); };

  p.colour(kText);
  p.font(kTitleSize, true);
  p.text(x0, 30, o.title);

  // Grid, ticks and tick labels.
  p.font(kTickSize);
  std::vector<double> rate_ticks;
  if (axis.log) {
    for (double v = axis.lo; v <= axis.hi * 1.0001; v *= 10) rate_ticks.push_back(v);
  } else {
    for (double v = 0; v <= axis.hi * 1.0001; v += axis.step) rate_ticks.push_back(v);
  }
  for (double v : rate_ticks) {
    p.colour(kGrid);
    p.line(x0, Y(v), x1, Y(v), 1);
    p.colour(kText);
    p.text(x0 - 8, Y(v) + 4, tick_text(v / 1000, axis.log ? 1 : axis.step / 1000), 1);
  }
  if (axis.log)  // minor lines at 2..9 x 10^k
    for (double d = axis.lo; d < axis.hi; d *= 10)
      for (int m = 2; m <= 9; ++m) {
        p.colour(kGrid, 0.5);
        p.line(x0, Y(d * m), x1, Y(d * m), 0.6);
      }
  for (double t = 0; t <= tmax + 1e-9; t += tstep) {
    p.colour(kGrid);
    p.line(X(t), y0, X(t), y1, 1);
    p.colour(kAxis);
    p.line(X(t), y1, X(t), y1 + 5, 1);
    p.colour(kText);
    p.text(X(t), y1 + 19, tick_text(t, tstep), 0.5);
  }
  p.colour(kAxis);
  p.line(x0, y0, x0, y1, 1.2);
  p.line(x0, y1, x1, y1, 1.2);
  p.colour(kText);
  p.font(kTickSize, true);
  p.text((x0 + x1) / 2, y1 + 38, "time (s)", 0.5);
  cairo_save(cr);  // the rate label, turned
  cairo_translate(cr, 18, (y0 + y1) / 2);
  cairo_rotate(cr, -M_PI / 2);
  p.text(0, 0, axis.log ? "rate (kbit/s, log scale)" : "rate (kbit/s)", 0.5);
  cairo_restore(cr);
  if (series.empty()) {
    p.font(kLegendSize);
    p.text((x0 + x1) / 2, (y0 + y1) / 2, "no timed PID to show", 0.5);
  }

  // The series, clipped to the plot area.
  cairo_save(cr);
  cairo_rectangle(cr, x0, y0 - 1, x1 - x0, y1 - y0 + 2);
  cairo_clip(cr);
  for (std::size_t i = 0; i < series.size(); ++i) {  // peak windows first, under every line
    const ChartSeries& s = series[i];
    if (!s.peak) continue;  // a translucent bar at the peak rate, as wide as the window
    const double py = Y(s.peak->bps);
    p.colour(kPalette[i % std::size(kPalette)], 0.28);
    p.rect(X(s.peak->start_s), py - 4, std::max(2.0, X(s.peak->end_s) - X(s.peak->start_s)), 8);
    p.colour(kPalette[i % std::size(kPalette)], 0.8);
    p.line(X(s.peak->start_s), py - 6, X(s.peak->start_s), py + 6, 1.2);
    p.line(X(s.peak->end_s), py - 6, X(s.peak->end_s), py + 6, 1.2);
  }
  for (std::size_t i = 0; i < series.size(); ++i) {
    const ChartSeries& s = series[i];
    const Rgb c = kPalette[i % std::size(kPalette)];
    p.colour(c);
    cairo_set_line_width(cr, 1.6);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    for (std::size_t k = 0; k < s.points.size(); ++k) {
      if (k == 0)
        cairo_move_to(cr, X(s.points[k].first), Y(s.points[k].second));
      else
        cairo_line_to(cr, X(s.points[k].first), Y(s.points[k].second));
    }
    cairo_stroke(cr);
    if (s.points.size() == 1) p.dot(X(s.points[0].first), Y(s.points[0].second), 3);
    p.line(x0, Y(s.avg_bps), x1, Y(s.avg_bps), 1.2, {2, 3});  // average: dotted
    if (s.budget_bps) {
      p.line(x0, Y(*s.budget_bps), x1, Y(*s.budget_bps), 2.2, {9, 5});  // budget: dashed
      p.font(kTickSize, true);
      p.text(x1 - 4, Y(*s.budget_bps) - 5, "budget " + kbit(*s.budget_bps), 1);
    }
    if (s.peak) {  // and a ringed dot at its rate, mid-window
      const double px = X((s.peak->start_s + s.peak->end_s) / 2), py = Y(s.peak->bps);
      p.colour({1, 1, 1});
      p.dot(px, py, 5.5);
      p.colour(c);
      p.dot(px, py, 4);
      p.font(kTickSize);
      const std::string t = "peak " + kbit(s.peak->bps);
      const bool left = px + p.width_of(t) + 10 > x1;
      p.text(left ? px - 8 : px + 8, std::max(y0 + 12, py - 7), t, left ? 1 : 0);
    }
  }
  cairo_restore(cr);

  // Legend: one row per series, then the key to the line styles.
  double y = y1 + kBelowPlot + 10;
  p.font(kLegendSize);
  for (std::size_t i = 0; i < series.size(); ++i, y += kRowHeight) {
    p.colour(kPalette[i % std::size(kPalette)]);
    p.line(x0, y - 4.5, x0 + 26, y - 4.5, 3);
    p.colour(kText);
    p.text(x0 + 34, y, legend_text(series[i]));
  }
  p.font(kTickSize);
  double kx = x0;
  auto key = [&](const std::string& t, auto&& symbol) {
    p.colour(kAxis);
    symbol(kx, y - 4);
    p.colour(kText);
    p.text(kx + 30, y, t);
    kx += 30 + p.width_of(t) + 22;
  };
  key("rate per window", [&](double x, double yy) { p.line(x, yy, x + 24, yy, 1.6); });
  key("average", [&](double x, double yy) { p.line(x, yy, x + 24, yy, 1.2, {2, 3}); });
  key("budget", [&](double x, double yy) { p.line(x, yy, x + 24, yy, 2.2, {9, 5}); });
  key("peak window (sliding, as wide as the window) and its rate", [&](double x, double yy) {
    cairo_set_source_rgba(cr, kAxis.r, kAxis.g, kAxis.b, 0.28);
    p.rect(x, yy - 4, 24, 8);
    p.colour(kAxis);
    p.line(x, yy - 6, x, yy + 6, 1.2);
    p.line(x + 24, yy - 6, x + 24, yy + 6, 1.2);
    p.dot(x + 12, yy, 4);
  });
}

cairo_status_t append_bytes(void* closure, const unsigned char* data, unsigned int length) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(closure);
  out->insert(out->end(), data, data + length);
  return CAIRO_STATUS_SUCCESS;
}

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct ContextDeleter {
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};
using Surface = std::unique_ptr<cairo_surface_t, SurfaceDeleter>;
using Context = std::unique_ptr<cairo_t, ContextDeleter>;

Error cairo_error(const char* what, cairo_status_t s) {
  return Error(ErrorCode::Io, std::string("chart: ") + what + ": " + cairo_status_to_string(s));
}

// cairo draws SVG text as glyph outlines; the title and legend go in as
// <title> and <desc> too, so that the chart can be searched and read aloud.
std::vector<std::uint8_t> with_svg_text(std::vector<std::uint8_t> svg, const std::vector<ChartSeries>& series,
                                        const ChartOptions& o) {
  const std::string doc(svg.begin(), svg.end());
  const std::size_t open = doc.find("<svg");
  const std::size_t end = open == std::string::npos ? open : doc.find('>', open);
  if (end == std::string::npos) return svg;
  std::string meta = "\n<title>" + xml_escape(o.title) + "</title>\n<desc>";
  for (std::size_t i = 0; i < series.size(); ++i)
    meta += (i ? "\n" : "") + xml_escape(legend_text(series[i]));
  if (series.empty()) meta += "no timed PID to show";
  meta += "</desc>";
  svg.insert(svg.begin() + static_cast<std::ptrdiff_t>(end + 1), meta.begin(), meta.end());
  return svg;
}

}  // namespace

Result<std::vector<std::uint8_t>> draw_bitrate_chart(const std::vector<ChartSeries>& series,
                                                     ChartFormat format, const ChartOptions& options) {
  if (options.width < 200 || options.width > 8000 || options.plot_height < 100 || options.plot_height > 8000)
    return Error(ErrorCode::InvalidArgument,
                 "chart size out of range (width 200..8000, plot height 100..8000)");
  const int height = total_height(series, options);
  if (height > 16000) return Error(ErrorCode::InvalidArgument, "chart: too many series for one chart");
  std::vector<std::uint8_t> out;
  Surface surface(format == ChartFormat::Png
                      ? cairo_image_surface_create(CAIRO_FORMAT_RGB24, options.width, height)
                      : cairo_svg_surface_create_for_stream(append_bytes, &out, options.width, height));
  if (auto s = cairo_surface_status(surface.get()); s != CAIRO_STATUS_SUCCESS)
    return cairo_error("cannot create the surface", s);
  {
    Context cr(cairo_create(surface.get()));
    draw(cr.get(), series, options);
    if (auto s = cairo_status(cr.get()); s != CAIRO_STATUS_SUCCESS) return cairo_error("drawing failed", s);
  }
  if (format == ChartFormat::Png) {
    cairo_surface_flush(surface.get());
    if (auto s = cairo_surface_write_to_png_stream(surface.get(), append_bytes, &out);
        s != CAIRO_STATUS_SUCCESS)
      return cairo_error("PNG encoding failed", s);
    return out;
  }
  cairo_surface_finish(surface.get());  // writes the SVG document
  if (auto s = cairo_surface_status(surface.get()); s != CAIRO_STATUS_SUCCESS)
    return cairo_error("SVG writing failed", s);
  return with_svg_text(std::move(out), series, options);
}

Result<void> write_bitrate_chart(const std::string& path, const std::vector<ChartSeries>& series,
                                 const ChartOptions& options) {
  SIGNTS_ASSIGN_OR_RETURN(const ChartFormat format, chart_format_for(path));
  SIGNTS_ASSIGN_OR_RETURN(const auto bytes, draw_bitrate_chart(series, format, options));
  return core::write_file_atomic(path, bytes);
}

}  // namespace signts::report
