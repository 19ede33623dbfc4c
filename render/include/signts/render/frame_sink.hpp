// SPDX-License-Identifier: MIT
#pragma once
// Where rendered frames go: a video file (H.264 in MP4/MKV/MOV through
// libavcodec) or a numbered PNG sequence. Frames arrive one at a time with a
// presentation time, so memory stays constant however long the input is.
//
// READ ME FIRST: `pts_s` is in seconds on any clock (a clip's frame index /
// fps, or a TS PTS / 90000). The first frame's pts is the origin; video
// timestamps are pts rounded to the nearest frame period of `rate` and kept
// strictly increasing (a frame that would land on an earlier or the same
// tick is moved to the next tick and counted in retimed_frames()).
#include <cstdint>
#include <memory>
#include <string>

#include "signts/codec/clip.hpp"
#include "signts/core/result.hpp"
#include "signts/render/image.hpp"

namespace signts::render {

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  /// Adds one frame. Every frame must have the same size.
  virtual core::Result<void> write(const Image& image, double pts_s) = 0;
  /// Flushes and puts the output in place (atomic rename). Without a
  /// successful finish() nothing is left under the final name (a PNG
  /// sequence keeps the frames already written; each file is atomic).
  virtual core::Result<void> finish() = 0;
  virtual std::uint64_t frames_written() const = 0;
  virtual std::uint64_t retimed_frames() const { return 0; }
  /// The output's length in frame periods, gaps included (a video's last tick
  /// + 1, a sequence's last number + 1 from its first): its duration is this /
  /// the rate.
  virtual std::uint64_t frame_periods() const { return frames_written(); }
};

enum class SinkKind : std::uint8_t { Video, PngSequence, SinglePng };

struct SinkOptions {
  codec::FrameRate rate{25, 1};    ///< nominal video frame rate (time base = 1 / rate)
  int crf = 20;                    ///< H.264 constant rate factor, 0 (lossless) .. 51
  std::uint64_t first_number = 0;  ///< number of the first file of a PNG sequence
  /// "png" (one frame), or an FFmpeg container name ("mp4", "matroska", "mov",
  /// "mpegts", ...) that holds H.264; empty: from the file name. With a format
  /// the output may be "-" (standard output; use a streamable container such
  /// as matroska or mpegts there) or a device.
  std::string format;
};

/// What `path` asks for: a printf-like pattern with one %d / %0Nd ("%%" for a
/// literal '%') is a PNG sequence, "*.png" a single PNG (the first frame
/// only), anything else a video whose container follows the extension.
SinkKind sink_kind(const std::string& path);

/// Opens the sink for `path`. InvalidArgument for a bad pattern, an unknown
/// container or an odd video size; Unsupported when no H.264 encoder exists;
/// Io when the file cannot be created. Nothing is created before write().
core::Result<std::unique_ptr<FrameSink>> open_frame_sink(const std::string& path, const SinkOptions& options);

/// What `path` asks for when SinkOptions::format may name the kind.
SinkKind sink_kind(const std::string& path, const std::string& format);

/// File name of frame `number` in PNG sequence `pattern` (InvalidArgument
/// unless the pattern has exactly one integer conversion).
core::Result<std::string> format_frame_path(const std::string& pattern, std::uint64_t number);

}  // namespace signts::render
