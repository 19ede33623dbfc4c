// SPDX-License-Identifier: MIT
#pragma once
#include <cmath>
#include <string>

#include "signts/render/frame_sink.hpp"

namespace signts::render {

/// A frame at `pts_s` goes to format_frame_path(pattern, first_number + k),
/// atomically, k = its time from the first frame in frame periods of `fps`
/// (rounded, kept increasing): a clip's frame n is number n, and a gap in a
/// stream's time (lost motion in a TS) stays a gap in the numbers, as in a video.
class PngSequenceSink final : public FrameSink {
 public:
  PngSequenceSink(std::string pattern, std::uint64_t first_number, double fps);
  core::Result<void> write(const Image& image, double pts_s) override;
  core::Result<void> finish() override;
  std::uint64_t frames_written() const override { return frames_; }
  std::uint64_t frame_periods() const override { return next_; }

 private:
  std::string pattern_;
  std::uint64_t first_number_;
  double fps_;
  double first_pts_ = 0;
  std::uint64_t next_ = 0;  // the lowest k the next frame may take
  std::uint64_t frames_ = 0;
  int width_ = 0, height_ = 0;
};

/// One frame, written at finish().
class SinglePngSink final : public FrameSink {
 public:
  explicit SinglePngSink(std::string path) : path_(std::move(path)) {}
  core::Result<void> write(const Image& image, double pts_s) override;
  core::Result<void> finish() override;
  std::uint64_t frames_written() const override { return frames_; }

 private:
  std::string path_;
  Image image_;
  std::uint64_t frames_ = 0;
};

}  // namespace signts::render
