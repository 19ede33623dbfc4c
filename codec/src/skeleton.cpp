// SPDX-License-Identifier: MIT
// The standard 78-bone avatar. The rest pose is defined in object space
// (joint position, end position and a hint for the X' axis) and converted to
// parent-local Bone values once. Figures are adult proportions in mm; see
// docs/format/skeleton.md for the table.
#include "signts/codec/skeleton.hpp"

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include "signts/core/assert.hpp"

namespace signts::codec {
namespace {

struct Def {
  std::string name;
  std::string parent;
  Group group;
  glm::vec3 head;    // joint, object space
  glm::vec3 tip;     // end of the bone, object space
  glm::vec3 x_hint;  // wanted direction of X' (made orthogonal to Y')
};

glm::vec3 mirror(glm::vec3 v) { return {-v.x, v.y, v.z}; }

void add_body(std::vector<Def>& d) {
  const glm::vec3 side{1, 0, 0}, fwd{0, 0, 1};
  d.push_back({"pelvis", "", Group::Body, {0, 1000, 0}, {0, 1100, 0}, side});
  d.push_back({"spine_lower", "pelvis", Group::Body, {0, 1100, 0}, {0, 1200, 0}, side});
  d.push_back({"spine_upper", "spine_lower", Group::Body, {0, 1200, 0}, {0, 1300, 0}, side});
  d.push_back({"chest", "spine_upper", Group::Body, {0, 1300, 0}, {0, 1430, 0}, side});
  d.push_back({"neck", "chest", Group::Body, {0, 1430, 0}, {0, 1530, 0}, side});
  d.push_back({"head", "neck", Group::Body, {0, 1530, 0}, {0, 1750, 0}, side});
  for (int s = 0; s < 2; ++s) {
    const std::string p = s == 0 ? "l_" : "r_";
    auto m = [s](glm::vec3 v) { return s == 0 ? v : mirror(v); };
    d.push_back({p + "clavicle", "chest", Group::Body, m({25, 1400, 20}), m({180, 1420, 0}), fwd});
    d.push_back({p + "upper_arm", p + "clavicle", Group::Body, m({180, 1420, 0}), m({185, 1130, 0}), fwd});
    d.push_back({p + "forearm", p + "upper_arm", Group::Body, m({185, 1130, 0}), m({180, 870, 0}), fwd});
  }
  for (int s = 0; s < 2; ++s) {
    const std::string p = s == 0 ? "l_" : "r_";
    auto m = [s](glm::vec3 v) { return s == 0 ? v : mirror(v); };
    d.push_back({p + "thigh", "pelvis", Group::Body, m({90, 980, 0}), m({92, 540, 0}), side});
    d.push_back({p + "shin", p + "thigh", Group::Body, m({92, 540, 0}), m({92, 100, 0}), side});
  }
}

void add_face(std::vector<Def>& d) {
  struct P {
    const char* name;
    glm::vec3 off;
  };
  // Offsets from the head joint (0, 1530, 0), head-local = object axes at rest.
  static const P kPoints[kFaceBones] = {
      {"forehead", {0, 150, 88}},          {"chin", {0, 5, 78}},
      {"mouth_left", {25, 42, 84}},        {"mouth_right", {-25, 42, 84}},
      {"lip_upper_outer", {0, 52, 96}},    {"lip_lower_outer", {0, 32, 94}},
      {"lip_upper_inner", {0, 47, 93}},    {"lip_lower_inner", {0, 38, 92}},
      {"eye_right_outer", {-45, 110, 76}}, {"eye_right_inner", {-15, 110, 83}},
      {"lid_right_upper", {-30, 116, 84}}, {"lid_right_lower", {-30, 104, 83}},
      {"eye_left_outer", {45, 110, 76}},   {"eye_left_inner", {15, 110, 83}},
      {"lid_left_upper", {30, 116, 84}},   {"lid_left_lower", {30, 104, 83}},
      {"brow_right_mid", {-35, 128, 86}},  {"brow_right_inner", {-14, 126, 90}},
      {"brow_left_mid", {35, 128, 86}},    {"brow_left_inner", {14, 126, 90}},
  };
  const glm::vec3 head{0, 1530, 0};
  for (const auto& p : kPoints)
    d.push_back({std::string("face_") + p.name,
                 "head",
                 Group::Face,
                 head + p.off,
                 head + p.off + glm::vec3{0, 0, 10},
                 {1, 0, 0}});
}

void add_hand(std::vector<Def>& d, bool left) {
  const std::string p = left ? "l_" : "r_";
  const Group g = left ? Group::LeftHand : Group::RightHand;
  auto m = [left](glm::vec3 v) { return left ? v : mirror(v); };
  const glm::vec3 wrist{180, 870, 0};
  // Joint chains from the wrist (left hand, hanging, palm toward the body, thumb forward).
  static const char* kFingers[5] = {"thumb", "index", "middle", "ring", "little"};
  static const glm::vec3 kChain[5][4] = {
      {{-10, -25, 25}, {-18, -55, 45}, {-22, -85, 55}, {-24, -110, 62}},
      {{0, -85, 25}, {0, -125, 27}, {0, -149, 28}, {0, -169, 28}},
      {{0, -88, 5}, {0, -132, 5}, {0, -160, 5}, {0, -181, 5}},
      {{0, -82, -14}, {0, -123, -15}, {0, -150, -16}, {0, -170, -16}},
      {{0, -74, -31}, {0, -106, -33}, {0, -125, -34}, {0, -143, -35}},
  };
  const glm::vec3 fwd{0, 0, 1};
  d.push_back({p + "wrist", p + "forearm", g, m(wrist), m(wrist + kChain[2][0]), fwd});
  for (int f = 0; f < 5; ++f) {
    glm::vec3 from = wrist;
    std::string parent = p + "wrist";
    for (int s = 0; s < 4; ++s) {
      const std::string name = p + kFingers[f] + std::to_string(s + 1);
      d.push_back({name, parent, g, m(from), m(wrist + kChain[f][s]), fwd});
      from = wrist + kChain[f][s];
      parent = name;
    }
  }
}

glm::mat3 frame_of(const Def& def) {
  const glm::vec3 y = glm::normalize(def.tip - def.head);
  const glm::vec3 x = glm::normalize(def.x_hint - glm::dot(def.x_hint, y) * y);
  return glm::mat3(x, y, glm::cross(x, y));
}

Skeleton build_standard() {
  std::vector<Def> defs;
  add_body(defs);
  add_face(defs);
  add_hand(defs, true);
  add_hand(defs, false);
  SIGNTS_ASSERT(defs.size() == kBoneCount, "standard skeleton must have 78 bones");
  Skeleton s;
  s.name = "signts-78";
  for (const auto& def : defs) {
    BoneInfo info{def.name, kNoParent, def.group};
    if (!def.parent.empty()) info.parent = s.find(def.parent);
    SIGNTS_ASSERT(def.parent.empty() || info.parent >= 0, "parent must come first");
    s.bones.push_back(info);
    const glm::mat3 global = frame_of(def);
    glm::mat3 local = global;
    glm::vec3 pos = def.head;
    if (info.parent >= 0) {
      const Def& pd = defs[static_cast<std::size_t>(info.parent)];
      const glm::mat3 pinv = glm::transpose(frame_of(pd));
      local = pinv * global;
      pos = pinv * (def.head - pd.head);
    }
    s.rest.push_back(Bone{glm::length(def.tip - def.head), local[0], local[1], local[2], pos});
  }
  return s;
}

}  // namespace

std::string_view group_name(Group g) {
  switch (g) {
    case Group::Body:
      return "body";
    case Group::Face:
      return "face";
    case Group::LeftHand:
      return "left_hand";
    case Group::RightHand:
      return "right_hand";
  }
  return "?";
}

GroupRange group_range(Group g) {
  switch (g) {
    case Group::Body:
      return {0, kBodyBones};
    case Group::Face:
      return {kBodyBones, kFaceBones};
    case Group::LeftHand:
      return {kBodyBones + kFaceBones, kHandBones};
    case Group::RightHand:
      return {kBodyBones + kFaceBones + kHandBones, kHandBones};
  }
  return {0, 0};
}

const Skeleton& Skeleton::standard() {
  static const Skeleton s = build_standard();
  return s;
}

int Skeleton::find(std::string_view bone_name) const {
  for (std::size_t i = 0; i < bones.size(); ++i)
    if (bones[i].name == bone_name) return static_cast<int>(i);
  return -1;
}

std::size_t wrist_bone(Group hand) { return group_range(hand).first; }

std::size_t finger_bone(Group hand, int finger, int segment) {
  return group_range(hand).first + 1 + static_cast<std::size_t>(finger * 4 + segment);
}

std::array<std::size_t, 10> fingertip_bones() {
  std::array<std::size_t, 10> out{};
  for (int f = 0; f < 5; ++f) {
    out[static_cast<std::size_t>(f)] = finger_bone(Group::LeftHand, f, 3);
    out[static_cast<std::size_t>(5 + f)] = finger_bone(Group::RightHand, f, 3);
  }
  return out;
}

}  // namespace signts::codec
