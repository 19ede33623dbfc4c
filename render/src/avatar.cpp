// SPDX-License-Identifier: MIT
// Torso, arms and legs. Bone indices follow the standard order (body 0-15).
#include "avatar.hpp"

#include <iterator>

#include "signts/core/assert.hpp"

namespace signts::render {
namespace {

using codec::Bone;
using palette::kCloth;
using palette::kSkin;
using palette::kTrousers;

enum Body : std::size_t {
  kPelvis = 0,
  kSpineLower,
  kSpineUpper,
  kChest,
  kNeck,
  kHead,
  kLClavicle,
  kLUpperArm,
  kLForearm,
  kRClavicle,
  kRUpperArm,
  kRForearm,
  kLThigh,
  kLShin,
  kRThigh,
  kRShin,
};

/// A torso cross-section: `offset` mm along bone `bone`'s Y axis, radii in
/// its X (side) and Z (front / back) directions.
struct Section {
  std::size_t bone;
  float offset, rx, rz_front, rz_back;
};

/// From the hips to the base of the neck; each section follows its spine
/// bone, so the torso bends and sways with the spine.
constexpr Section kTorso[] = {
    {kPelvis, -70, 120, 80, 85},   {kPelvis, 30, 150, 100, 104},    {kSpineLower, 50, 138, 92, 96},
    {kSpineUpper, 0, 140, 95, 96}, {kSpineUpper, 60, 148, 102, 98}, {kChest, 30, 158, 108, 98},
    {kChest, 85, 163, 106, 96},    {kChest, 120, 152, 92, 86},      {kChest, 142, 118, 76, 74},
    {kNeck, 22, 66, 56, 58},       {kNeck, 32, 54, 48, 50},
};

void build_torso(std::span<const Bone> g, Mesh& m) {
  Ring rings[std::size(kTorso)];
  for (std::size_t i = 0; i < std::size(kTorso); ++i) {
    const Section& s = kTorso[i];
    const Bone& b = g[s.bone];
    rings[i] = Ring{b.position + b.y_axis * s.offset, b.x_axis, b.z_axis, s.rx, s.rz_front, s.rz_back};
  }
  m.loft(rings, static_cast<int>(std::size(kTorso)), 40, kCloth);
  const Bone& neck = g[kNeck];
  m.capsule(at(neck, {0, -10, 2}), tip_of(neck), 50, 46, kSkin);
}

void build_arm(std::span<const Bone> g, std::size_t clavicle, Mesh& m) {
  const Bone& cl = g[clavicle];
  const Bone& upper = g[clavicle + 1];
  const Bone& fore = g[clavicle + 2];
  m.capsule(cl.position, tip_of(cl), 40, 46, kCloth);
  m.capsule(upper.position, tip_of(upper), 47, 39, kCloth);
  m.capsule(fore.position, tip_of(fore), 39, 29, kCloth);
}

void build_legs(std::span<const Bone> g, Mesh& m) {
  for (std::size_t thigh : {kLThigh, kRThigh}) {
    m.capsule(g[thigh].position, tip_of(g[thigh]), 72, 56, kTrousers);
    m.capsule(g[thigh + 1].position, tip_of(g[thigh + 1]), 54, 42, kTrousers);
  }
}

}  // namespace

void build_avatar(std::span<const Bone> global, Mesh& mesh) {
  SIGNTS_ASSERT(global.size() == codec::kBoneCount, "the avatar needs the 78 standard bones");
  build_legs(global, mesh);
  build_torso(global, mesh);
  build_arm(global, kLClavicle, mesh);
  build_arm(global, kRClavicle, mesh);
  build_hand(global, codec::Group::LeftHand, mesh);
  build_hand(global, codec::Group::RightHand, mesh);
  build_head(global, mesh);
}

}  // namespace signts::render
