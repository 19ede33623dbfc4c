// SPDX-License-Identifier: MIT
#include "signts/codec/bone_set.hpp"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <random>

using namespace signts::codec;

namespace {
std::vector<Bone> random_pose(std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<Bone> bones = Skeleton::standard().rest;
  for (auto& b : bones) {
    const glm::quat q = glm::normalize(glm::quat(u(rng), u(rng), u(rng), u(rng)));
    const glm::mat3 m = glm::mat3_cast(q);
    b.x_axis = m[0];
    b.y_axis = m[1];
    b.z_axis = m[2];
    b.position += glm::vec3(u(rng), u(rng), u(rng)) * 10.0f;
  }
  return bones;
}
}  // namespace

TEST(BoneSet, LocalGlobalLocalRoundTripHoldsToFloatPrecisionOnEveryBone) {
  std::mt19937 rng(3);
  float worst_axis = 0, worst_pos = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const auto pose = random_pose(rng);
    BoneSet set(Skeleton::standard(), pose);
    set.to_global();
    EXPECT_EQ(set.space(), Space::Global);
    set.to_local();
    for (std::size_t i = 0; i < pose.size(); ++i) {
      const Bone& a = pose[i];
      const Bone& b = set.bone(i);
      worst_axis = std::max({worst_axis, glm::length(a.x_axis - b.x_axis), glm::length(a.y_axis - b.y_axis),
                             glm::length(a.z_axis - b.z_axis)});
      worst_pos = std::max(worst_pos, glm::length(a.position - b.position));
      EXPECT_EQ(a.length, b.length);
    }
  }
  // Float epsilon is 1.2e-7; chains are up to 11 bones deep.
  EXPECT_LT(worst_axis, 5e-6f);
  EXPECT_LT(worst_pos, 5e-3f);  // mm, on positions up to ~1.8 m from the origin
}

TEST(BoneSet, GlobalRestPoseChainsAddUp) {
  BoneSet set;
  set.to_global();
  const Skeleton& s = Skeleton::standard();
  // The child joint of a straight chain sits at parent joint + length * Y'.
  const Bone& upper = set.bone(static_cast<std::size_t>(s.find("l_upper_arm")));
  const Bone& fore = set.bone(static_cast<std::size_t>(s.find("l_forearm")));
  EXPECT_LT(glm::length(upper.position + upper.length * upper.y_axis - fore.position), 1e-3f);
}

TEST(BoneSet, GetAndSetSeveralBones) {
  BoneSet set;
  EXPECT_EQ(set.bone_count(), 78u);
  Bone b;
  b.length = 42;
  const std::vector<Bone> two = {b, b};
  set.set_bones(36, two);
  EXPECT_EQ(set.bone(36).length, 42.0f);
  EXPECT_EQ(set.bone(37).length, 42.0f);
  EXPECT_NE(set.bone(38).length, 42.0f);
}

TEST(BoneSet, RedefiningTheHierarchyKeepsTheGlobalPose) {
  std::mt19937 rng(5);
  BoneSet set(Skeleton::standard(), random_pose(rng));
  set.to_global();
  const std::vector<Bone> global(set.bones().begin(), set.bones().end());
  auto parents = set.hierarchy();
  parents[static_cast<std::size_t>(Skeleton::standard().find("l_wrist"))] =
      0;  // hand straight under the pelvis
  ASSERT_TRUE(set.set_hierarchy(parents));
  set.to_local();
  set.to_global();
  for (std::size_t i = 0; i < global.size(); ++i)
    EXPECT_LT(glm::length(global[i].position - set.bone(i).position), 5e-3f) << i;
}

TEST(BoneSet, RejectsCyclesAndBadIndices) {
  BoneSet set;
  auto parents = set.hierarchy();
  parents[0] = 1;  // pelvis under spine_lower, which is under pelvis
  auto r = set.set_hierarchy(parents);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, signts::core::ErrorCode::InvalidArgument);
  parents = set.hierarchy();
  parents[3] = 200;
  EXPECT_FALSE(set.set_hierarchy(parents));
  EXPECT_FALSE(set.set_hierarchy(std::vector<int>(5, -1)));
}
