// SPDX-License-Identifier: MIT
#pragma once
// Small rotation helpers for retargeting and fitting (double precision).
// Matrices are glm column-major: m[c] is column c = the image of axis c.
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>
#include <optional>
#include <vector>

#include "signts/codec/clip.hpp"

namespace signts::import::detail {

/// Rotation taking unit vector a to unit vector b by the shortest arc; for
/// opposite vectors, a half turn about an axis perpendicular to a (chosen
/// deterministically, preferring the Z axis, then Y).
glm::dmat3 rotation_between(const glm::dvec3& a, const glm::dvec3& b);
/// Rotation taking a to b, first about +Z (the avatar's forward axis) so that
/// the projections on the frontal (XY) plane agree, then by the shortest arc.
/// A limb swung within the frontal plane (T-pose to arms-down, or a rig whose
/// zero pose points every bone up) keeps its front facing forward.
glm::dmat3 rotation_between_frontal_first(const glm::dvec3& a, const glm::dvec3& b);
/// Orthonormal frame with Y' along `y` and X' as close to `x_hint` as
/// possible; `fallback_hint` is used when x_hint is (nearly) parallel to y.
/// Returns nullopt when y is (nearly) zero.
std::optional<glm::dmat3> frame_from_y(const glm::dvec3& y, const glm::dvec3& x_hint,
                                       const glm::dvec3& fallback_hint);

/// Rest pose of the skeleton in object space: rotation and joint position per bone.
struct GlobalPose {
  std::vector<glm::dmat3> rotation;
  std::vector<glm::dvec3> position;
};
GlobalPose global_pose(const codec::Skeleton& skeleton, const std::vector<codec::Bone>& local);

/// Sets `bone`'s axes from a rotation matrix (normalised, float).
void set_axes(codec::Bone& bone, const glm::dmat3& m);
glm::dmat3 axes_of(const codec::Bone& bone);
glm::dquat quat_of(const codec::Bone& bone);

}  // namespace signts::import::detail
