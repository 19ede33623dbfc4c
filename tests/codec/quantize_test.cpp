// SPDX-License-Identifier: MIT
// The v1 quantisers, exhaustively: docs/format/v1.md §3 states the bounds tested here.
#include "signts/codec/quantize.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/quaternion.hpp>
#include <random>

#include "signts/codec/rotation.hpp"

using namespace signts::codec;

TEST(QuantizeQuat, DequantizeThenQuantizeReturnsTheSameCodeForEveryCode) {
  for (unsigned bits : {10u, 12u}) {
    std::uint32_t mismatches = 0;
    for (std::uint32_t i = 0; i <= quat_max_code(bits); ++i)
      mismatches += quantize_quat_component(dequantize_quat_component(i, bits), bits) != i;
    EXPECT_EQ(mismatches, 0u) << "bits=" << bits;
  }
}

TEST(QuantizeQuat, WorstCaseErrorIsHalfAStepOverEveryCodeInterval) {
  // For every code, the floats just inside both edges of its interval decode
  // within 1/(2q) (+ float rounding) of themselves.
  for (unsigned bits : {10u, 12u}) {
    const double q = quat_scale(bits);
    const double bound = 0.5 / q + 1e-6;
    double worst = 0;
    for (std::uint32_t i = 0; i <= quat_max_code(bits); ++i) {
      const double centre = (static_cast<double>(i) - q) / q;
      for (double edge : {centre - 0.5 / q + 1e-7, centre + 0.5 / q - 1e-7, centre}) {
        const float f = static_cast<float>(std::clamp(edge, -1.0, 1.0));
        const std::uint32_t code = quantize_quat_component(f, bits);
        EXPECT_LE(code, quat_max_code(bits));
        worst = std::max(worst, std::fabs(static_cast<double>(dequantize_quat_component(code, bits)) - f));
      }
    }
    EXPECT_LE(worst, bound) << "bits=" << bits;
    EXPECT_GT(worst, 0.45 / q) << "the bound is tight, bits=" << bits;
  }
}

TEST(QuantizeQuat, ZeroAndBothEndsAreExactAndOutOfRangeClamps) {
  EXPECT_EQ(quantize_quat_component(0.0f, 10), 511u);
  EXPECT_EQ(quantize_quat_component(1.0f, 10), 1022u);
  EXPECT_EQ(quantize_quat_component(-1.0f, 10), 0u);
  EXPECT_EQ(quantize_quat_component(1.5f, 10), 1022u);
  EXPECT_EQ(quantize_quat_component(-7.0f, 12), 0u);
  EXPECT_EQ(quantize_quat_component(std::nanf(""), 12), 2047u);
  EXPECT_EQ(dequantize_quat_component(511, 10), 0.0f);
  EXPECT_EQ(dequantize_quat_component(1022, 10), 1.0f);
}

TEST(QuantizeQuat, RotationErrorStaysWithinTheDocumentedBound) {
  // docs/format/v1.md: at most 2 * asin(1/q): 0.224 deg at 10 bits, 0.056 deg at 12 bits.
  std::mt19937 rng(1);
  std::normal_distribution<float> n(0, 1);
  for (unsigned bits : {10u, 12u}) {
    const double bound = 2 * std::asin(1.0 / quat_scale(bits)) * 180 / 3.14159265358979;
    double worst = 0;
    for (int i = 0; i < 200000; ++i) {
      const glm::quat q = canonical(glm::normalize(glm::quat(n(rng), n(rng), n(rng), n(rng))));
      const float c[4] = {q.x, q.y, q.z, q.w};
      float d[4];
      for (int k = 0; k < 4; ++k) d[k] = dequantize_quat_component(quantize_quat_component(c[k], bits), bits);
      worst = std::max(worst, angle_between_deg(q, glm::quat(d[3], d[0], d[1], d[2])));
    }
    EXPECT_LE(worst, bound) << "bits=" << bits;
  }
}

TEST(QuantizeFacePosition, RoundsToTheNearestMillimetreForEveryCode) {
  std::uint32_t mismatches = 0;
  double worst = 0;
  for (std::uint32_t i = 0; i < 4096; ++i) {
    mismatches += quantize_face_position(dequantize_face_position(i)) != i;
    const float centre = dequantize_face_position(i);
    for (float f : {centre - 0.4999f, centre + 0.4999f}) {
      if (f < -1024 || f > 3071) continue;
      worst = std::max(
          worst, static_cast<double>(std::fabs(dequantize_face_position(quantize_face_position(f)) - f)));
    }
  }
  EXPECT_EQ(mismatches, 0u);
  EXPECT_LE(worst, 0.5);
  EXPECT_EQ(quantize_face_position(-5000.0f), 0u);
  EXPECT_EQ(quantize_face_position(5000.0f), 4095u);
  EXPECT_EQ(quantize_face_position(0.0f), 1024u);
}
