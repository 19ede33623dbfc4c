// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <cstring>

#include "signts/import/keypoints.hpp"

namespace signts::import {
namespace {

using core::ErrorCode;
using Bytes = std::vector<std::uint8_t>;

void u16(Bytes& b, std::uint32_t v) {
  b.push_back(static_cast<std::uint8_t>(v));
  b.push_back(static_cast<std::uint8_t>(v >> 8));
}
void u32(Bytes& b, std::uint32_t v) {
  u16(b, v & 0xFFFF);
  u16(b, v >> 16);
}
void f32(Bytes& b, float v) { u32(b, std::bit_cast<std::uint32_t>(v)); }
void str(Bytes& b, const std::string& s) {
  u16(b, static_cast<std::uint32_t>(s.size()));
  b.insert(b.end(), s.begin(), s.end());
}

// A .pose file with one XYZC component "HAND" of 2 points (one limb, one colour)
// and `frames` frames; point p of frame f = (f, p, 10 f + p), confidence 0.5 (0 for p = 1 in frame 1).
// From frame `swap_from` on, v0.1/v0.2 list the people in reverse order (as
// OpenPose lists them in the order it finds them).
Bytes make_pose(int version, std::uint32_t frames, std::uint32_t people = 1,
                std::uint32_t swap_from = UINT32_MAX) {
  Bytes b;
  f32(b, version == 0 ? 0.0f : version == 1 ? 0.1f : 0.2f);
  u16(b, 640);
  u16(b, 480);
  u16(b, 0);  // width, height, depth
  u16(b, 1);  // n_components
  str(b, "HAND");
  str(b, "XYZC");
  u16(b, 2);
  u16(b, 1);
  u16(b, 1);  // points, limbs, colours
  str(b, "WRIST");
  str(b, "TIP");
  u16(b, 0);
  u16(b, 1);  // limb
  u16(b, 255);
  u16(b, 0);
  u16(b, 0);  // colour
  auto conf = [](std::uint32_t f, int p) { return f == 1 && p == 1 ? 0.0f : 0.5f; };
  if (version == 0) {
    u16(b, 25);
    u16(b, frames);
    for (std::uint32_t f = 0; f < frames; ++f) {
      u16(b, people);
      for (std::uint32_t slot = 0; slot < people; ++slot) {
        const std::uint32_t q = f >= swap_from ? people - 1 - slot : slot;
        u16(b, q);
        for (int p = 0; p < 2; ++p) {
          f32(b, float(f) + float(q) * 100);
          f32(b, float(p));
          f32(b, float(10 * f + p));
          f32(b, conf(f, p));
        }
      }
    }
    return b;
  }
  if (version == 1) {
    u16(b, 25);
    u16(b, frames);
  } else {
    f32(b, 29.97f);
    u32(b, frames);
  }
  u16(b, people);
  for (std::uint32_t f = 0; f < frames; ++f)
    for (std::uint32_t slot = 0; slot < people; ++slot)
      for (int p = 0; p < 2; ++p) {
        const std::uint32_t q = f >= swap_from ? people - 1 - slot : slot;
        f32(b, float(f) + float(q) * 100);
        f32(b, float(p));
        f32(b, float(10 * f + p));
      }
  for (std::uint32_t f = 0; f < frames; ++f)
    for (std::uint32_t q = 0; q < people; ++q)
      for (int p = 0; p < 2; ++p) f32(b, conf(f, p));
  return b;
}

TEST(PoseReader, ReadsEveryVersionWithPersonZeroOnly) {
  for (int v = 0; v <= 2; ++v) {
    auto r = parse_pose(make_pose(v, 3, 2));
    ASSERT_TRUE(r.ok()) << "v0." << v << ": " << r.error().message();
    EXPECT_EQ(r->frame_count(), 3u) << v;
    EXPECT_EQ(r->point_count, 2u);
    EXPECT_EQ(r->dims, 3u);
    EXPECT_EQ(r->width, 640u);
    EXPECT_EQ(r->components[0].points[1], "TIP");
    EXPECT_FLOAT_EQ(r->at(2, 1).x, 2.0f) << v;  // person 0, not person 1 (x + 100)
    EXPECT_FLOAT_EQ(r->at(2, 1).z, 21.0f) << v;
    EXPECT_FLOAT_EQ(r->at(1, 1).confidence, 0.0f) << v;
    EXPECT_FLOAT_EQ(r->at(1, 0).confidence, 0.5f) << v;
    EXPECT_NEAR(r->fps, v == 2 ? 29.97 : 25.0, 1e-4);
  }
}

// A v0.1/v0.2 file of frames with 0 people came out with no frames at all (an
// empty clip, exit 0); its frames are there, each without anyone, so that the
// importer refuses it as it refuses frames whose every confidence is 0.
TEST(PoseReader, FramesOfNobodyAreFramesWithEveryPointMissing) {
  for (int v = 1; v <= 2; ++v) {
    auto r = parse_pose(make_pose(v, 7, 0));
    ASSERT_TRUE(r.ok()) << "v0." << v << ": " << r.error().message();
    EXPECT_EQ(r->frame_count(), 7u) << v;
    for (std::size_t f = 0; f < 7; ++f) EXPECT_EQ(r->at(f, 1).confidence, 0.0f);
  }
}

TEST(PoseReader, EveryTruncationIsAnErrorWithAnOffset) {
  for (int v = 0; v <= 2; ++v) {
    const Bytes full = make_pose(v, 3);
    for (std::size_t n = 0; n < full.size(); ++n) {
      auto r = parse_pose(std::span<const std::uint8_t>(full.data(), n));
      ASSERT_FALSE(r.ok()) << "v0." << v << " cut at " << n;
      EXPECT_TRUE(r.error().code == ErrorCode::Truncated || r.error().code == ErrorCode::BadCount)
          << v << " " << n << ": " << r.error().message();
      EXPECT_LE(r.error().where.byte_offset, n) << v << " " << n;
    }
  }
}

TEST(PoseReader, RejectsBadMagicUnknownVersionAndHostileCounts) {
  struct Case {
    const char* name;
    std::size_t at;  // byte to overwrite (little-endian u16/f32 written there)
    std::uint32_t value;
    bool is_u16;
    ErrorCode code;
  };
  const Case cases[] = {
      {"NaN version", 0, 0x7FC00000u, false, ErrorCode::BadMagic},
      {"text file", 0, 0x52454948u /* "HIER" */, false, ErrorCode::BadMagic},
      {"version 0.3", 0, std::bit_cast<std::uint32_t>(0.3f), false, ErrorCode::UnsupportedVersion},
      {"no components", 10, 0, true, ErrorCode::BadCount},
      {"1000 components", 10, 1000, true, ErrorCode::BadCount},
      {"65535 points", 24, 65535, true, ErrorCode::BadCount},
      {"limbs past the end", 26, 60000, true, ErrorCode::Truncated},
  };
  for (const auto& c : cases) {
    Bytes b = make_pose(2, 3);
    if (c.is_u16) {
      b[c.at] = static_cast<std::uint8_t>(c.value);
      b[c.at + 1] = static_cast<std::uint8_t>(c.value >> 8);
    } else
      std::memcpy(&b[c.at], &c.value, 4);
    auto r = parse_pose(b);
    ASSERT_FALSE(r.ok()) << c.name;
    EXPECT_EQ(r.error().code, c.code) << c.name << ": " << r.error().message();
  }
}

TEST(PoseReader, FrameCountMustMatchTheData) {
  Bytes b = make_pose(2, 3);
  b.push_back(0);  // one stray byte
  auto r = parse_pose(b);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::Truncated);
  // v0.0 declaring 60000 frames in a tiny file: refused before allocating.
  Bytes big = make_pose(0, 0);
  const std::size_t n_frames_at = big.size() - 2;
  big[n_frames_at] = 0x60;
  big[n_frames_at + 1] = 0xEA;
  auto rb = parse_pose(big);
  ASSERT_FALSE(rb.ok());
  EXPECT_TRUE(rb.error().code == ErrorCode::BadCount || rb.error().code == ErrorCode::Truncated)
      << rb.error().message();
  // v0.0 with more frames than its header says: the rest was dropped in
  // silence (v0.1 and v0.2 refuse it); now refused with both counts.
  Bytes more = make_pose(0, 5);
  const std::size_t count_at = make_pose(0, 0).size() - 2;  // the u16 frame count ends the header
  ASSERT_EQ(more[count_at], 5);
  more[count_at] = 3;
  auto rm = parse_pose(more);
  ASSERT_FALSE(rm.ok());
  EXPECT_EQ(rm.error().code, ErrorCode::BadCount);
  EXPECT_NE(rm.error().detail.find("the header says 3 frames, the data holds 5"), std::string::npos)
      << rm.error().message();
}

TEST(PoseReader, NonFiniteValuesBecomeMissingPoints) {
  Bytes b = make_pose(1, 1);
  const std::size_t first_x = b.size() - 2 * 4 - 2 * 3 * 4;  // data block starts after the header
  const std::uint32_t nan = 0x7FC00000u;
  std::memcpy(&b[first_x], &nan, 4);
  auto r = parse_pose(b);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r->at(0, 0).confidence, 0.0f);
  EXPECT_EQ(r->at(0, 1).confidence, 0.5f);
}

}  // namespace
}  // namespace signts::import

namespace signts::import {
namespace {

// docs/format/import.md §5: with several people (v0.1, v0.2), each frame takes
// the person nearest the one taken before, so a list whose order changes
// keeps following the same person (here person 0, at x = frame).
// People listed in another order from frame 2 on: every version follows the
// one taken first (v0.0 took person 0 of each frame before session 16).
TEST(PoseReader, SeveralPeopleFollowTheSamePerson) {
  for (int v = 0; v <= 2; ++v) {
    auto r = parse_pose(make_pose(v, 5, 2, 2));
    ASSERT_TRUE(r.ok()) << r.error().message();
    for (std::size_t f = 0; f < 5; ++f)
      EXPECT_FLOAT_EQ(r->at(f, 0).x, float(f)) << "v0." << v << " frame " << f;
  }
}

TEST(PoseReader, RandomByteCorruptionNeverCrashes) {
  const Bytes base = make_pose(2, 4, 2);
  std::uint32_t state = 12345, accepted = 0;
  auto next = [&state] { return state = state * 1664525u + 1013904223u; };
  for (int i = 0; i < 2000; ++i) {
    Bytes b = base;
    for (int k = 0; k < 3; ++k) b[next() % b.size()] = static_cast<std::uint8_t>(next() >> 24);
    auto r = parse_pose(b);
    accepted += r.ok();
    if (!r.ok()) {
      EXPECT_NE(r.error().where.byte_offset, core::Location::kUnset) << i;
    }
  }
  EXPECT_GT(accepted, 0u);  // many corruptions only change values
}

}  // namespace
}  // namespace signts::import
