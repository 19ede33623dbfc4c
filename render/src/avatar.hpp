// SPDX-License-Identifier: MIT
#pragma once
// The avatar's shape: which primitive goes around which bone. Input is the
// 78 bones in object space (BoneSet::to_global()), in the standard order
// (codec/include/signts/codec/skeleton.hpp); sizes are in mm.
#include <span>

#include "mesh.hpp"
#include "signts/codec/skeleton.hpp"

namespace signts::render {

/// Palette of the avatar (dark clothing, as broadcast signers wear, so the
/// hands and face stand out).
namespace palette {
inline constexpr Rgb kSkin{226, 176, 142};
inline constexpr Rgb kCloth{40, 46, 66};
inline constexpr Rgb kTrousers{32, 34, 42};
inline constexpr Rgb kHair{58, 40, 30};
inline constexpr Rgb kLips{178, 90, 86};
inline constexpr Rgb kBrow{64, 44, 34};
inline constexpr Rgb kEyeWhite{238, 236, 230};
inline constexpr Rgb kIris{72, 52, 36};
inline constexpr Rgb kMouth{70, 22, 28};
inline constexpr Rgb kNail{232, 190, 170};
}  // namespace palette

/// Adds the whole avatar. Asserts there are codec::kBoneCount bones.
void build_avatar(std::span<const codec::Bone> global, Mesh& mesh);
/// Head, hair, ears and the face features driven by the face points.
void build_head(std::span<const codec::Bone> global, Mesh& mesh);
/// Palm, thumb and fingers of one hand.
void build_hand(std::span<const codec::Bone> global, codec::Group hand, Mesh& mesh);

/// Frame helpers shared by the builders.
inline glm::mat3 axes_of(const codec::Bone& b) { return glm::mat3(b.x_axis, b.y_axis, b.z_axis); }
inline glm::vec3 tip_of(const codec::Bone& b) { return b.position + b.y_axis * b.length; }
/// A point given in bone `b`'s frame.
inline glm::vec3 at(const codec::Bone& b, glm::vec3 local) { return b.position + axes_of(b) * local; }

}  // namespace signts::render
