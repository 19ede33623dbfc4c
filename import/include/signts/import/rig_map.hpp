// SPDX-License-Identifier: MIT
#pragma once
// Which source (BVH) joint drives which of our 78 bones. Built-in maps cover
// the rigs in shared/data/motion and our own export; any other rig is
// described by a text file (docs/format/import.md §Mapping file):
//
//   # comment
//   rig   MyRig                        name shown in the clip's "source" meta
//   bone  l_upper_arm  LeftArm [TIP]   our bone <- source joint; TIP = source joint
//                                      at the bone's far end (default: found)
//   option pin_root                    hand-only rigs: ignore the root's motion
//   option positions                   take joint positions from position channels
//   option signts_rest                 zero pose = our rest pose (files from signts export)
#include <string>
#include <string_view>
#include <vector>

#include "signts/core/result.hpp"

namespace signts::import {

struct BoneMapEntry {
  std::string bone;   ///< our bone name (Skeleton::standard())
  std::string joint;  ///< source joint name
  std::string tip;    ///< optional source joint at the bone's far end
};

struct RigMap {
  std::string name;  ///< "cc-base", "manipnet-left", "signts-78", or the file's rig
  std::vector<BoneMapEntry> entries;
  bool pin_root = false;     ///< hands-only: the root (wrist) keeps our rest orientation
  bool positions = false;    ///< joint positions from position channels (our own rig)
  bool signts_rest = false;  ///< the source's zero pose is our rest pose: no rest alignment
};

/// Parses a mapping file. Errors: Syntax (unknown keyword, missing field),
/// BadValue (a bone name we do not have, a bone mapped twice), with line:column.
core::Result<RigMap> parse_rig_map(std::string_view text);

/// The built-in map for a BVH whose joint names are `joint_names`, or an
/// error (NotFound) when no built-in rig matches. `hint` (usually the file
/// name) picks the side of a hand-only rig ("left"/"right" in it; default left).
core::Result<RigMap> builtin_rig_map(const std::vector<std::string>& joint_names, std::string_view hint);

}  // namespace signts::import
