// SPDX-License-Identifier: MIT
#include "signts/codec/baf.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "signts/codec/generator.hpp"

using namespace signts::codec;
using signts::core::ErrorCode;

namespace {
Clip small_clip(double seconds = 0.2) {
  GeneratorOptions o;
  o.seconds = seconds;
  Clip c = generate_motion(o);
  if (c.frames.size() > 2) c.frames[2].valid = 0b1101;  // face missing in frame 2
  return c;
}
std::string text_of(const Clip& c) { return format_baf(c); }
}  // namespace

TEST(Baf, WriteThenReadGivesIdenticalFloats) {
  const Clip c = small_clip(1.0);
  auto back = parse_baf(text_of(c));
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(back->rate, c.rate);
  EXPECT_EQ(back->meta, c.meta);
  ASSERT_EQ(back->frames.size(), c.frames.size());
  for (std::size_t i = 0; i < c.frames.size(); ++i) EXPECT_EQ(back->frames[i], c.frames[i]) << "frame " << i;
  EXPECT_EQ(back->skeleton.rest, c.skeleton.rest);
  EXPECT_EQ(back->frames[2].valid, 0b1101);
  EXPECT_EQ(text_of(*back), text_of(c));  // and the text is stable
}

TEST(Baf, RoundTripsAwkwardFloats) {
  Clip c = small_clip(0.04);
  c.frames[0].bones[5].position = {1e-38f, -0.0f, 3.4e38f};
  c.frames[0].bones[6].length = 0.1f;
  auto back = parse_baf(text_of(c));
  ASSERT_TRUE(back);
  EXPECT_EQ(back->frames[0].bones[5].position.x, 1e-38f);
  EXPECT_TRUE(std::signbit(back->frames[0].bones[5].position.y));
  EXPECT_EQ(back->frames[0].bones[5].position.z, 3.4e38f);
  EXPECT_EQ(back->frames[0].bones[6].length, 0.1f);
}

TEST(Baf, TruncationAtAnyByteIsAnErrorOrAShorterValidClip) {
  const std::string text = text_of(small_clip(0.04));
  const std::size_t header_end = text.find("end_header\n") + 11;
  int crashes_avoided = 0;
  for (std::size_t n = 0; n < text.size(); n += (n < header_end ? 1 : 7)) {
    auto r = parse_baf(std::string_view(text).substr(0, n));
    if (r) {
      // Only a cut right at a frame boundary or inside the last number can parse.
      EXPECT_LE(r->frames.size(), 1u);
    } else {
      EXPECT_TRUE(r.error().code == ErrorCode::Truncated || r.error().code == ErrorCode::Syntax ||
                  r.error().code == ErrorCode::BadMagic || r.error().code == ErrorCode::BadCount)
          << n << ": " << r.error().message();
      EXPECT_GT(r.error().where.line, 0u) << n;
      ++crashes_avoided;
    }
  }
  EXPECT_GT(crashes_avoided, 100);
}

struct BafCase {
  const char* name;
  std::string (*mutate)(std::string);
  ErrorCode code;
  const char* message_part;
};

std::string replace_first(std::string s, const std::string& from, const std::string& to) {
  s.replace(s.find(from), from.size(), to);
  return s;
}

const BafCase kCases[] = {
    {"wrong magic", [](std::string s) { return "BVH" + s.substr(3); }, ErrorCode::BadMagic, "expected 'BAF'"},
    {"empty", [](std::string) { return std::string(); }, ErrorCode::Truncated, "empty file"},
    {"unknown version", [](std::string s) { return replace_first(s, "BAF 1", "BAF 9"); },
     ErrorCode::UnsupportedVersion, "version 9"},
    {"bad frame rate", [](std::string s) { return replace_first(s, "fps 25/1", "fps 25/0"); },
     ErrorCode::Syntax, "frame rate"},
    {"bad bone count", [](std::string s) { return replace_first(s, "signts-78 78", "signts-78 77"); },
     ErrorCode::BadCount, "77 bones"},
    {"parent after child",
     [](std::string s) { return replace_first(s, "bone 1 spine_lower 0", "bone 1 spine_lower 5"); },
     ErrorCode::Syntax, "parent index"},
    {"bad group", [](std::string s) { return replace_first(s, "pelvis - body", "pelvis - tail"); },
     ErrorCode::Syntax, "expected a group"},
    {"not a number",
     [](std::string s) { return replace_first(s, "frame 0 BFLR\n100 ", "frame 0 BFLR\nabc "); },
     ErrorCode::Syntax, "found 'abc'"},
    {"infinite value",
     [](std::string s) { return replace_first(s, "frame 0 BFLR\n100 ", "frame 0 BFLR\ninf "); },
     ErrorCode::Syntax, "finite"},
    {"too few values",
     [](std::string s) { return replace_first(s, "frame 0 BFLR\n100 1 ", "frame 0 BFLR\n100 "); },
     ErrorCode::Syntax, "expected 13 numbers"},
    {"bad flags", [](std::string s) { return replace_first(s, "frame 0 BFLR", "frame 0 BXLR"); },
     ErrorCode::Syntax, "validity flag 2"},
    {"frame index skips", [](std::string s) { return replace_first(s, "frame 0 BFLR", "frame 3 BFLR"); },
     ErrorCode::Syntax, "expected frame index 0"},
    {"no end_header", [](std::string s) { return s.substr(0, s.find("end_header")); }, ErrorCode::Truncated,
     "end_header"},
    // The axes must be a rotation and the length not negative: a zero, scaled or
    // sheared axis was taken, and every codec then read it as another rotation.
    {"zero axis",
     [](std::string s) { return replace_first(s, "frame 0 BFLR\n100 1 0 0 ", "frame 0 BFLR\n100 0 0 0 "); },
     ErrorCode::Syntax, "the X' axis has length 0"},
    {"scaled axis",
     [](std::string s) {
       return replace_first(s, "frame 0 BFLR\n100 1 0 0 0 1 0", "frame 0 BFLR\n100 1 0 0 0 3 0");
     },
     ErrorCode::Syntax, "the Y' axis has length 3"},
    {"sheared axes",
     [](std::string s) {
       return replace_first(s, "frame 0 BFLR\n100 1 0 0 0 1 0 0 0 1",
                            "frame 0 BFLR\n100 1 0 0 0 1 0 0.7 0 0.714");
     },
     ErrorCode::Syntax, "the X' and Z' axes are not at right angles"},
    {"negative length",
     [](std::string s) { return replace_first(s, "frame 0 BFLR\n100 ", "frame 0 BFLR\n-100 "); },
     ErrorCode::Syntax, "cannot be negative"},
};

TEST(Baf, MalformedFilesGiveLocatedErrors) {
  const std::string good = text_of(small_clip(0.04));
  for (const auto& c : kCases) {
    auto r = parse_baf(c.mutate(good));
    ASSERT_FALSE(r) << c.name;
    EXPECT_EQ(r.error().code, c.code) << c.name << ": " << r.error().message();
    EXPECT_NE(r.error().detail.find(c.message_part), std::string::npos) << c.name << ": " << r.error().detail;
    EXPECT_GT(r.error().where.line, 0u) << c.name;
  }
}

TEST(Baf, ErrorNamesFileLineAndColumn) {
  std::string s = text_of(small_clip(0.04));
  s = replace_first(s, "frame 0 BFLR\n100 1 0", "frame 0 BFLR\n100 1 x");
  auto r = parse_baf(s);
  ASSERT_FALSE(r);
  const auto header_lines = static_cast<std::uint32_t>(
      std::count(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(s.find("frame 0")), '\n'));
  EXPECT_EQ(r.error().where.line, header_lines + 2);
  EXPECT_EQ(r.error().where.column, 7u);
  EXPECT_EQ(r.error().in_file("c.baf").message().substr(0, 6), "c.baf:");
}

TEST(Baf, KeepsTheOptionalPtsOfEachFrame) {
  Clip c = small_clip(0.12);
  c.frames[0].pts_90k = 900000;
  c.frames[1].pts_90k = 8589934592LL + 3600;  // past the 33-bit wrap: unwrapped
  auto back = parse_baf(format_baf(c));
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(back->frames[0].pts_90k, 900000);
  EXPECT_EQ(back->frames[1].pts_90k, 8589934592LL + 3600);
  EXPECT_FALSE(back->frames[2].pts_90k.has_value());
  std::string s = format_baf(c);
  s.replace(s.find("frame 0 BFLR 900000"), 19, "frame 0 BFLR -5");
  auto bad = parse_baf(s);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().detail.find("expected a PTS"), std::string::npos);
}
