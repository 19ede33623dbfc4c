// SPDX-License-Identifier: MIT
#pragma once
// .pose export: a clip of our 78 bones as pose-format v0.2 keypoints in the
// MediaPipe Holistic layout (docs/format/import.md §4.1).
#include <cstdint>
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

}  // namespace signts::import
