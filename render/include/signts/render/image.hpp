// SPDX-License-Identifier: MIT
#pragma once
// RGB images, PNG files and the comparisons the golden tests use.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "signts/core/result.hpp"
#include "signts/render/scene.hpp"

namespace signts::render {

/// 8-bit RGB, rows top to bottom, no padding: pixel (x, y) starts at
/// rgb[3 * (y * width + x)].
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;

  Image() = default;
  /// A `width` x `height` image filled with `fill`.
  Image(int w, int h, Colour fill = {0, 0, 0, 1});
  std::uint8_t* pixel(int x, int y) { return rgb.data() + 3 * (static_cast<std::size_t>(y) * width + x); }
  const std::uint8_t* pixel(int x, int y) const {
    return rgb.data() + 3 * (static_cast<std::size_t>(y) * width + x);
  }
  bool operator==(const Image&) const = default;
};

/// PNG bytes (8-bit RGB, no time or text chunks, so identical images give
/// identical files). Written by cairo's PNG writer, the one PNG writer of signts.
core::Result<std::vector<std::uint8_t>> encode_png(const Image& image);
/// Writes a PNG atomically (temporary name, rename on success).
core::Result<void> write_png(const std::string& path, const Image& image);
/// Decodes any PNG cairo reads (grey, palette, 16-bit, alpha) into 8-bit RGB;
/// alpha is composed over black. Bad data gives BadValue, never a crash.
core::Result<Image> decode_png(std::span<const std::uint8_t> bytes);
core::Result<Image> read_png(const std::string& path);

/// Peak signal-to-noise ratio over all channels in dB (+infinity when the
/// images are identical). InvalidArgument if the sizes differ.
core::Result<double> psnr(const Image& a, const Image& b);

/// `a` and `b` next to each other (b on the right); heights must match.
Image side_by_side(const Image& a, const Image& b);
/// How a caption looks.
struct CaptionStyle {
  double size_px = 14;        ///< font size in pixels (the em; capitals are about 0.73 of it)
  Colour colour{1, 1, 1, 1};  ///< alpha blends the text over the image
  bool shadow = true;         ///< a dark copy down and right, readable on light and dark parts
  bool bold = true;
};
/// Draws `text` (UTF-8) with cairo: DejaVu Sans through fontconfig (which
/// substitutes another face when it is missing), antialiased, composited over
/// the image. (x, y) is the top-left corner of the line; the text is clipped
/// to the image.
void draw_caption(Image& image, int x, int y, std::string_view text, const CaptionStyle& style = {});

}  // namespace signts::render
