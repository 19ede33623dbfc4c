// SPDX-License-Identifier: MIT
#pragma once
// .pose export: a clip of our 78 bones as pose-format v0.2 keypoints in the
// MediaPipe Holistic layout (docs/format/import.md §4.1).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "signts/codec/clip.hpp"
#include "signts/core/result.hpp"

namespace signts::import {

/// The clip as a .pose file (v0.2): components POSE_LANDMARKS (33),
/// FACE_LANDMARKS (468, our 20 face points at their FaceMesh indices),
/// LEFT_HAND_LANDMARKS and RIGHT_HAND_LANDMARKS (21), POSE_WORLD_LANDMARKS
/// (33), all XYZC, one person, the clip's rate; image points in pixels of a
/// 1280x720 canvas. Points of a group not captured in a frame, and points the
/// skeleton has no bone for, have confidence 0. Errors: InvalidArgument (no
/// valid rate, not the 78-bone skeleton, a frame of another size).
core::Result<std::vector<std::uint8_t>> format_pose(const codec::Clip& clip);
/// format_pose() written atomically to `path`.
core::Result<void> export_pose(const codec::Clip& clip, const std::string& path);

/// The same file frame by frame, in constant memory (`signts demux -o
/// clip.pose`, `signts receive -o clip.pose`): create() writes the header,
/// add() each frame's points, finish() the confidences (kept in a temporary
/// file until then: the format puts them after every frame's points) and the
/// frame count, and commits; without finish() nothing appears under `path`.
class PoseStreamWriter {
 public:
  /// Errors: as format_pose(); InvalidArgument for `-` (the frame count is
  /// written last, in front); Io when the file cannot be made.
  static core::Result<PoseStreamWriter> create(const std::string& path, const codec::Skeleton& skeleton,
                                               codec::FrameRate rate);
  PoseStreamWriter(PoseStreamWriter&&) noexcept;
  ~PoseStreamWriter();
  core::Result<void> add(const codec::Frame& frame);
  core::Result<void> finish();
  std::uint64_t frames() const;

 private:
  struct Impl;
  explicit PoseStreamWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace signts::import
