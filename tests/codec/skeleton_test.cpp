// SPDX-License-Identifier: MIT
#include "signts/codec/skeleton.hpp"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <set>

#include "signts/codec/bone_set.hpp"

using namespace signts::codec;

TEST(Skeleton, HasSeventyEightBonesInTheDocumentsGroups) {
  const Skeleton& s = Skeleton::standard();
  ASSERT_EQ(s.size(), 78u);
  std::size_t count[kGroupCount] = {};
  for (const auto& b : s.bones) ++count[static_cast<std::size_t>(b.group)];
  EXPECT_EQ(count[0], 16u);
  EXPECT_EQ(count[1], 20u);
  EXPECT_EQ(count[2], 21u);
  EXPECT_EQ(count[3], 21u);
  for (std::size_t g = 0; g < kGroupCount; ++g) {
    const auto r = group_range(static_cast<Group>(g));
    for (std::size_t i = r.first; i < r.first + r.count; ++i)
      EXPECT_EQ(static_cast<std::size_t>(s.bones[i].group), g) << i;
  }
}

TEST(Skeleton, NamesAreUniqueAndParentsComeFirst) {
  const Skeleton& s = Skeleton::standard();
  std::set<std::string> names;
  for (std::size_t i = 0; i < s.size(); ++i) {
    names.insert(s.bones[i].name);
    EXPECT_LT(s.bones[i].parent, static_cast<int>(i));
  }
  EXPECT_EQ(names.size(), 78u);
  EXPECT_EQ(s.bones[0].parent, kNoParent);
  EXPECT_EQ(s.bones[static_cast<std::size_t>(s.find("l_wrist"))].parent, s.find("l_forearm"));
  EXPECT_EQ(s.bones[static_cast<std::size_t>(s.find("face_chin"))].parent, s.find("head"));
}

TEST(Skeleton, RestPoseHasRealisticLengthsInMillimetres) {
  const Skeleton& s = Skeleton::standard();
  auto len = [&](const char* n) { return s.rest[static_cast<std::size_t>(s.find(n))].length; };
  EXPECT_NEAR(len("l_upper_arm"), 290, 5);
  EXPECT_NEAR(len("r_forearm"), 260, 5);
  EXPECT_NEAR(len("l_index2"), 40, 3);
  EXPECT_NEAR(len("r_little4"), 18, 3);
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_GT(s.rest[i].length, 5.0f) << s.bones[i].name;
    EXPECT_LT(s.rest[i].length, 500.0f) << s.bones[i].name;
  }
}

TEST(Skeleton, RestPoseAxesAreOrthonormalAndRightHanded) {
  for (const Bone& b : Skeleton::standard().rest) {
    EXPECT_NEAR(glm::length(b.x_axis), 1.0f, 1e-6f);
    EXPECT_NEAR(glm::dot(b.x_axis, b.y_axis), 0.0f, 1e-6f);
    EXPECT_NEAR(glm::length(glm::cross(b.x_axis, b.y_axis) - b.z_axis), 0.0f, 1e-6f);
  }
}

TEST(Skeleton, RestPoseWristsHangBesideTheHips) {
  BoneSet set;
  set.to_global();
  const auto& s = Skeleton::standard();
  const auto lw = set.bone(static_cast<std::size_t>(s.find("l_wrist"))).position;
  const auto rw = set.bone(static_cast<std::size_t>(s.find("r_wrist"))).position;
  EXPECT_NEAR(lw.x, 180, 1e-3);
  EXPECT_NEAR(lw.y, 870, 1e-3);
  EXPECT_NEAR(rw.x, -180, 1e-3);
  const auto tip = set.bone(fingertip_bones()[1]);  // left index distal
  EXPECT_LT(glm::length(tip.position + tip.length * tip.y_axis - lw), 200.0f);
}
