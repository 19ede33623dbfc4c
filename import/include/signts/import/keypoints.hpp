// SPDX-License-Identifier: MIT
#pragma once
// Keypoint sequences as read from .pose files and OpenPose/MMPose JSON,
// before fitting: components of named points, per frame x, y, (z), confidence.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "signts/core/result.hpp"

namespace signts::import {

struct KeypointComponent {
  std::string name;                 ///< e.g. "POSE_LANDMARKS", "pose_keypoints_2d", "BODY"
  std::string format;               ///< e.g. "XYZC"
  std::vector<std::string> points;  ///< point names
  std::size_t first = 0;            ///< index of its first point in a frame
};

struct Keypoint {
  float x = 0, y = 0, z = 0;
  float confidence = 0;  ///< 0 = missing
};

struct KeypointData {
  std::string format;                              ///< "pose v0.1", "openpose-json", "mmpose-json"
  double fps = 0;                                  ///< 0 = unknown
  std::uint32_t width = 0, height = 0, depth = 0;  ///< canvas of the source video
  std::size_t dims = 2;                            ///< 2 (XYC) or 3 (XYZC...)
  std::vector<KeypointComponent> components;
  std::size_t point_count = 0;   ///< sum of component sizes
  std::vector<Keypoint> points;  ///< frame_count × point_count (person 0)
  /// OpenPose JSON: frames where a person had 3-D keypoints (`*_keypoints_3d`)
  /// in an array whose 2-D one was empty (the 3-D ones are not read).
  std::size_t frames_3d_only = 0;
  /// JSON: NaN, Infinity and -Infinity tokens (not JSON, but Python's json.dump
  /// writes them), read as missing points.
  std::size_t non_finite_numbers = 0;

  std::size_t frame_count() const { return point_count ? points.size() / point_count : 0; }
  const Keypoint& at(std::size_t frame, std::size_t point) const {
    return points[frame * point_count + point];
  }
  const KeypointComponent* find(std::string_view component) const;
};

/// Parses a .pose file (versions 0.0, 0.1, 0.2; little-endian). Errors carry
/// the byte offset: BadMagic (not a version we know as a float), Truncated,
/// BadCount (counts that cannot fit the bytes left), BadValue. Of several
/// people, the signer, followed from frame to frame (import.md §5).
core::Result<KeypointData> parse_pose(std::span<const std::uint8_t> bytes);

/// Parses one OpenPose --write_json frame file; appends its person 0 to `out`
/// (components created by the first call). Errors carry line:column.
core::Result<void> parse_openpose_frame(std::string_view text, KeypointData& out);
/// Parses an MMPose predictions list ([{frame_id, instances:[{keypoints,
/// keypoint_scores}]}], COCO-WholeBody 133 points). Errors carry line:column.
core::Result<KeypointData> parse_mmpose_json(std::string_view text);

}  // namespace signts::import
