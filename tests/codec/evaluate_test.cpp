// SPDX-License-Identifier: MIT
#include "signts/codec/evaluate.hpp"

#include <gtest/gtest.h>

#include <glm/gtc/quaternion.hpp>

#include "signts/codec/generator.hpp"

using namespace signts::codec;

namespace {
Clip clip_of(double s) {
  GeneratorOptions o;
  o.seconds = s;
  return generate_motion(o);
}
}  // namespace

TEST(Evaluate, IdenticalClipsHaveNoError) {
  const Clip c = clip_of(1);
  const auto r = compare_clips(c, c);
  EXPECT_EQ(r.frames_compared, 25u);
  EXPECT_EQ(r.overall.orient_deg.max, 0);
  EXPECT_EQ(r.overall.shell_mm.max, 0);
  EXPECT_EQ(r.groups[2].tip_mm.samples, 25u * 5);
}

TEST(Evaluate, AShoulderTurnMovesTheFingertipsByTheArmLength) {
  const Clip c = clip_of(0.04);
  Clip d = c;
  Bone& arm = d.frames[0].bones[7];  // l_upper_arm
  const glm::mat3 m = glm::mat3(arm.x_axis, arm.y_axis, arm.z_axis) *
                      glm::mat3_cast(glm::angleAxis(0.01f, glm::vec3(0, 0, 1)));
  arm.x_axis = m[0];
  arm.y_axis = m[1];
  arm.z_axis = m[2];
  const auto r = compare_clips(c, d);
  EXPECT_NEAR(r.groups[0].orient_deg.max, 0.573, 0.01);  // 0.01 rad
  // Fingertips move by about the angle times their distance from the shoulder (0.2-0.8 m).
  EXPECT_GT(r.groups[2].tip_mm.max, 0.01 * 200);
  EXPECT_LT(r.groups[2].tip_mm.max, 0.01 * 800);
  EXPECT_EQ(r.groups[3].tip_mm.max, 0);  // the other hand does not move
  // The worst body shell vertex is on the forearm: 290 mm of upper arm + 30 mm of shell.
  EXPECT_GT(r.groups[0].shell_mm.max, 0.01 * 30);
  EXPECT_LT(r.groups[0].shell_mm.max, 0.01 * 321);
}

TEST(Evaluate, InvalidGroupsAreLeftOut) {
  const Clip c0 = clip_of(0.08);
  Clip c = c0, d = c0;
  c.frames[1].valid = 0b1101;  // face missing in frame 1
  d.frames[1].bones[20].position.x += 100;
  const auto r = compare_clips(c, d);
  EXPECT_EQ(r.groups[1].face_mm.max, 0);
  EXPECT_EQ(r.groups[1].face_mm.samples, 20u);
}

TEST(Evaluate, RateCountsBytesOverTheClipAndPeaksOverOneSecond) {
  // 50 frames at 25 fps: 500 bytes each, plus a 2000-byte burst at frame 30.
  std::vector<std::size_t> sizes(50, 500), first(50);
  for (std::size_t i = 0; i < 50; ++i) first[i] = i;
  sizes[30] += 2000;
  const auto r = es_rate(sizes, first, {25, 1}, 50);
  EXPECT_DOUBLE_EQ(r.kbps_mean, (50 * 500 + 2000) * 8 / 2.0 / 1000);
  EXPECT_DOUBLE_EQ(r.kbps_peak, (25 * 500 + 2000) * 8 / 1000.0);
}

TEST(Evaluate, ActivityIsTheStepAndWhatAConstantVelocityMisses) {
  Clip still;
  still.frames.assign(10, rest_frame(still.skeleton));
  for (const MotionActivity& a : measure_activity(still)) {
    EXPECT_EQ(a.step_mm_rms, 0);
    EXPECT_EQ(a.accel_mm_rms, 0);
    EXPECT_EQ(a.samples > 0, true);
  }
  // The whole avatar glides 2 mm a frame: every point steps 2 mm, and a
  // constant-velocity predictor misses nothing.
  Clip glide = still;
  for (std::size_t f = 0; f < glide.frames.size(); ++f) glide.frames[f].bones[0].position.x += 2.0f * f;
  for (const MotionActivity& a : measure_activity(glide)) {
    EXPECT_NEAR(a.step_mm_rms, 2.0, 1e-3);
    EXPECT_NEAR(a.accel_mm_rms, 0.0, 1e-3);
  }
  // Jitter: the face points jump 1 mm back and forth. The step is 2 mm
  // (after the first), the second difference 4 mm; the other groups stay still.
  Clip jitter = still;
  for (std::size_t f = 0; f < jitter.frames.size(); ++f)
    for (std::size_t b = 16; b < 36; ++b) jitter.frames[f].bones[b].position.y += (f % 2 == 0) ? 1.0f : -1.0f;
  const auto a = measure_activity(jitter);
  EXPECT_NEAR(a[1].step_mm_rms, 2.0, 1e-3);
  EXPECT_NEAR(a[1].accel_mm_rms, 4.0, 1e-3);
  EXPECT_EQ(a[0].step_mm_rms, 0);
  EXPECT_EQ(a[2].accel_mm_rms, 0);
  // Frames with the group invalid break the runs: nothing is counted across them.
  Clip gaps = jitter;
  for (std::size_t f = 0; f < gaps.frames.size(); f += 2) gaps.frames[f].valid = 0b1101;
  EXPECT_EQ(measure_activity(gaps)[1].samples, 0u);
}
