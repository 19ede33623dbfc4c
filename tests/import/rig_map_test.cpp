// SPDX-License-Identifier: MIT
#include "signts/import/rig_map.hpp"

#include <gtest/gtest.h>

namespace signts::import {
namespace {

using core::ErrorCode;

TEST(RigMap, ParsesMappingFile) {
  auto m = parse_rig_map(
      "# my rig\n"
      "rig  Mixamo\n"
      "bone l_upper_arm  mixamorig:LeftArm  mixamorig:LeftForeArm   # tip given\n"
      "bone l_forearm mixamorig:LeftForeArm\n"
      "option pin_root\n");
  ASSERT_TRUE(m.ok()) << m.error().message();
  EXPECT_EQ(m->name, "Mixamo");
  ASSERT_EQ(m->entries.size(), 2u);
  EXPECT_EQ(m->entries[0].tip, "mixamorig:LeftForeArm");
  EXPECT_EQ(m->entries[1].tip, "");
  EXPECT_TRUE(m->pin_root);
  EXPECT_FALSE(m->positions);
}

TEST(RigMap, MalformedMappingFilesGiveLineAndColumn) {
  struct Case {
    const char* name;
    const char* text;
    ErrorCode code;
    std::uint32_t line, column;
  };
  const Case cases[] = {
      {"unknown keyword", "rig x\nbones a b\n", ErrorCode::Syntax, 2, 1},
      {"unknown bone", "bone l_elbow LeftArm\n", ErrorCode::BadValue, 1, 6},
      {"bone twice", "bone head Head\nbone head Head2\n", ErrorCode::BadValue, 2, 6},
      {"no joint", "bone head\n", ErrorCode::Syntax, 1, 10},
      {"unknown option", "option fast\n", ErrorCode::BadValue, 1, 8},
      {"extra field", "bone head Head Tip More\n", ErrorCode::Syntax, 1, 20},
      {"nothing mapped", "# empty\n", ErrorCode::BadCount, 1, 0},
  };
  for (const auto& c : cases) {
    auto m = parse_rig_map(c.text);
    ASSERT_FALSE(m.ok()) << c.name;
    EXPECT_EQ(m.error().code, c.code) << c.name << ": " << m.error().message();
    EXPECT_EQ(m.error().where.line, c.line) << c.name;
    EXPECT_EQ(m.error().where.column, c.column) << c.name;
  }
}

TEST(RigMap, BuiltInMapsAreFoundByJointNames) {
  auto cc = builtin_rig_map({"RL_BoneRoot", "CC_Base_Hip", "CC_Base_L_Upperarm"}, "x.bvh");
  ASSERT_TRUE(cc.ok());
  EXPECT_EQ(cc->name, "cc-base");
  auto right = builtin_rig_map({"WRIST", "THUMB_CMC_FE", "INDEX_MCP"}, "cup1_rightHand.bvh");
  ASSERT_TRUE(right.ok());
  EXPECT_EQ(right->name, "manipnet-right");
  EXPECT_TRUE(right->pin_root);
  EXPECT_EQ(right->entries[0].bone, "r_wrist");
  auto none = builtin_rig_map({"Hips", "Spine"}, "walk.bvh");
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().code, ErrorCode::NotFound);
}

}  // namespace
}  // namespace signts::import
