// SPDX-License-Identifier: MIT
#pragma once
// The 78-bone signing avatar (docs/format/skeleton.md).
//
// READ ME FIRST: object space is right-handed, +Y up, +Z forward (out of the
// avatar's chest, toward the camera), +X to the avatar's LEFT; units are
// millimetres. Every bone extends from its joint along its local +Y axis by
// `length`. Bone values (Bone) are given in the parent's frame; the root's
// parent frame is object space. Bone indices are grouped and ordered as the
// v1 bitstream sends them: body 0-15, face 16-35, left hand 36-56, right hand 57-77.
#include <array>
#include <cstddef>
#include <cstdint>
#include <glm/vec3.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace signts::codec {

inline constexpr std::size_t kBoneCount = 78;
inline constexpr std::size_t kBodyBones = 16;
inline constexpr std::size_t kFaceBones = 20;
inline constexpr std::size_t kHandBones = 21;
inline constexpr int kNoParent = -1;

/// Bone groups; also the per-frame validity flags (bit = 1 << group).
enum class Group : std::uint8_t { Body = 0, Face = 1, LeftHand = 2, RightHand = 3 };
inline constexpr std::size_t kGroupCount = 4;
inline constexpr std::uint8_t kAllGroupsValid = 0x0F;
std::string_view group_name(Group g);  ///< "body", "face", "left_hand", "right_hand"

/// First bone index and bone count of a group.
struct GroupRange {
  std::size_t first;
  std::size_t count;
};
GroupRange group_range(Group g);

/// The 13 BAF parameters of one bone, in the document's order: length;
/// axes X', Y', Z' of the bone's frame expressed in the parent's frame (the
/// columns of the rotation matrix); position of the joint in the parent's frame.
struct Bone {
  float length = 0;
  glm::vec3 x_axis{1, 0, 0};
  glm::vec3 y_axis{0, 1, 0};
  glm::vec3 z_axis{0, 0, 1};
  glm::vec3 position{0, 0, 0};
  bool operator==(const Bone&) const = default;
};
inline constexpr std::size_t kBoneParams = 13;

struct BoneInfo {
  std::string name;
  int parent = kNoParent;  ///< index of the parent bone, kNoParent for the root
  Group group = Group::Body;
};

/// Hierarchy, names, groups and rest pose of an avatar. The standard one is
/// `Skeleton::standard()`; importers may change rest lengths and offsets but
/// keep the 78 bones, their order and their parents.
struct Skeleton {
  std::string name;             ///< "signts-78"
  std::vector<BoneInfo> bones;  ///< kBoneCount entries
  std::vector<Bone> rest;       ///< rest pose, local (parent) space

  static const Skeleton& standard();
  /// Index of a bone by name, or -1.
  int find(std::string_view bone_name) const;
  std::size_t size() const { return bones.size(); }
};

/// Indices of the ten fingertip (distal) bones: left thumb..little, right thumb..little.
std::array<std::size_t, 10> fingertip_bones();
/// Index of the first bone of finger `finger` (0 thumb .. 4 little) of a hand.
std::size_t finger_bone(Group hand, int finger, int segment);
/// Index of the wrist bone of a hand.
std::size_t wrist_bone(Group hand);

}  // namespace signts::codec
