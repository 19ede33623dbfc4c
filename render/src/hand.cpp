// SPDX-License-Identifier: MIT
// Hands: a palm made of an ellipsoid, the metacarpals and a knuckle bar;
// thumb and fingers as tapered capsules, one per phalanx, so every joint
// bends visibly; a nail on each fingertip shows which way the finger faces.
//
// Wrist frame (skeleton.cpp rest pose): +Y runs from the wrist toward the
// knuckles, +X toward the thumb side, and the palm faces -Z on the left hand
// and +Z on the right hand (the frames are not mirrored, the positions are).
#include <cmath>

#include "avatar.hpp"

namespace signts::render {
namespace {

using codec::Bone;
using palette::kNail;
using palette::kSkin;

/// Radii (mm) at the base of each phalanx and at the fingertip, thumb..little.
constexpr float kRadii[5][4] = {
    {11.5f, 10.5f, 9.5f, 8.5f}, {9.5f, 8.8f, 8.0f, 7.0f}, {10.0f, 9.2f, 8.4f, 7.2f},
    {9.3f, 8.6f, 7.9f, 6.9f},   {8.3f, 7.6f, 7.0f, 6.2f},
};

void add_nail(const Bone& distal, float radius, float back, Mesh& m) {
  const glm::vec3 centre = at(distal, {0, 0.62f * distal.length, back * 0.72f * radius});
  m.ellipsoid(centre, axes_of(distal), {0.68f * radius, 0.36f * distal.length, 2.6f}, kNail);
}

void build_palm(std::span<const Bone> g, codec::Group hand, Mesh& m) {
  const Bone& wrist = g[codec::wrist_bone(hand)];
  m.ellipsoid(at(wrist, {-3, 44, 0}), axes_of(wrist), {37, 47, 16}, kSkin);
  m.capsule(at(wrist, {0, -12, 0}), at(wrist, {0, 10, 0}), 24, 26, kSkin);  // wrist
  for (int f = 1; f < 5; ++f) {                                             // metacarpals of index..little
    const Bone& meta = g[codec::finger_bone(hand, f, 0)];
    const glm::vec3 mcp = tip_of(meta);
    m.capsule(meta.position + 0.3f * (mcp - meta.position), mcp, 10.5f, kRadii[f][0] + 1.5f, kSkin);
  }
  const glm::vec3 index_mcp = tip_of(g[codec::finger_bone(hand, 1, 0)]);
  const glm::vec3 little_mcp = tip_of(g[codec::finger_bone(hand, 4, 0)]);
  m.capsule(index_mcp, little_mcp, 11, 10, kSkin);  // knuckles
  const Bone& thumb_meta = g[codec::finger_bone(hand, 0, 0)];
  m.capsule(at(wrist, {6, 14, 0}), tip_of(thumb_meta), 17, kRadii[0][0] + 1.5f, kSkin);  // thenar
}

void build_fingers(std::span<const Bone> g, codec::Group hand, Mesh& m) {
  const float back = hand == codec::Group::LeftHand ? 1.0f : -1.0f;
  for (int f = 0; f < 5; ++f) {
    m.sphere(g[codec::finger_bone(hand, f, 1)].position, kRadii[f][0], kSkin);  // knuckle
    for (int s = 1; s < 4; ++s) {  // each joint sphere once: the end of one phalanx starts the next
      const Bone& b = g[codec::finger_bone(hand, f, s)];
      m.frustum(b.position, tip_of(b), kRadii[f][s - 1], kRadii[f][s], kSkin);
      m.sphere(tip_of(b), kRadii[f][s], kSkin);
    }
    add_nail(g[codec::finger_bone(hand, f, 3)], kRadii[f][3], back, m);
  }
}

}  // namespace

void build_hand(std::span<const Bone> global, codec::Group hand, Mesh& mesh) {
  build_palm(global, hand, mesh);
  build_fingers(global, hand, mesh);
}

}  // namespace signts::render
