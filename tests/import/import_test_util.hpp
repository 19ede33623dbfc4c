// SPDX-License-Identifier: MIT
#pragma once
// Shared helpers for the import tests: plausibility checks on imported clips.
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <string>
#include <vector>

#include "signts/codec/clip.hpp"
#include "signts/codec/generator.hpp"
#include "signts/codec/rotation.hpp"

namespace signts::import::test {

/// The generator's signing-like motion, `seconds` long, at 25 fps.
inline codec::Clip generated(double seconds) {
  codec::GeneratorOptions o;
  o.seconds = seconds;
  return codec::generate_motion(o);
}

/// Object-space joint positions of one frame.
inline std::vector<glm::vec3> joint_positions(const codec::Clip& clip, const codec::Frame& f) {
  const auto& sk = clip.skeleton;
  std::vector<glm::mat3> rot(sk.size());
  std::vector<glm::vec3> pos(sk.size());
  for (std::size_t b = 0; b < sk.size(); ++b) {
    const glm::mat3 r(f.bones[b].x_axis, f.bones[b].y_axis, f.bones[b].z_axis);
    const int p = sk.bones[b].parent;
    rot[b] = p < 0 ? r : rot[static_cast<std::size_t>(p)] * r;
    pos[b] = p < 0
                 ? f.bones[b].position
                 : pos[static_cast<std::size_t>(p)] + rot[static_cast<std::size_t>(p)] * f.bones[b].position;
  }
  return pos;
}

/// Tip (end) of a bone in object space.
inline glm::vec3 bone_tip(const codec::Clip& clip, const codec::Frame& f, std::size_t bone) {
  const auto& sk = clip.skeleton;
  glm::mat3 r(1.0f);
  std::vector<std::size_t> chain;
  for (int b = static_cast<int>(bone); b >= 0; b = sk.bones[static_cast<std::size_t>(b)].parent)
    chain.push_back(static_cast<std::size_t>(b));
  glm::vec3 p(0.0f);
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    p += r * f.bones[*it].position;
    r = r * glm::mat3(f.bones[*it].x_axis, f.bones[*it].y_axis, f.bones[*it].z_axis);
  }
  return p + r * glm::vec3(0, f.bones[bone].length, 0);
}

inline glm::quat local_quat(const codec::Bone& b) {
  return codec::quat_from_matrix(glm::mat3(b.x_axis, b.y_axis, b.z_axis));
}

}  // namespace signts::import::test
