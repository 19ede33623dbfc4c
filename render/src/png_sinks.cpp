// SPDX-License-Identifier: MIT
// PNG outputs: a numbered sequence (each file written atomically as it
// comes) and a single still. PNG files carry no time: pts only orders them.
#include "png_sinks.hpp"

#include <algorithm>
#include <filesystem>
#include <system_error>

namespace signts::render {
namespace {

using core::Error;
using core::ErrorCode;

core::Result<void> check_frame(const Image& image, double pts_s, int width, int height) {
  if (!std::isfinite(pts_s)) return Error(ErrorCode::InvalidArgument, "frame time is not finite");
  if (width != 0 && (image.width != width || image.height != height))
    return Error(ErrorCode::InvalidArgument, "every frame must have the same size");
  return {};
}

core::Result<void> make_parent_dirs(const std::string& file) {
  const std::filesystem::path parent = std::filesystem::path(file).parent_path();
  if (parent.empty()) return {};
  std::error_code ec;
  std::filesystem::create_directories(parent, ec);
  if (ec) {
    Error e(ErrorCode::Io, "cannot create directory " + parent.string() + ": " + ec.message());
    e.file = file;
    return e;
  }
  return {};
}

}  // namespace

PngSequenceSink::PngSequenceSink(std::string pattern, std::uint64_t first_number, double fps)
    : pattern_(std::move(pattern)), first_number_(first_number), fps_(fps > 0 ? fps : 25) {}

core::Result<void> PngSequenceSink::write(const Image& image, double pts_s) {
  SIGNTS_RETURN_IF_ERROR(check_frame(image, pts_s, width_, height_));
  if (frames_ == 0) first_pts_ = pts_s;
  const double k = std::round((pts_s - first_pts_) * fps_);
  const std::uint64_t at =
      std::max<std::uint64_t>(next_, k > 0 && k < 1e15 ? static_cast<std::uint64_t>(k) : 0);
  next_ = at + 1;
  SIGNTS_ASSIGN_OR_RETURN(const std::string path, format_frame_path(pattern_, first_number_ + at));
  if (frames_ == 0) SIGNTS_RETURN_IF_ERROR(make_parent_dirs(path));
  SIGNTS_RETURN_IF_ERROR(write_png(path, image));
  width_ = image.width;
  height_ = image.height;
  ++frames_;
  return {};
}

core::Result<void> PngSequenceSink::finish() {
  if (frames_ == 0) return Error(ErrorCode::InvalidArgument, "no frames were written");
  return {};
}

core::Result<void> SinglePngSink::write(const Image& image, double pts_s) {
  SIGNTS_RETURN_IF_ERROR(check_frame(image, pts_s, 0, 0));
  if (frames_ != 0)
    return Error(ErrorCode::InvalidArgument,
                 "a single PNG holds one frame; use a pattern like frames/%05d.png");
  image_ = image;
  frames_ = 1;
  return {};
}

core::Result<void> SinglePngSink::finish() {
  if (frames_ == 0) return Error(ErrorCode::InvalidArgument, "no frames were written");
  SIGNTS_RETURN_IF_ERROR(make_parent_dirs(path_));
  return write_png(path_, image_);
}

}  // namespace signts::render
