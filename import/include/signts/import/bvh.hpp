// SPDX-License-Identifier: MIT
#pragma once
// BVH (Biovision Hierarchy) reader and writer, as described in
// docs/format/import.md §BVH and /work/shared/notes/motion-formats.md §4.1.
//
// READ ME FIRST: a joint's local rotation is the product of its rotation
// channels in the order listed, R = R_c1 · R_c2 · R_c3 (column vectors,
// degrees). Its global transform is parent · translate(offset, or the position
// channels when present) · R. Values are kept as read (no unit conversion).
#include <cstddef>
#include <cstdint>
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "signts/codec/clip.hpp"
#include "signts/core/result.hpp"

namespace signts::import {

enum class BvhChannel : std::uint8_t { XPosition, YPosition, ZPosition, XRotation, YRotation, ZRotation };

struct BvhJoint {
  std::string name;
  int parent = -1;                     ///< index in BvhData::joints, -1 for a root
  glm::dvec3 offset{0.0};              ///< from the parent joint, parent's frame, file units
  std::vector<BvhChannel> channels;    ///< in file order
  std::size_t first_channel = 0;       ///< index of its first value in a frame
  std::optional<glm::dvec3> end_site;  ///< "End Site" offset, when the joint has one
  std::uint32_t line = 0;              ///< line of the ROOT/JOINT keyword (for messages)
};

struct BvhData {
  std::vector<BvhJoint> joints;      ///< depth-first file order: parents before children
  std::size_t channel_count = 0;     ///< values per frame
  double frame_time_s = 0;           ///< "Frame Time:"
  double frame_time_rounding_s = 0;  ///< half a unit of its last written decimal ("0.016667": 5e-7)
  std::size_t frame_count = 0;
  std::vector<float> values;              ///< frame_count × channel_count, frame-major
  std::vector<std::uint32_t> frame_line;  ///< per frame read: its line in the text (for messages)

  std::span<const float> frame(std::size_t f) const {
    return std::span<const float>(values).subspan(f * channel_count, channel_count);
  }
  int find(std::string_view joint_name) const;
};

/// Parses BVH text. Any channel count (0..6) and order per joint, tabs or
/// spaces, "Frames: N" on one line or split. Errors carry line:column
/// (Syntax: unexpected token or non-number; BadCount: a data line with the
/// wrong number of values, more or fewer frame lines than "Frames:";
/// BadValue: non-finite numbers, frame time <= 0; Truncated: the text ends
/// inside the hierarchy). Limits: 4096 joints, nesting 256.
core::Result<BvhData> parse_bvh(std::string_view text);

/// Local rotation of joint `j` in frame `f` (channels applied in file order),
/// and its translation (offset, with position channels replacing components).
glm::dmat3 bvh_local_rotation(const BvhData& bvh, std::size_t j, std::span<const float> frame);
glm::dvec3 bvh_local_translation(const BvhData& bvh, std::size_t j, std::span<const float> frame);
/// Euler matrix for one axis channel, angle in degrees.
glm::dmat3 axis_rotation(BvhChannel axis, double degrees);

/// Writes a clip of our 78-bone skeleton as BVH: joints named as our bones,
/// OFFSETs in mm (the rest pose in object space, so zero rotations = our rest
/// pose), channels "Zrotation Xrotation Yrotation" (root: X/Y/Z position
/// first), plus position channels on joints whose position ever leaves the
/// rest value (face points). Leaves get an End Site at the bone tip.
/// docs/format/import.md §BVH export.
std::string format_bvh(const codec::Clip& clip);
/// format_bvh() written atomically to `path`.
core::Result<void> export_bvh(const codec::Clip& clip, const std::string& path);

}  // namespace signts::import
