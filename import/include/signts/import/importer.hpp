// SPDX-License-Identifier: MIT
#pragma once
// signts import: any supported motion file -> a Clip of the 78-bone avatar.
// Pipeline (docs/format/import.md): read -> retarget (BVH) or fit (keypoints)
// -> fill gaps -> optional One Euro smoothing -> optional resampling.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "signts/codec/clip.hpp"
#include "signts/core/result.hpp"
#include "signts/import/clip_filters.hpp"
#include "signts/import/rig_map.hpp"

namespace signts::import {

enum class MotionFormat : std::uint8_t { Unknown, Bvh, Pose, OpenPoseJson, MmposeJson, Baf };
/// "bvh", "pose", "openpose-json", "mmpose-json", "baf", "unknown"
std::string_view format_name(MotionFormat f);

struct ImportOptions {
  std::string map_file;        ///< BVH: user mapping file; empty = built-in map
  double fps = 0;              ///< resample to this rate; 0 = keep the source rate
  SmoothingOptions smoothing;  ///< off by default
  GapPolicy gaps;              ///< missing-data policy
  double source_fps = 0;       ///< rate for sources that have none (OpenPose JSON); 0 = 25
  bool fixed_root = false;     ///< BVH: no root translation (as map option fixed_root)
  /// Keypoints: turn the picture clockwise by 0, 90, 180 or 270 degrees before
  /// fitting (a video shown turned by its player); -1 (default): turn it when
  /// the signer's head points sideways or down in most frames (import.md §7.1).
  int rotate_cw = -1;
  /// Keypoints normalised to the picture in a file without its size (OpenPose
  /// --keypoint_scale 3 or 4): the picture's width / height, so that x and y
  /// share one scale; 0 (default): estimated from the body, with a warning
  /// (import.md §7.2). Ignored for keypoints in pixels.
  double aspect = 0;
};

/// Detects the format by content (docs/format/import.md §1): BAF magic,
/// "HIERARCHY", a JSON object or list, a .pose header; the extension only lets
/// a .pose file with an unknown version reach the .pose reader. A directory is
/// OpenPose JSON (one file per frame). Unknown when nothing matches.
MotionFormat detect_format(const std::string& path);
/// detect_format() on the first bytes of a file (`head`, 64 bytes are enough)
/// and its lower-case extension (".pose").
MotionFormat detect_format_bytes(std::span<const std::uint8_t> head, std::string_view extension);
/// detect_format() on a file's bytes already read (the first 64 count) and its name.
MotionFormat detect_format_of(std::span<const std::uint8_t> bytes, const std::string& path);

/// What import_file() chose, for tools to show (`-v`, `--print-map`).
struct ImportDetails {
  MotionFormat format = MotionFormat::Unknown;
  bool has_rig = false;  ///< BVH: `rig` is the map used (built-in, --map or guessed)
  RigMap rig;
  int rotated_cw = 0;                 ///< keypoints: the turn applied (0, 90, 180, 270)
  double aspect = 0;                  ///< keypoints normalised to the picture: the aspect applied
  std::vector<std::string> warnings;  ///< for the user (a picture turned upright by itself)
};

/// Imports a BAF, BVH, .pose, OpenPose JSON (file or directory) or MMPose JSON
/// file. Sets meta "source" (file name + format), "smoothing", "resample".
/// Errors name the file and the place (line:column, or byte offset); a file
/// of none of these formats is BadMagic "not a BAF, .pose, BVH or JSON file".
/// BVH rigs: the --map file, else a built-in map, else guess_rig_map().
core::Result<codec::Clip> import_file(const std::string& path, const ImportOptions& options = {},
                                      ImportDetails* details = nullptr);

/// What `signts info` shows for a motion source file.
struct MotionFileInfo {
  MotionFormat format = MotionFormat::Unknown;
  std::string version;  ///< ".pose" version ("0.2"), BVH: empty
  std::size_t frames = 0;
  double fps = 0;                       ///< 0 = not stored in the file
  std::size_t joints = 0;               ///< BVH joints, or keypoints per frame
  std::size_t channels = 0;             ///< BVH channels per frame
  std::vector<std::string> components;  ///< ".pose"/JSON: "NAME N×FORMAT"; BVH: root name
  std::string rig;                      ///< BVH: built-in or guessed map name, or empty
  std::string layout;                   ///< JSON: what the reader found ("alphapose-json"); else empty
};
/// Reads the file's header and counts, without retargeting or fitting.
core::Result<MotionFileInfo> probe_motion_file(const std::string& path);
/// Human text for `signts info`: one "key: value" line each.
std::string describe_motion_file(const MotionFileInfo& info);

}  // namespace signts::import
