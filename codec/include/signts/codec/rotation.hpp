// SPDX-License-Identifier: MIT
#pragma once
// Rotation helpers shared by the codecs, the evaluator and the importers.
//
// READ ME FIRST: glm::quat is constructed as glm::quat(w, x, y, z) but the
// bitstreams send components in the order qx qy qz qw. A rotation matrix's
// columns are the bone's X', Y', Z' axes in the parent's frame.
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

namespace signts::codec {

/// Nearest rotation to a possibly noisy, non-orthonormal, or reflected axis
/// triple: polar decomposition by Higham's iteration when the input is not
/// orthonormal to 1e-5, a reflection is turned into a rotation by flipping Z',
/// degenerate input (zero or parallel axes) falls back to Gram-Schmidt from the
/// usable axes, then identity. Always returns an orthonormal right-handed matrix.
glm::mat3 orthonormalize(const glm::mat3& m);

/// Unit quaternion of a rotation matrix (Shepperd's method: branch on the largest
/// of trace and diagonal, so no case loses precision), in canonical sign.
/// The input is re-orthonormalised first (orthonormalize()).
glm::quat quat_from_matrix(const glm::mat3& m);

/// Canonical sign: w > 0; if w == 0, the first non-zero of x, y, z is positive.
/// q and -q are the same rotation; the canonical one is unique.
glm::quat canonical(glm::quat q);

/// Rotation matrix of a quaternion (normalised first; a zero quaternion gives identity).
glm::mat3 matrix_from_quat(glm::quat q);

/// Angle in degrees of the rotation taking a to b (0..180).
double angle_between_deg(const glm::quat& a, const glm::quat& b);

}  // namespace signts::codec
