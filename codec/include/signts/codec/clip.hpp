// SPDX-License-Identifier: MIT
#pragma once
// A motion clip: a skeleton, a frame rate and frames of local bone values,
// each frame with per-group validity flags (data missing at capture).
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "signts/codec/skeleton.hpp"

namespace signts::codec {

/// Frame rate as a ratio, e.g. 25/1 or 30000/1001.
struct FrameRate {
  std::uint32_t num = 25;
  std::uint32_t den = 1;
  double fps() const { return static_cast<double>(num) / static_cast<double>(den); }
  bool valid() const { return num > 0 && den > 0; }
  bool operator==(const FrameRate&) const = default;
};

struct Frame {
  std::vector<Bone> bones;               ///< kBoneCount values, local space
  std::uint8_t valid = kAllGroupsValid;  ///< bit (1 << Group) set when the group was captured
  /// Presentation time on the programme clock (90 kHz, unwrapped), when the
  /// frame came from a transport stream; written in the BAF frame line.
  std::optional<std::int64_t> pts_90k;
  bool group_valid(Group g) const { return (valid >> static_cast<unsigned>(g)) & 1u; }
  bool operator==(const Frame&) const = default;
};

struct Clip {
  Skeleton skeleton = Skeleton::standard();
  FrameRate rate;
  /// Ordered key/value notes (source, smoothing, resampling); written in the BAF header.
  std::vector<std::pair<std::string, std::string>> meta;
  std::vector<Frame> frames;

  double duration_s() const { return static_cast<double>(frames.size()) / rate.fps(); }
  /// Value of a meta key, or empty.
  std::string meta_value(const std::string& key) const;
  void set_meta(const std::string& key, const std::string& value);
};

/// A frame holding the skeleton's rest pose, all groups valid.
Frame rest_frame(const Skeleton& skeleton);

}  // namespace signts::codec
