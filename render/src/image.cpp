// SPDX-License-Identifier: MIT
// Images and PNG files through cairo's PNG functions (over libpng; errors come
// back as a surface status, never a longjmp through our frames). They are the
// only PNG code of signts: the renderer's frames and the charts of
// signts::report are written by the same writer.
#include "signts/render/image.hpp"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

#include "signts/core/file.hpp"

namespace signts::render {
namespace {

using core::Error;
using core::ErrorCode;

std::uint8_t to_byte(float v) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
}

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
using Surface = std::unique_ptr<cairo_surface_t, SurfaceDeleter>;

cairo_status_t append_bytes(void* closure, const unsigned char* data, unsigned int length) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(closure);
  out->insert(out->end(), data, data + length);
  return CAIRO_STATUS_SUCCESS;
}

struct MemoryReader {
  std::span<const std::uint8_t> bytes;
  std::size_t pos = 0;
};
cairo_status_t read_bytes(void* closure, unsigned char* data, unsigned int length) {
  auto* r = static_cast<MemoryReader*>(closure);
  if (length > r->bytes.size() - r->pos) return CAIRO_STATUS_READ_ERROR;
  std::memcpy(data, r->bytes.data() + r->pos, length);
  r->pos += length;
  return CAIRO_STATUS_SUCCESS;
}

std::uint32_t be32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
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
  // RGB24: one 32-bit word per pixel, 0x00RRGGBB; cairo writes it as 8-bit RGB.
  Surface s(cairo_image_surface_create(CAIRO_FORMAT_RGB24, image.width, image.height));
  if (auto st = cairo_surface_status(s.get()); st != CAIRO_STATUS_SUCCESS)
    return Error(ErrorCode::Io, std::string("PNG encoding failed: ") + cairo_status_to_string(st));
  cairo_surface_flush(s.get());
  unsigned char* data = cairo_image_surface_get_data(s.get());
  const int stride = cairo_image_surface_get_stride(s.get());
  for (int y = 0; y < image.height; ++y) {
    auto* row = reinterpret_cast<std::uint32_t*>(data + static_cast<std::ptrdiff_t>(y) * stride);
    const std::uint8_t* p = image.pixel(0, y);
    for (int x = 0; x < image.width; ++x, p += 3)
      row[x] = (std::uint32_t{p[0]} << 16) | (std::uint32_t{p[1]} << 8) | p[2];
  }
  cairo_surface_mark_dirty(s.get());
  std::vector<std::uint8_t> out;
  out.reserve(image.rgb.size() / 4);
  if (auto st = cairo_surface_write_to_png_stream(s.get(), append_bytes, &out); st != CAIRO_STATUS_SUCCESS)
    return Error(ErrorCode::Io, std::string("PNG encoding failed: ") + cairo_status_to_string(st));
  return out;
}

core::Result<void> write_png(const std::string& path, const Image& image) {
  SIGNTS_ASSIGN_OR_RETURN(const auto bytes, encode_png(image));
  return core::write_file_atomic(path, bytes);
}

core::Result<Image> decode_png(std::span<const std::uint8_t> bytes) {
  // The signature and IHDR first: the size is checked before anything is allocated.
  static constexpr std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  if (bytes.size() < 33 || !std::equal(std::begin(kSignature), std::end(kSignature), bytes.begin()) ||
      std::memcmp(bytes.data() + 12, "IHDR", 4) != 0)
    return Error(ErrorCode::BadValue, "not a readable PNG: no PNG signature and IHDR chunk");
  const std::uint32_t w = be32(bytes.data() + 16), h = be32(bytes.data() + 20);
  if (w == 0 || h == 0 || w > 16384 || h > 16384)
    return Error(ErrorCode::BadValue, "PNG size out of range (1..16384)");
  MemoryReader reader{bytes};
  Surface s(cairo_image_surface_create_from_png_stream(read_bytes, &reader));
  if (auto st = cairo_surface_status(s.get()); st != CAIRO_STATUS_SUCCESS)
    return Error(ErrorCode::BadValue, std::string("PNG data is corrupt: ") + cairo_status_to_string(st));
  const cairo_format_t format = cairo_image_surface_get_format(s.get());
  if (format != CAIRO_FORMAT_RGB24 && format != CAIRO_FORMAT_ARGB32)
    return Error(ErrorCode::BadValue, "PNG decodes to an unsupported pixel format");
  Image img(cairo_image_surface_get_width(s.get()), cairo_image_surface_get_height(s.get()));
  cairo_surface_flush(s.get());
  const unsigned char* data = cairo_image_surface_get_data(s.get());
  const int stride = cairo_image_surface_get_stride(s.get());
  for (int y = 0; y < img.height; ++y) {
    // ARGB32 is premultiplied, so its colour channels are the pixel over black.
    const auto* row = reinterpret_cast<const std::uint32_t*>(data + static_cast<std::ptrdiff_t>(y) * stride);
    std::uint8_t* p = img.pixel(0, y);
    for (int x = 0; x < img.width; ++x, p += 3) {
      p[0] = static_cast<std::uint8_t>(row[x] >> 16);
      p[1] = static_cast<std::uint8_t>(row[x] >> 8);
      p[2] = static_cast<std::uint8_t>(row[x]);
    }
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
