// SPDX-License-Identifier: MIT
#pragma once
#include <cmath>
#include <string>

#include "signts/render/frame_sink.hpp"

namespace signts::render {

/// Frame n goes to format_frame_path(pattern, first_number + n), atomically.
class PngSequenceSink final : public FrameSink {
 public:
  PngSequenceSink(std::string pattern, std::uint64_t first_number);
  core::Result<void> write(const Image& image, double pts_s) override;
  core::Result<void> finish() override;
  std::uint64_t frames_written() const override { return frames_; }

 private:
  std::string pattern_;
  std::uint64_t first_number_;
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
