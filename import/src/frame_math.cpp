// SPDX-License-Identifier: MIT
#include "frame_math.hpp"

#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "signts/codec/rotation.hpp"

namespace signts::import::detail {

glm::dmat3 rotation_between(const glm::dvec3& a_in, const glm::dvec3& b_in) {
  const glm::dvec3 a = glm::normalize(a_in), b = glm::normalize(b_in);
  const double c = glm::dot(a, b);
  glm::dvec3 axis = glm::cross(a, b);
  const double s = glm::length(axis);
  if (s < 1e-9) {
    if (c > 0) return glm::dmat3(1.0);
    axis = glm::cross(a, glm::dvec3(0, 0, 1));
    if (glm::length(axis) < 1e-6) axis = glm::cross(a, glm::dvec3(0, 1, 0));
    axis = glm::normalize(axis);
    return glm::dmat3(glm::mat3_cast(glm::angleAxis(3.14159265358979323846, axis)));
  }
  return glm::dmat3(glm::mat3_cast(glm::angleAxis(std::atan2(s, c), axis / s)));
}

glm::dmat3 rotation_between_frontal_first(const glm::dvec3& a_in, const glm::dvec3& b_in) {
  const glm::dvec3 a = glm::normalize(a_in), b = glm::normalize(b_in);
  const glm::dvec2 pa(a.x, a.y), pb(b.x, b.y);
  if (glm::length(pa) < 0.3 || glm::length(pb) < 0.3) return rotation_between(a, b);
  const double angle = std::atan2(pa.x * pb.y - pa.y * pb.x, glm::dot(pa, pb));
  const glm::dmat3 rz(glm::mat3_cast(glm::angleAxis(angle, glm::dvec3(0, 0, 1))));
  return rotation_between(rz * a, b) * rz;
}

std::optional<glm::dmat3> frame_from_y(const glm::dvec3& y_in, const glm::dvec3& x_hint,
                                       const glm::dvec3& fallback_hint) {
  const double len = glm::length(y_in);
  if (!(len > 1e-9) || !std::isfinite(len)) return std::nullopt;
  const glm::dvec3 y = y_in / len;
  glm::dvec3 x = x_hint - glm::dot(x_hint, y) * y;
  if (glm::length(x) < 0.05 * std::max(glm::length(x_hint), 1e-12))
    x = fallback_hint - glm::dot(fallback_hint, y) * y;
  if (glm::length(x) < 1e-9) {
    x = std::fabs(y.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 0, 1);
    x = x - glm::dot(x, y) * y;
  }
  x = glm::normalize(x);
  return glm::dmat3(x, y, glm::cross(x, y));
}

GlobalPose global_pose(const codec::Skeleton& skeleton, const std::vector<codec::Bone>& local) {
  GlobalPose g;
  g.rotation.resize(local.size());
  g.position.resize(local.size());
  for (std::size_t b = 0; b < local.size(); ++b) {
    const glm::dmat3 r = axes_of(local[b]);
    const glm::dvec3 p(local[b].position);
    const int parent = skeleton.bones[b].parent;
    if (parent < 0) {
      g.rotation[b] = r;
      g.position[b] = p;
    } else {
      const auto pi = static_cast<std::size_t>(parent);
      g.rotation[b] = g.rotation[pi] * r;
      g.position[b] = g.position[pi] + g.rotation[pi] * p;
    }
  }
  return g;
}

void set_axes(codec::Bone& bone, const glm::dmat3& m) {
  const glm::mat3 f = codec::orthonormalize(glm::mat3(m));
  bone.x_axis = f[0];
  bone.y_axis = f[1];
  bone.z_axis = f[2];
}

glm::dmat3 axes_of(const codec::Bone& bone) {
  return glm::dmat3(glm::dvec3(bone.x_axis), glm::dvec3(bone.y_axis), glm::dvec3(bone.z_axis));
}

glm::dquat quat_of(const codec::Bone& bone) {
  return glm::dquat(codec::quat_from_matrix(glm::mat3(bone.x_axis, bone.y_axis, bone.z_axis)));
}

}  // namespace signts::import::detail
