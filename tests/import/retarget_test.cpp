// SPDX-License-Identifier: MIT
// Retargeting transfers rotations: a bone points where the source bone points,
// whatever the source's rest pose (T-pose here, arms down in ours).
#include "../../import/src/retarget.hpp"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "import_test_util.hpp"
#include "signts/codec/skeleton.hpp"

namespace signts::import {
namespace {

// A T-pose rig in centimetres: arms along ±X, the left elbow bent 90° forward in frame 1.
const char* const kTPose =
    "HIERARCHY\nROOT Hips\n{\n OFFSET 0 100 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation "
    "Yrotation\n"
    " JOINT Chest\n {\n  OFFSET 0 40 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "  JOINT LArm\n  {\n   OFFSET 18 2 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "   JOINT LFore\n   {\n    OFFSET 29 0 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    End Site\n    {\n     OFFSET 26 0 0\n    }\n   }\n  }\n"
    "  JOINT RArm\n  {\n   OFFSET -18 2 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "   JOINT RFore\n   {\n    OFFSET -29 0 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    End Site\n    {\n     OFFSET -26 0 0\n    }\n   }\n  }\n }\n}\n"
    "MOTION\nFrames: 3\nFrame Time: 0.04\n"
    "0 100 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n"
    "0 100 0 0 0 0 0 0 0 -90 0 0 0 0 0 0 0 0 0 0 0\n"   // LArm Zrotation -90: the left arm hangs down
    "0 100 0 0 0 0 0 0 0 0 0 0 -90 0 0 0 0 0 0 0 0\n";  // LFore Zrotation -90: the forearm hangs down

const char* const kMap =
    "rig tpose\nbone chest Chest\nbone l_upper_arm LArm\nbone l_forearm LFore\nbone r_upper_arm RArm\nbone "
    "r_forearm RFore\n";

glm::vec3 direction(const codec::Clip& clip, std::size_t f, const char* bone) {
  const auto b = static_cast<std::size_t>(clip.skeleton.find(bone));
  const auto pos = test::joint_positions(clip, clip.frames[f]);
  return glm::normalize(test::bone_tip(clip, clip.frames[f], b) - pos[b]);
}

TEST(Retarget, BonesPointWhereTheSourceBonesPoint) {
  auto bvh = parse_bvh(kTPose);
  ASSERT_TRUE(bvh.ok()) << bvh.error().message();
  auto map = parse_rig_map(kMap);
  ASSERT_TRUE(map.ok()) << map.error().message();
  auto clip = detail::retarget_bvh(*bvh, *map);
  ASSERT_TRUE(clip.ok()) << clip.error().message();
  // Frame 0: T-pose, so our arms (down at rest) now point sideways.
  EXPECT_GT(glm::dot(direction(*clip, 0, "l_upper_arm"), glm::vec3(1, 0, 0)), 0.999f);
  EXPECT_GT(glm::dot(direction(*clip, 0, "l_forearm"), glm::vec3(1, 0, 0)), 0.999f);
  EXPECT_GT(glm::dot(direction(*clip, 0, "r_upper_arm"), glm::vec3(-1, 0, 0)), 0.999f);
  // Frame 1: LArm turned -90° about Z: the whole left arm points down, like our rest.
  EXPECT_GT(glm::dot(direction(*clip, 1, "l_upper_arm"), glm::vec3(0, -1, 0)), 0.999f);
  EXPECT_GT(glm::dot(direction(*clip, 1, "l_forearm"), glm::vec3(0, -1, 0)), 0.999f);
  // Frame 2: LFore turned -90° about Z (forearm hangs down from a horizontal upper arm).
  EXPECT_GT(glm::dot(direction(*clip, 2, "l_upper_arm"), glm::vec3(1, 0, 0)), 0.999f);
  EXPECT_GT(glm::dot(direction(*clip, 2, "l_forearm"), glm::vec3(0, -1, 0)), 0.999f);
  // Lengths and positions are ours; unmapped groups are flagged invalid.
  const auto ub = static_cast<std::size_t>(clip->skeleton.find("l_upper_arm"));
  EXPECT_EQ(clip->frames[1].bones[ub].length, clip->skeleton.rest[ub].length);
  EXPECT_EQ(clip->frames[1].bones[ub].position, clip->skeleton.rest[ub].position);
  EXPECT_TRUE(clip->frames[0].group_valid(codec::Group::Body));
  EXPECT_FALSE(clip->frames[0].group_valid(codec::Group::Face));
  EXPECT_FALSE(clip->frames[0].group_valid(codec::Group::LeftHand));
}

// A head whose only child sits at a "zero" offset with rounding noise
// (CC_Base_Head -> CC_Base_FacialBone in the CMU/iClone rigs: 0.9 um in a rig
// of centimetres): that offset points nowhere, so the head continues its own
// offset (up from the chest) instead of following the noise. The same rig in
// metres gives the same clip: what is negligible is judged against the rig's
// own bone lengths, not in file units.
std::string head_rig(double unit) {
  auto v = [unit](double x) { return std::to_string(x * unit); };
  auto off = [&](double x, double y, double z) { return "OFFSET " + v(x) + " " + v(y) + " " + v(z) + "\n"; };
  auto joint = [&](const char* name, double x, double y, double z) {
    return std::string("JOINT ") + name + "\n{\n" + off(x, y, z) +
           "CHANNELS 3 Zrotation Xrotation Yrotation\n";
  };
  auto end_site = [&](double x, double y, double z) { return "End Site\n{\n" + off(x, y, z) + "}\n"; };
  return "HIERARCHY\nROOT Hips\n{\n" + off(0, 100, 0) +
         "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n" +
         joint("Chest", 0, 40, 0) + joint("Head", 0, 20, 2) + joint("Facial", -7.6e-5, -3.4e-5, 1.6e-5) +
         end_site(0, 0, 0) + "}\n}\n" + joint("LArm", 18, 2, 0) + end_site(29, 0, 0) + "}\n}\n}\n" +
         "MOTION\nFrames: 2\nFrame Time: 0.04\n" + v(0) + " " + v(100) + " " + v(0) +
         " 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n" + v(10) + " " + v(100) + " " + v(5) +
         " 0 0 0 0 0 20 0 0 0 0 0 0 0 0 0\n";
}

TEST(Retarget, AnOffsetOfRoundingNoisePointsNowhereInCentimetresAsInMetres) {
  auto map = parse_rig_map("rig head\nbone chest Chest\nbone head Head\nbone l_upper_arm LArm\n");
  ASSERT_TRUE(map.ok()) << map.error().message();
  std::vector<codec::Clip> clips;
  for (const double unit : {1.0, 0.01}) {
    auto bvh = parse_bvh(head_rig(unit));
    ASSERT_TRUE(bvh.ok()) << bvh.error().message();
    auto clip = detail::retarget_bvh(*bvh, *map);
    ASSERT_TRUE(clip.ok()) << clip.error().message();
    // Frame 0 (every channel 0): the head points along its own offset, up.
    EXPECT_GT(glm::dot(direction(*clip, 0, "head"), glm::normalize(glm::vec3(0, 20, 2))), 0.999f) << unit;
    clips.push_back(std::move(*clip));
  }
  for (std::size_t f = 0; f < 2; ++f) {
    const auto a = test::joint_positions(clips[0], clips[0].frames[f]);
    const auto b = test::joint_positions(clips[1], clips[1].frames[f]);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) EXPECT_LT(glm::length(a[k] - b[k]), 0.01f) << f << " " << k;
    const auto h = static_cast<std::size_t>(clips[0].skeleton.find("head"));
    EXPECT_LT(glm::length(test::bone_tip(clips[0], clips[0].frames[f], h) -
                          test::bone_tip(clips[1], clips[1].frames[f], h)),
              0.01f);
  }
}

TEST(Retarget, AMapNamingAMissingJointIsAnError) {
  auto bvh = parse_bvh(kTPose);
  ASSERT_TRUE(bvh.ok());
  auto map = parse_rig_map("bone head Head\n");
  ASSERT_TRUE(map.ok());
  auto clip = detail::retarget_bvh(*bvh, *map);
  ASSERT_FALSE(clip.ok());
  EXPECT_EQ(clip.error().code, core::ErrorCode::NotFound);
}

}  // namespace
}  // namespace signts::import
