// SPDX-License-Identifier: MIT
#pragma once
// Which source (BVH) joint drives which of our 78 bones. Built-in maps cover
// the rigs in shared/data/motion and our own export; any other rig is
// described by a text file (docs/format/import.md §Mapping file):
//
//   # comment
//   rig   MyRig                        name shown in the clip's "source" meta
//   bone  l_upper_arm  LeftArm [TIP]   our bone <- source joint; TIP = source joint
//                                      at the bone's far end (default: found);
//                                      names with blanks in double quotes
//   option pin_root                    hand-only rigs: ignore the root's motion
//   option positions                   take joint positions from position channels
//   option signts_rest                 zero pose = our rest pose (files from signts export)
#include <string>
#include <string_view>
#include <vector>

#include "signts/core/result.hpp"
#include "signts/import/bvh.hpp"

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
  bool root_motion = true;   ///< body rigs: the pelvis follows the source's root translation
  /// How the map was made and what it lacks (guessed maps: one line per chain
  /// not found, e.g. "right arm: no forearm above hand 'Hand_R'"). Not written.
  std::vector<std::string> notes;
};

/// Parses a mapping file. Errors: Syntax (unknown keyword, missing field),
/// BadValue (a bone name we do not have, a bone mapped twice), with line:column.
core::Result<RigMap> parse_rig_map(std::string_view text);

/// The built-in map for a BVH whose joint names are `joint_names`, or an
/// error (NotFound) when no built-in rig matches. `hint` (usually the file
/// name) picks the side of a hand-only rig ("left"/"right" in it; default left).
core::Result<RigMap> builtin_rig_map(const std::vector<std::string>& joint_names, std::string_view hint);

/// A map for an unknown humanoid rig, guessed from its joint names and checked
/// against its hierarchy (docs/format/import.md §3.2): side markers (prefix,
/// suffix or infix, any case and separator), synonyms for each link, a chain
/// from the torso to each hand, fingers under the hand. `hint` (the file name)
/// gives the side of a hand-only rig whose names carry none. Chains that were
/// not found are listed in `notes`. Error NotFound, naming the missing chains,
/// when no humanoid chain (an arm, spine to head, or a hand with fingers) is found.
core::Result<RigMap> guess_rig_map(const BvhData& bvh, std::string_view hint);

/// The map as a mapping file (the `--map` format, parsed back by
/// parse_rig_map), with `comment` lines first. Joint names holding blanks,
/// '#' or nothing are written in double quotes.
std::string format_rig_map(const RigMap& map, const std::vector<std::string>& comment = {});

}  // namespace signts::import
