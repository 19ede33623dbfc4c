// SPDX-License-Identifier: MIT
#include "signts/codec/rotation.hpp"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <random>

using namespace signts::codec;

namespace {
glm::quat random_quat(std::mt19937& rng) {
  std::normal_distribution<float> n(0, 1);
  return glm::normalize(glm::quat(n(rng), n(rng), n(rng), n(rng)));
}
}  // namespace

TEST(QuatFromMatrix, RecoversEveryRandomRotationInCanonicalSign) {
  std::mt19937 rng(11);
  double worst = 0;
  for (int i = 0; i < 100000; ++i) {
    const glm::quat q = random_quat(rng);
    const glm::quat r = quat_from_matrix(glm::mat3_cast(q));
    EXPECT_GE(r.w, 0.0f);
    worst = std::max(worst, angle_between_deg(q, r));
  }
  EXPECT_LT(worst, 0.01);
}

TEST(QuatFromMatrix, HandlesHalfTurnsWhereTheTraceIsMinusOne) {
  // 180 degree turns about each axis and a diagonal: the w-branch would divide by ~0.
  const glm::vec3 axes[] = {{1, 0, 0},
                            {0, 1, 0},
                            {0, 0, 1},
                            glm::normalize(glm::vec3(1, 1, 1)),
                            glm::normalize(glm::vec3(-1, 2, 0.5f))};
  for (const auto& a : axes) {
    const glm::quat q = glm::angleAxis(3.14159265f, a);
    const glm::quat r = quat_from_matrix(glm::mat3_cast(q));
    EXPECT_LT(angle_between_deg(q, r), 0.01) << a.x << "," << a.y << "," << a.z;
    EXPECT_NEAR(glm::length(r), 1.0f, 1e-6f);
  }
}

TEST(QuatFromMatrix, ReorthonormalisesNoisyInput) {
  std::mt19937 rng(2);
  std::normal_distribution<float> noise(0, 0.01f);
  double worst = 0;
  for (int i = 0; i < 2000; ++i) {
    const glm::quat q = random_quat(rng);
    glm::mat3 m = glm::mat3_cast(q);
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) m[c][r] += noise(rng);
    const glm::mat3 o = orthonormalize(m);
    EXPECT_NEAR(glm::determinant(o), 1.0f, 1e-4f);
    worst = std::max(worst, angle_between_deg(q, quat_from_matrix(m)));
  }
  EXPECT_LT(worst, 3.0);  // 1 % noise on every entry moves the rotation by about a degree
}

TEST(QuatFromMatrix, DegenerateAndReflectedInputStillGiveARotation) {
  const glm::mat3 zero(0.0f);
  const glm::mat3 reflect(glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, -1));
  const glm::mat3 parallel(glm::vec3(0, 1, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, 1));
  for (const auto& m : {zero, reflect, parallel}) {
    const glm::mat3 o = orthonormalize(m);
    EXPECT_NEAR(glm::determinant(o), 1.0f, 1e-5f);
    EXPECT_NEAR(glm::length(quat_from_matrix(m)), 1.0f, 1e-6f);
  }
  EXPECT_LT(angle_between_deg(quat_from_matrix(reflect), glm::quat(1, 0, 0, 0)), 1e-3);
}

TEST(Canonical, PicksTheUniqueSignOfEachRotation) {
  EXPECT_EQ(canonical(glm::quat(-1, 0, 0, 0)), glm::quat(1, 0, 0, 0));
  EXPECT_EQ(canonical(glm::quat(0, -1, 0, 0)), glm::quat(0, 1, 0, 0));
  EXPECT_EQ(canonical(glm::quat(0, 0, -0.6f, 0.8f)), glm::quat(0, 0, 0.6f, -0.8f));
  EXPECT_EQ(canonical(glm::quat(0.5f, -0.5f, 0.5f, -0.5f)), glm::quat(0.5f, -0.5f, 0.5f, -0.5f));
}
