// SPDX-License-Identifier: MIT
#include "signts/import/clip_filters.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/quaternion.hpp>

#include "import_test_util.hpp"

namespace signts::import {
namespace {

constexpr std::size_t kBone = 7;  // l_upper_arm

// A clip whose bone 7 turns about Z by `deg(f)` degrees from rest, at `fps`.
template <class F>
codec::Clip turning_clip(std::size_t frames, std::uint32_t fps, F deg, std::size_t bone = kBone) {
  codec::Clip clip;
  clip.rate = {fps, 1};
  for (std::size_t f = 0; f < frames; ++f) {
    codec::Frame fr = codec::rest_frame(clip.skeleton);
    const glm::mat3 r =
        glm::mat3_cast(glm::angleAxis(glm::radians(static_cast<float>(deg(f))), glm::vec3(0, 0, 1)));
    const glm::mat3 rest(fr.bones[bone].x_axis, fr.bones[bone].y_axis, fr.bones[bone].z_axis);
    const glm::mat3 m = r * rest;
    fr.bones[bone].x_axis = m[0];
    fr.bones[bone].y_axis = m[1];
    fr.bones[bone].z_axis = m[2];
    clip.frames.push_back(fr);
  }
  return clip;
}

double angle_from_rest(const codec::Clip& clip, std::size_t f, std::size_t bone = kBone) {
  return codec::angle_between_deg(test::local_quat(clip.frames[f].bones[bone]),
                                  test::local_quat(clip.skeleton.rest[bone]));
}

TEST(Resample, HalvingTheRateKeepsEveryOtherFrameAndSlerpsBetween) {
  codec::Clip clip = turning_clip(11, 50, [](std::size_t f) { return 4.0 * f; });
  clip.frames[5].valid = 0x0E;  // body missing in frame 5
  const std::string how = resample(clip, 25);
  EXPECT_NE(how.find("slerp"), std::string::npos);
  ASSERT_EQ(clip.frames.size(), 6u);
  EXPECT_EQ(clip.rate, (codec::FrameRate{25, 1}));
  for (std::size_t k = 0; k < 6; ++k) EXPECT_NEAR(angle_from_rest(clip, k), 8.0 * k, 1e-3) << k;
  codec::Clip up = turning_clip(3, 10, [](std::size_t f) { return 10.0 * f; });
  up.frames[2].valid = 0x0E;
  resample(up, 40);
  ASSERT_EQ(up.frames.size(), 9u);
  EXPECT_NEAR(angle_from_rest(up, 1), 2.5, 1e-3);              // a quarter of the way from frame 0 to 1
  EXPECT_TRUE(up.frames[4].group_valid(codec::Group::Body));   // exactly source frame 1
  EXPECT_FALSE(up.frames[5].group_valid(codec::Group::Body));  // between frame 1 and the invalid frame 2
}

TEST(RateFromFps, KnowsIntegerAndNtscRates) {
  EXPECT_EQ(rate_from_fps(25.0), (codec::FrameRate{25, 1}));
  EXPECT_EQ(rate_from_fps(29.97), (codec::FrameRate{30000, 1001}));
  EXPECT_EQ(rate_from_fps(1.0 / 0.008333334), (codec::FrameRate{120, 1}));
  EXPECT_EQ(rate_from_fps(29.89), (codec::FrameRate{2989, 100}));  // reduced (29890/1000 before)
  // The simplest fraction near the rate: a third of a frame a second was 333333/1000000.
  EXPECT_EQ(rate_from_fps(1.0 / 3), (codec::FrameRate{1, 3}));
  EXPECT_EQ(rate_from_fps(0.333333), (codec::FrameRate{1, 3}));
  EXPECT_EQ(rate_from_fps(12.5), (codec::FrameRate{25, 2}));
  EXPECT_EQ(rate_from_fps(1.0 / 0.0416667), (codec::FrameRate{24, 1}));
}

TEST(FillGaps, BridgesShortGapsAndEasesLongOnesToRest) {
  codec::Clip clip = turning_clip(60, 25, [](std::size_t) { return 40.0; });
  FitUnit u{{kBone}, std::vector<bool>(60, true)};
  for (std::size_t f = 10; f < 14; ++f) u.present[f] = false;  // 4 frames: bridged
  for (std::size_t f = 20; f < 50; ++f) u.present[f] = false;  // 30 frames: hold, ease to rest, ease back
  for (std::size_t f = 0; f < 60; ++f)
    if (!u.present[f]) clip.frames[f].bones[kBone] = codec::Bone{};  // garbage in the gap
  fill_gaps(clip, {u}, GapPolicy{});
  EXPECT_NEAR(angle_from_rest(clip, 12), 40.0, 1e-2);
  EXPECT_NEAR(angle_from_rest(clip, 22), 40.0, 1e-2);  // held
  EXPECT_NEAR(angle_from_rest(clip, 37), 0.0, 1e-2);   // eased to rest
  double max_step = 0;
  for (std::size_t f = 1; f < 60; ++f)
    max_step = std::max(max_step, codec::angle_between_deg(test::local_quat(clip.frames[f - 1].bones[kBone]),
                                                           test::local_quat(clip.frames[f].bones[kBone])));
  EXPECT_LT(max_step, 8.0);  // never a jump
  EXPECT_EQ(clip.frames[30].bones[kBone].length, clip.skeleton.rest[kBone].length);
}

TEST(OneEuro, ParsesSpecsAndReducesJitter) {
  EXPECT_FALSE(parse_smoothing("none")->enabled);
  EXPECT_TRUE(parse_smoothing("one-euro")->enabled);
  EXPECT_DOUBLE_EQ(parse_smoothing("one-euro:2.5,0.1")->min_cutoff_hz, 2.5);
  EXPECT_FALSE(parse_smoothing("one-euro:0,1").ok());
  EXPECT_FALSE(parse_smoothing("one-euro:1").ok());
  EXPECT_FALSE(parse_smoothing("gauss").ok());
  codec::Clip clip = turning_clip(100, 25, [](std::size_t f) { return 30.0 + (f % 2 ? 3.0 : -3.0); });
  const codec::Clip raw = clip;
  smooth_one_euro(clip, *parse_smoothing("one-euro"));
  double jitter_raw = 0, jitter = 0;
  for (std::size_t f = 50; f < 100; ++f) {
    jitter_raw += std::fabs(angle_from_rest(raw, f) - 30.0);
    jitter += std::fabs(angle_from_rest(clip, f) - 30.0);
  }
  EXPECT_LT(jitter, 0.5 * jitter_raw);
  EXPECT_EQ(SmoothingOptions{}.describe(), "none");
}

TEST(ContinuityGuard, LimitsGlitchesAndFlagsThem) {
  codec::Clip clip = turning_clip(5, 25, [](std::size_t f) { return f == 2 ? 170.0 : 0.0; });
  const ContinuityCounts counts = limit_rotation_steps(clip, 80.0);
  EXPECT_EQ(counts.flagged, 1u);  // into the spike (back out is then < 80 deg)
  EXPECT_EQ(counts.fingers, 0u);
  EXPECT_NEAR(angle_from_rest(clip, 2), 80.0, 0.2);
  EXPECT_FALSE(clip.frames[2].group_valid(codec::Group::Body));
  EXPECT_TRUE(clip.frames[2].group_valid(codec::Group::Face));
  EXPECT_TRUE(clip.frames[1].group_valid(codec::Group::Body));
  EXPECT_TRUE(clip.frames[3].group_valid(codec::Group::Body));
}

// A finger segment's glitch keeps its hand valid: a one-frame spike is put
// half way between its neighbours, a step that stays is limited and caught up.
// The wrist's is a glitch of the whole hand, flagged as before.
TEST(ContinuityGuard, AFingerSegmentsGlitchKeepsItsHand) {
  const std::size_t finger = codec::finger_bone(codec::Group::RightHand, 3, 2);  // r_ring3
  codec::Clip spike = turning_clip(
      6, 25, [](std::size_t f) { return f == 2 ? 150.0 : 10.0 * f; }, finger);
  ContinuityCounts counts = limit_rotation_steps(spike, 80.0);
  EXPECT_EQ(counts.flagged, 0u);
  EXPECT_EQ(counts.fingers, 1u);
  EXPECT_NEAR(angle_from_rest(spike, 2, finger), 20.0, 0.2);  // between 10 and 30
  for (std::size_t f = 0; f < 6; ++f) EXPECT_TRUE(spike.frames[f].group_valid(codec::Group::RightHand)) << f;

  codec::Clip stays = turning_clip(
      6, 25, [](std::size_t f) { return f >= 2 ? 170.0 : 0.0; }, finger);
  counts = limit_rotation_steps(stays, 80.0);
  EXPECT_EQ(counts.flagged, 0u);
  EXPECT_EQ(counts.fingers, 2u);  // 80, then 160 (still over 80 from 80), then it has caught up
  EXPECT_NEAR(angle_from_rest(stays, 2, finger), 80.0, 0.2);
  EXPECT_NEAR(angle_from_rest(stays, 4, finger), 170.0, 0.2);
  for (std::size_t f = 0; f < 6; ++f) EXPECT_TRUE(stays.frames[f].group_valid(codec::Group::RightHand)) << f;

  // A glitch in the first frame, which has no frame before it: it takes the next one's.
  codec::Clip first = turning_clip(
      5, 25, [](std::size_t f) { return f == 0 ? 150.0 : 10.0 * f; }, finger);
  counts = limit_rotation_steps(first, 80.0);
  EXPECT_EQ(counts.flagged, 0u);
  EXPECT_EQ(counts.fingers, 1u);
  EXPECT_NEAR(angle_from_rest(first, 0, finger), 10.0, 0.2);
  EXPECT_NEAR(angle_from_rest(first, 1, finger), 10.0, 0.2);

  const std::size_t wrist = codec::wrist_bone(codec::Group::RightHand);
  codec::Clip hand = turning_clip(
      5, 25, [](std::size_t f) { return f == 2 ? 170.0 : 0.0; }, wrist);
  counts = limit_rotation_steps(hand, 80.0);
  EXPECT_EQ(counts.flagged, 1u);
  EXPECT_FALSE(hand.frames[2].group_valid(codec::Group::RightHand));
  EXPECT_TRUE(hand.frames[3].group_valid(codec::Group::RightHand));
}

}  // namespace
}  // namespace signts::import
