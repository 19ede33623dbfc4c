// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "signts/import/bvh.hpp"

namespace signts::import {
namespace {

using core::ErrorCode;

// Two joints, mixed channel orders, "Frames:" and the count split by a tab.
const char* const kSmall =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "\tOFFSET 0 100 0\n"
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
    "\tJOINT Arm\n"
    "\t{\n"
    "\t\tOFFSET 10 0 0\n"
    "\t\tCHANNELS 3 Yrotation Xrotation Zrotation\n"
    "\t\tEnd Site\n"
    "\t\t{\n"
    "\t\t\tOFFSET 20 0 0\n"
    "\t\t}\n"
    "\t}\n"
    "}\n"
    "MOTION\n"
    "Frames:\t2\n"
    "Frame Time: 0.04\n"
    "1 2 3 0 0 0 0 0 90\n"
    "4 5 6 0 0 0 10 20 30   \n";

TEST(BvhReader, ParsesHierarchyChannelsAndFrames) {
  auto r = parse_bvh(kSmall);
  ASSERT_TRUE(r.ok()) << r.error().message();
  ASSERT_EQ(r->joints.size(), 2u);
  EXPECT_EQ(r->joints[1].name, "Arm");
  EXPECT_EQ(r->joints[1].parent, 0);
  EXPECT_EQ(r->joints[1].first_channel, 6u);
  EXPECT_EQ(r->joints[1].channels[0], BvhChannel::YRotation);
  ASSERT_TRUE(r->joints[1].end_site.has_value());
  EXPECT_DOUBLE_EQ(r->joints[1].end_site->x, 20.0);
  EXPECT_EQ(r->channel_count, 9u);
  EXPECT_EQ(r->frame_count, 2u);
  EXPECT_DOUBLE_EQ(r->frame_time_s, 0.04);
  EXPECT_FLOAT_EQ(r->frame(1)[8], 30.0f);
  const glm::dvec3 t = bvh_local_translation(*r, 0, r->frame(1));
  EXPECT_DOUBLE_EQ(t.z, 6.0);
}

// docs/format/import.md §1, §2: a UTF-8 byte order mark before HIERARCHY, and
// "Frame Time:dt" without a blank (as "Frames:N"), read as the plain file does.
TEST(BvhReader, AcceptsAByteOrderMarkAndFrameTimeWithoutABlank) {
  std::string text = std::string("\xEF\xBB\xBF") + kSmall;
  text.replace(text.find("Frame Time: 0.04"), 16, "Frame Time:0.04");
  auto r = parse_bvh(text);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_DOUBLE_EQ(r->frame_time_s, 0.04);
  EXPECT_EQ(r->frame_count, 2u);
  EXPECT_EQ(r->joints[1].name, "Arm");
  text.replace(text.find("Time:0.04"), 9, "Time:fast");
  auto bad = parse_bvh(text);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, ErrorCode::Syntax);
  EXPECT_EQ(bad.error().where.line, 18u);
}

TEST(BvhReader, AppliesRotationChannelsInListedOrder) {
  auto r = parse_bvh(kSmall);
  ASSERT_TRUE(r.ok());
  // Frame 0: Arm has Zrotation 90 only: +X goes to +Y.
  const glm::dvec3 x = bvh_local_rotation(*r, 1, r->frame(0)) * glm::dvec3(1, 0, 0);
  EXPECT_NEAR(x.y, 1.0, 1e-12);
  // Frame 1: R = Ry(10)·Rx(20)·Rz(30), the first listed axis outermost.
  const glm::dmat3 expect = axis_rotation(BvhChannel::YRotation, 10) *
                            axis_rotation(BvhChannel::XRotation, 20) *
                            axis_rotation(BvhChannel::ZRotation, 30);
  const glm::dmat3 got = bvh_local_rotation(*r, 1, r->frame(1));
  double err = 0;
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 3; ++k) err = std::max(err, std::fabs(got[c][k] - expect[c][k]));
  EXPECT_LT(err, 1e-12);
}

struct Bad {
  const char* name;
  std::string text;
  ErrorCode code;
  std::uint32_t line, column;
};

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto i = s.find(from);
  EXPECT_NE(i, std::string::npos) << from;
  return s.replace(i, from.size(), to);
}

TEST(BvhReader, MalformedInputGivesPreciseErrors) {
  const std::string ok = kSmall;
  const Bad cases[] = {
      {"empty", "", ErrorCode::Truncated, 1, 1},
      {"wrong magic", "HIERARCH\n", ErrorCode::Syntax, 1, 1},
      {"no root name", replace(ok, "ROOT Hips", "ROOT {"), ErrorCode::Syntax, 2, 6},
      {"offset not a number", replace(ok, "OFFSET 10 0 0", "OFFSET 10 x 0"), ErrorCode::Syntax, 8, 13},
      {"channel count 7", replace(ok, "CHANNELS 3", "CHANNELS 7"), ErrorCode::BadCount, 9, 12},
      {"channel count negative", replace(ok, "CHANNELS 3", "CHANNELS -1"), ErrorCode::BadCount, 9, 12},
      {"unknown channel", replace(ok, "Xrotation Zrotation\n\t\tEnd", "Wrotation Zrotation\n\t\tEnd"),
       ErrorCode::Syntax, 9, 24},
      {"channel count larger than list", replace(ok, "CHANNELS 3 Y", "CHANNELS 4 Y"), ErrorCode::Syntax, 10,
       3},
      // One axis twice: it was read as given, a turn without its third axis.
      {"a channel twice", replace(ok, "Xrotation Zrotation\n\t\tEnd", "Zrotation Zrotation\n\t\tEnd"),
       ErrorCode::BadValue, 9, 34},
      {"missing close brace", replace(ok, "}\nMOTION", "MOTION"), ErrorCode::Syntax, 15, 1},
      {"frames not a number", replace(ok, "Frames:\t2", "Frames:\tmany"), ErrorCode::BadCount, 17, 9},
      {"frames negative", replace(ok, "Frames:\t2", "Frames: -2"), ErrorCode::BadCount, 17, 9},
      {"frames line missing", replace(ok, "Frames:\t2\n", ""), ErrorCode::Syntax, 17, 1},
      {"frame time zero", replace(ok, "0.04", "0"), ErrorCode::BadValue, 18, 13},
      {"frame time over 1000 fps", replace(ok, "0.04", "0.0005"), ErrorCode::BadValue, 18, 13},
      {"frame time an hour", replace(ok, "0.04", "3600"), ErrorCode::BadValue, 18, 13},
      {"frame time text", replace(ok, "0.04", "fast"), ErrorCode::Syntax, 18, 13},
      {"too few values", replace(ok, "1 2 3 0 0 0 0 0 90", "1 2 3 0 0 0 0 0"), ErrorCode::BadCount, 19, 16},
      {"too many values", replace(ok, "1 2 3 0 0 0 0 0 90", "1 2 3 0 0 0 0 0 90 7"), ErrorCode::BadCount, 19,
       20},
      {"non-numeric value", replace(ok, "4 5 6", "4 five 6"), ErrorCode::Syntax, 20, 3},
      {"nan value", replace(ok, "4 5 6", "4 nan 6"), ErrorCode::Syntax, 20, 3},
      {"fewer frames than declared", replace(ok, "Frames:\t2", "Frames:\t3"), ErrorCode::Truncated, 21, 1},
      // Cut inside the last frame line: the file ends there (it said "frame 1 has 3 values").
      {"cut inside a frame", ok.substr(0, ok.find("4 5 6") + 5), ErrorCode::Truncated, 20, 6},
      {"more frames than declared", replace(ok, "Frames:\t2", "Frames:\t1"), ErrorCode::BadCount, 20, 1},
  };
  for (const auto& c : cases) {
    auto r = parse_bvh(c.text);
    ASSERT_FALSE(r.ok()) << c.name;
    EXPECT_EQ(r.error().code, c.code) << c.name << ": " << r.error().message();
    EXPECT_EQ(r.error().where.line, c.line) << c.name << ": " << r.error().message();
    EXPECT_EQ(r.error().where.column, c.column) << c.name << ": " << r.error().message();
  }
}

// Classic Mac OS line ends (CR alone) read as lines: the file failed with
// "1:N: file ends after 0 of 2 frames", every frame on line 1.
TEST(BvhReader, ReadsCarriageReturnLineEnds) {
  std::string text = kSmall;
  std::replace(text.begin(), text.end(), '\n', '\r');
  auto r = parse_bvh(text);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r->frame_count, 2u);
  EXPECT_FLOAT_EQ(r->frame(1)[8], 30.0f);
  text.replace(text.find("4 5 6"), 5, "4 five 6");
  auto bad = parse_bvh(text);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().where.line, 20u);
}

TEST(BvhReader, EveryTruncationFailsCleanly) {
  const std::string ok = kSmall;
  std::size_t accepted = 0;
  for (std::size_t n = 0; n < ok.size(); ++n) {
    auto r = parse_bvh(std::string_view(ok).substr(0, n));
    if (r.ok()) {
      // Text cannot tell "30" cut to "3" from a real 3: only cuts inside the last
      // value or the trailing blanks after it may still parse.
      ++accepted;
      EXPECT_GE(n, ok.size() - 6) << "prefix of " << n << " bytes parsed";
    } else {
      EXPECT_GE(r.error().where.line, 1u) << n;
    }
  }
  EXPECT_LE(accepted, 6u);
}

TEST(BvhReader, RejectsAbsurdNesting) {
  std::string s = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\n";
  for (int i = 0; i < 300; ++i) s += "JOINT j\n{\nOFFSET 0 0 0\n";
  auto r = parse_bvh(s);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::BadCount);
}

// A joint without a CHANNELS line has no channels, starting where the next
// joint's would: its first_channel was 0 (the bvh fuzz target's finding).
TEST(BvhReader, AJointWithoutChannelsStartsWhereTheNextWould) {
  auto bvh = parse_bvh(
      "HIERARCHY\nROOT Hips\n{\n OFFSET 0 100 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation "
      "Xrotation Yrotation\n JOINT Arm\n {\n  OFFSET 10 0 0\n  JOINT Hand\n  {\n   OFFSET 5 0 0\n   "
      "CHANNELS 3 Zrotation Xrotation Yrotation\n   End Site\n   {\n    OFFSET 1 0 0\n   }\n  }\n }\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.04\n0 100 0 0 0 0 10 20 30\n");
  ASSERT_TRUE(bvh) << bvh.error().message();
  ASSERT_EQ(bvh->joints.size(), 3u);
  EXPECT_TRUE(bvh->joints[1].channels.empty());
  EXPECT_EQ(bvh->joints[1].first_channel, 6u);
  EXPECT_EQ(bvh->joints[2].first_channel, 6u);
  EXPECT_EQ(bvh->channel_count, 9u);
}

}  // namespace
}  // namespace signts::import

namespace signts::import {
namespace {

TEST(BvhReader, RandomCharacterCorruptionNeverCrashes) {
  const std::string base = kSmall;
  const char alphabet[] = " \t\n{}-.0123456789eEJOINTRootCHANNELSXrotation";
  std::uint32_t state = 777;
  auto next = [&state] { return state = state * 1664525u + 1013904223u; };
  for (int i = 0; i < 3000; ++i) {
    std::string s = base;
    for (int k = 0; k < 2; ++k) s[next() % s.size()] = alphabet[(next() >> 16) % (sizeof alphabet - 1)];
    auto r = parse_bvh(s);
    if (!r.ok()) {
      EXPECT_GE(r.error().where.line, 1u) << i;
    }
  }
}

}  // namespace
}  // namespace signts::import
