// SPDX-License-Identifier: MIT
#pragma once
// Options and inputs shared by the commands that encode motion
// (encode, eval, mux, bitrate --stream, send).
#include <optional>
#include <string>

#include "cli.hpp"
#include "signts/codec/clip.hpp"
#include "signts/codec/codec.hpp"
#include "signts/codec/encode_warnings.hpp"
#include "signts/core/result.hpp"

namespace signts::tools {

/// Adds --codec, --threshold, --zero-interval, --one-interval.
void add_codec_options(ArgParser& args);
/// Builds and validates an EncoderConfig; on failure returns a message for usage_error.
core::Result<codec::EncoderConfig> codec_config_from(const ArgParser& args);
/// Reads motion from any file signts understands: a BAF clip, a signts stream
/// (.sgn, decoded), or BVH / .pose / keypoint JSON (imported with default options).
core::Result<codec::Clip> load_clip(const std::string& path);
/// load_clip() of bytes already read from `name` (a file, or "-" for standard
/// input): BAF and .sgn from the bytes; the importers' formats (BVH, .pose,
/// keypoint JSON) from a temporary copy when `name` is "-", so that every
/// motion format can come through a pipe.
core::Result<codec::Clip> load_clip_bytes(core::ByteSpan bytes, const std::string& name);
/// Standard input copied into a temporary file (removed by the destructor),
/// for a reader that needs a path (the importers): its errors name "-".
class StdinSpool {
 public:
  static core::Result<StdinSpool> from_bytes(core::ByteSpan bytes);
  StdinSpool(StdinSpool&& o) noexcept : dir_(std::move(o.dir_)), path_(std::move(o.path_)) {
    o.dir_.clear();
    o.path_.clear();
  }
  StdinSpool& operator=(StdinSpool&&) = delete;
  ~StdinSpool();
  const std::string& path() const { return path_; }
  /// `e` with the temporary's name replaced by "-".
  core::Error named(core::Error e) const;

 private:
  StdinSpool(std::string dir, std::string path);
  std::string dir_;  // the private directory the file "-" is in
  std::string path_;
};
/// load_clip(), and what the importer says (a picture turned upright, a Z-up
/// world turned) as warnings of `command` unless `quiet`.
core::Result<codec::Clip> load_clip(const std::string& path, const std::string& command, bool quiet);
/// An output named `*.pose` gets keypoints (docs/format/import.md §4.1) instead
/// of BAF or BVH (export, demux, receive).
bool names_pose_file(const std::string& path);
inline constexpr double kMinFrameRate = 0.01;  ///< frames a second (a frame of 100 s)
/// A frame rate as every command takes it: "25", "12.5", "29.97" or "30000/1001",
/// from kMinFrameRate to 1000 frames a second (a frame of 100 s at most: 1e-7
/// fps was taken as one frame of 11.6 days); a decimal as the importer reads a rate
/// (import::rate_from_fps: 12.5 is 25/2, 29.97 the NTSC 30000/1001).
std::optional<codec::FrameRate> parse_frame_rate(const std::string& text);
/// Frames between repeated stream headers: one second of frames, rounded up.
std::size_t header_interval(const codec::FrameRate& rate);
/// Frames between repeated stream headers of a stream: before every v4 key
/// frame, once a second for the other codecs.
std::size_t header_interval(const codec::StreamHeader& header);
// What a stream leaves out of its clip (signts/codec/encode_warnings.hpp).
using codec::clip_warnings;
using codec::header_size_warning;
using codec::rate_target_missed;

}  // namespace signts::tools
