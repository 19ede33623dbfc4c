// SPDX-License-Identifier: MIT
// Captions ("ORIGINAL", "DECODED", "FRAME 59/75") drawn with cairo: the text
// goes onto a transparent ARGB32 image surface the size of its ink (real
// fonts through fontconfig, grey-level antialiasing), which is then
// composited over the RGB frame read back from OSMesa (or the viewer's band).
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "signts/render/image.hpp"

namespace signts::render {
namespace {

void set_font(cairo_t* cr, const CaptionStyle& style) {
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                         style.bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, style.size_px);
  cairo_font_options_t* o = cairo_font_options_create();
  cairo_font_options_set_antialias(o, CAIRO_ANTIALIAS_GRAY);
  cairo_font_options_set_hint_style(o, CAIRO_HINT_STYLE_SLIGHT);
  cairo_set_font_options(cr, o);
  cairo_font_options_destroy(o);
}

}  // namespace

void draw_caption(Image& image, int x, int y, std::string_view text, const CaptionStyle& style) {
  if (text.empty() || image.width <= 0 || image.height <= 0 || !(style.size_px > 0)) return;
  const std::string utf8(text);
  CaptionStyle st = style;
  st.size_px = std::min(style.size_px, 1000.0);
  const double size = st.size_px;
  const double shadow = style.shadow ? std::max(1.0, std::round(size / 14)) : 0;
  // The surface: the line's full height (ascent + descent) and its advance.
  cairo_surface_t* probe = cairo_image_surface_create(CAIRO_FORMAT_A8, 1, 1);
  cairo_t* pc = cairo_create(probe);
  set_font(pc, st);
  cairo_font_extents_t fe;
  cairo_text_extents_t te;
  cairo_font_extents(pc, &fe);
  cairo_text_extents(pc, utf8.c_str(), &te);
  cairo_destroy(pc);
  cairo_surface_destroy(probe);
  const int w = static_cast<int>(std::ceil(std::max(te.x_advance, te.x_bearing + te.width) + shadow + 2));
  const int h = static_cast<int>(std::ceil(fe.ascent + fe.descent + shadow + 2));
  // Only the part that lands on the image is drawn.
  const int cx0 = std::max(0, x), cy0 = std::max(0, y);
  const int cx1 = std::min(image.width, x + w), cy1 = std::min(image.height, y + h);
  if (cx0 >= cx1 || cy0 >= cy1) return;

  cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, w, h);
  if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(s);
    return;
  }
  cairo_t* cr = cairo_create(s);
  set_font(cr, st);
  const double baseline = 1 + fe.ascent;
  if (style.shadow) {  // a dark copy down and right keeps light text readable on light clothes
    cairo_set_source_rgba(cr, 0, 0, 0, 0.75);
    cairo_move_to(cr, 1 + shadow, baseline + shadow);
    cairo_show_text(cr, utf8.c_str());
  }
  cairo_set_source_rgba(cr, style.colour.r, style.colour.g, style.colour.b,
                        std::clamp(style.colour.a, 0.0f, 1.0f));
  cairo_move_to(cr, 1, baseline);
  cairo_show_text(cr, utf8.c_str());
  cairo_destroy(cr);
  cairo_surface_flush(s);

  // Source over: out = src + dst * (1 - src_alpha), cairo's pixels being premultiplied.
  const unsigned char* data = cairo_image_surface_get_data(s);
  const int stride = cairo_image_surface_get_stride(s);
  for (int py = cy0; py < cy1; ++py) {
    const auto* row =
        reinterpret_cast<const std::uint32_t*>(data + static_cast<std::ptrdiff_t>(py - y) * stride);
    std::uint8_t* dst = image.pixel(cx0, py);
    for (int px = cx0; px < cx1; ++px, dst += 3) {
      const std::uint32_t argb = row[px - x];
      const std::uint32_t a = argb >> 24;
      if (a == 0) continue;
      const std::uint32_t src[3] = {(argb >> 16) & 0xFF, (argb >> 8) & 0xFF, argb & 0xFF};
      for (int c = 0; c < 3; ++c)
        dst[c] = static_cast<std::uint8_t>(src[c] + (dst[c] * (255 - a) + 127) / 255);
    }
  }
  cairo_surface_destroy(s);
}

}  // namespace signts::render
