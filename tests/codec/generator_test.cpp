// SPDX-License-Identifier: MIT
#include "signts/codec/generator.hpp"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "signts/codec/bone_set.hpp"
#include "signts/codec/rotation.hpp"

using namespace signts::codec;

TEST(Generator, SameOptionsGiveTheSameClip) {
  GeneratorOptions o;
  o.seconds = 2;
  EXPECT_EQ(generate_motion(o).frames, generate_motion(o).frames);
  o.seed = 2;
  GeneratorOptions p;
  p.seconds = 2;
  EXPECT_NE(generate_motion(o).frames, generate_motion(p).frames);
}

TEST(Generator, EveryFingerJointAndFacePointMoves) {
  GeneratorOptions o;
  o.seconds = 10;
  const Clip c = generate_motion(o);
  ASSERT_EQ(c.frames.size(), 250u);
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    const Group g = c.skeleton.bones[b].group;
    if (b >= 12 && b < 16) continue;  // legs stand still
    double most = 0;
    const glm::quat r0 = quat_from_matrix(
        glm::mat3(c.frames[0].bones[b].x_axis, c.frames[0].bones[b].y_axis, c.frames[0].bones[b].z_axis));
    for (const auto& f : c.frames) {
      const auto& x = f.bones[b];
      most = std::max(most, angle_between_deg(r0, quat_from_matrix(glm::mat3(x.x_axis, x.y_axis, x.z_axis))));
      if (g == Group::Face)
        most = std::max(most, static_cast<double>(glm::length(x.position - c.frames[0].bones[b].position)));
    }
    if (g == Group::LeftHand || g == Group::RightHand) {
      const bool metacarpal = (b - group_range(g).first - 1) % 4 == 0 && b != group_range(g).first;
      if (!metacarpal) {
        EXPECT_GT(most, 5.0) << c.skeleton.bones[b].name;
      }
    } else if (g == Group::Face) {
      const std::string& n = c.skeleton.bones[b].name;
      if (n.find("eye") == std::string::npos) {
        EXPECT_GT(most, 0.5) << n;
      }
    }
  }
}

TEST(Generator, HandsStayInSigningSpaceWithinReach) {
  GeneratorOptions o;
  o.seconds = 10;
  const Clip c = generate_motion(o);
  for (const auto& f : c.frames) {
    BoneSet s(c.skeleton, f.bones);
    s.to_global();
    for (auto hand : {Group::LeftHand, Group::RightHand}) {
      const glm::vec3 w = s.bone(wrist_bone(hand)).position;
      const glm::vec3 shoulder = s.bone(hand == Group::LeftHand ? 7 : 10).position;
      EXPECT_LT(glm::length(w - shoulder), 560.0f);
    }
  }
}
