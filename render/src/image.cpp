// SPDX-License-Identifier: MIT
// Images and PNG files through libpng's simplified API (png_image), which
// reports errors in a status field instead of longjmp-ing through our frames.
#include "signts/render/image.hpp"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "signts/core/file.hpp"

namespace signts::render {
namespace {

using core::Error;
using core::ErrorCode;

std::uint8_t to_byte(float v) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
}

}  // namespace

Image::Image(int w, int h, Colour fill) : width(w), height(h) {
  SIGNTS_ASSERT(w >= 0 && h >= 0, "image size must not be negative");
  rgb.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3);
  const std::uint8_t c[3] = {to_byte(fill.r), to_byte(fill.g), to_byte(fill.b)};
  for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = c[i % 3];
}

core::Result<std::vector<std::uint8_t>> encode_png(const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3)
    return Error(ErrorCode::InvalidArgument, "image has no pixels or a wrong buffer size");
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGB;
  png.flags = PNG_IMAGE_FLAG_FAST;  // 4x faster zlib settings; files ~20% larger
  png_alloc_size_t size = 0;
  const int stride = image.width * 3;
  if (!png_image_write_get_memory_size(png, size, 0, image.rgb.data(), stride, nullptr))
    return Error(ErrorCode::Io, std::string("PNG encoding failed: ") + png.message);
  std::vector<std::uint8_t> out(size);
  if (!png_image_write_to_memory(&png, out.data(), &size, 0, image.rgb.data(), stride, nullptr))
    return Error(ErrorCode::Io, std::string("PNG encoding failed: ") + png.message);
  out.resize(size);
  return out;
}

core::Result<void> write_png(const std::string& path, const Image& image) {
  SIGNTS_ASSIGN_OR_RETURN(const auto bytes, encode_png(image));
  return core::write_file_atomic(path, bytes);
}

core::Result<Image> decode_png(std::span<const std::uint8_t> bytes) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&png, bytes.data(), bytes.size()))
    return Error(ErrorCode::BadValue, std::string("not a readable PNG: ") + png.message);
  if (png.width == 0 || png.height == 0 || png.width > 16384 || png.height > 16384) {
    png_image_free(&png);
    return Error(ErrorCode::BadValue, "PNG size out of range (1..16384)");
  }
  png.format = PNG_FORMAT_RGB;
  Image img(static_cast<int>(png.width), static_cast<int>(png.height));
  if (!png_image_finish_read(&png, nullptr, img.rgb.data(), 0, nullptr)) {
    png_image_free(&png);
    return Error(ErrorCode::BadValue, std::string("PNG data is corrupt: ") + png.message);
  }
  return img;
}

core::Result<Image> read_png(const std::string& path) {
  auto bytes = core::read_file(path);
  if (!bytes) return bytes.error();
  auto img = decode_png(*bytes);
  if (!img) return img.error().in_file(path);
  return img;
}

core::Result<double> psnr(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height || a.rgb.size() != b.rgb.size())
    return Error(ErrorCode::InvalidArgument, "images differ in size");
  double sum = 0;
  for (std::size_t i = 0; i < a.rgb.size(); ++i) {
    const double d = static_cast<double>(a.rgb[i]) - static_cast<double>(b.rgb[i]);
    sum += d * d;
  }
  if (sum == 0 || a.rgb.empty()) return std::numeric_limits<double>::infinity();
  const double mse = sum / static_cast<double>(a.rgb.size());
  return 10.0 * std::log10(255.0 * 255.0 / mse);
}

Image side_by_side(const Image& a, const Image& b) {
  SIGNTS_ASSERT(a.height == b.height, "side_by_side needs equal heights");
  Image out(a.width + b.width, a.height);
  for (int y = 0; y < a.height; ++y) {
    std::copy_n(a.pixel(0, y), 3 * a.width, out.pixel(0, y));
    std::copy_n(b.pixel(0, y), 3 * b.width, out.pixel(a.width, y));
  }
  return out;
}

}  // namespace signts::render
