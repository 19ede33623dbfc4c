// SPDX-License-Identifier: MIT
// What the transmitter sends each period, and when (no sockets).
#include "frame_source.hpp"

#include <gtest/gtest.h>

#include "signts/codec/generator.hpp"
#include "signts/codec/rotation.hpp"
#include "signts/live/transmitter.hpp"

namespace signts::live {
namespace {

codec::Clip clip_of(double seconds, std::uint32_t seed) {
  codec::GeneratorOptions o;
  o.seconds = seconds;
  o.seed = seed;
  return codec::generate_motion(o);
}

TEST(FrameDeadline, ExactOverAnHourAndAtNtscRates) {
  EXPECT_EQ(frame_deadline_ns(0, {25, 1}), 0);
  EXPECT_EQ(frame_deadline_ns(1, {25, 1}), 40'000'000);
  EXPECT_EQ(frame_deadline_ns(25 * 3600, {25, 1}), 3600'000'000'000);
  EXPECT_EQ(frame_deadline_ns(30000LL * 36, {30000, 1001}), 36'036'000'000'000);  // 36 036 s exactly
  // Each deadline is computed from n, not accumulated: consecutive periods differ by at most 1 ns.
  for (std::int64_t n = 107'000; n < 108'000; ++n) {
    const auto d = frame_deadline_ns(n + 1, {30000, 1001}) - frame_deadline_ns(n, {30000, 1001});
    EXPECT_NEAR(static_cast<double>(d), 33'366'666.7, 1.0);
  }
}

TEST(FrameSource, RestPoseWhenIdle) {
  const codec::Frame rest = codec::rest_frame(codec::Skeleton::standard());
  detail::FrameSource s(rest, {25, 1}, 4);
  for (int i = 0; i < 3; ++i) {
    auto nx = s.next();
    EXPECT_EQ(nx.frame, rest);
    EXPECT_FALSE(nx.clip_frame);
  }
}

TEST(FrameSource, ClipFramesUnchangedWithEasedTransitionsBetween) {
  const codec::Frame rest = codec::rest_frame(codec::Skeleton::standard());
  const auto a = clip_of(1, 1), b = clip_of(1, 2);
  detail::FrameSource s(rest, {25, 1}, 4);
  s.enqueue({a, 1.0});
  s.enqueue({b, 1.0});
  std::vector<detail::FrameSource::Next> out;
  for (int i = 0; i < 4 + 25 + 4 + 25 + 4 + 2; ++i) out.push_back(s.next());
  std::size_t i = 0;
  // rest -> a: 4 transition frames (a's first frame differs from rest).
  for (; i < 4; ++i) EXPECT_FALSE(out[i].clip_frame) << i;
  for (std::size_t k = 0; k < 25; ++k, ++i) {
    EXPECT_TRUE(out[i].clip_frame);
    EXPECT_EQ(out[i].frame, a.frames[k]) << k;
    EXPECT_EQ(out[i].clip_finished, k == 24);
  }
  for (std::size_t k = 0; k < 4; ++k, ++i) EXPECT_FALSE(out[i].clip_frame);
  for (std::size_t k = 0; k < 25; ++k, ++i) EXPECT_EQ(out[i].frame, b.frames[k]) << k;
  for (std::size_t k = 0; k < 4; ++k, ++i) EXPECT_NE(out[i].frame, rest);
  EXPECT_EQ(out[i].frame, rest);
  // The easing moves monotonically: each transition frame's root turns further from rest.
  auto q = [](const codec::Bone& bone) {
    return codec::quat_from_matrix(glm::mat3(bone.x_axis, bone.y_axis, bone.z_axis));
  };
  const glm::quat q_rest = q(rest.bones[0]);
  const double total = codec::angle_between_deg(q_rest, q(a.frames[0].bones[0]));
  double prev = 0;
  for (std::size_t k = 0; k < 4; ++k) {
    const double ang = codec::angle_between_deg(q_rest, q(out[k].frame.bones[0]));
    EXPECT_GT(ang, prev - 1e-3) << k;
    EXPECT_LT(ang, total + 1e-3) << k;
    prev = ang;
  }
}

TEST(FrameSource, SpeedPicksNearestClipFrames) {
  const codec::Frame rest = codec::rest_frame(codec::Skeleton::standard());
  const auto a = clip_of(2, 3);  // 50 frames
  detail::FrameSource s(rest, {25, 1}, 0);
  s.enqueue({a, 2.0});
  std::vector<codec::Frame> got;
  for (int i = 0; i < 30; ++i) {
    auto nx = s.next();
    if (nx.clip_frame) got.push_back(nx.frame);
  }
  ASSERT_EQ(got.size(), 25u);
  for (std::size_t k = 0; k < got.size(); ++k) EXPECT_EQ(got[k], a.frames[2 * k]);
}

TEST(FrameSource, StopAllEasesBackToRest) {
  const codec::Frame rest = codec::rest_frame(codec::Skeleton::standard());
  detail::FrameSource s(rest, {25, 1}, 3);
  s.enqueue({clip_of(2, 4), 1.0});
  s.enqueue({clip_of(2, 5), 1.0});
  for (int i = 0; i < 10; ++i) s.next();
  s.clear();
  EXPECT_EQ(s.queued(), 0u);
  for (int i = 0; i < 3; ++i) EXPECT_NE(s.next().frame, rest);
  EXPECT_EQ(s.next().frame, rest);
}

}  // namespace
}  // namespace signts::live
