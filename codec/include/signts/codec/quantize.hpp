// SPDX-License-Identifier: MIT
#pragma once
// The v1 quantisers (docs/format/v1.md §3). Pure functions, constexpr-free
// only because std::floor is not constexpr in C++20.
//
// Quaternion component f in [-1, 1] with n bits; q = 2^(n-1) - 1:
//     i = floor(f * q + 0.5) + q          (encoder; f clamped to [-1, 1])
//     f = (i - q) / q                     (decoder)
// so codes 0 .. 2q cover [-1, 1] with step 1/q, and 0, +1 and -1 are exact
// (code q, 2q and 0). The top code 2^n - 1 is never produced; a decoder rejects
// it. Worst-case component error is half a step: 1/(2q) (10 bits: 9.78e-4,
// 12 bits: 2.44e-4). Four components then move the unit quaternion by at most
// |e| <= 2 * 1/(2q) = 1/q, which bounds the rotation error by 2 * asin(1/q)
// ~= 2/q rad before renormalisation (10 bits: 0.224 deg, 12 bits: 0.056 deg);
// tests/codec/quantize_test.cpp checks the component bound exhaustively over
// every code and the angle bound over a dense sample of rotations.
//
// Face position component p (mm), 12 bits, bias 1024:
//     i = floor(p + 0.5) + 1024           (p clamped to [-1024, 3071])
//     p = i - 1024
// i.e. rounding to the nearest millimetre; worst-case error 0.5 mm.
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace signts::codec {

constexpr std::uint32_t quat_scale(unsigned bits) { return (1u << (bits - 1)) - 1; }
constexpr std::uint32_t quat_max_code(unsigned bits) { return 2 * quat_scale(bits); }

/// floor() for |t| < 2^31, without a libm call (x86-64 baseline has no roundss).
inline std::int32_t floor_to_int(float t) {
  const auto i = static_cast<std::int32_t>(t);  // truncates toward zero
  return i - (t < static_cast<float>(i) ? 1 : 0);
}

inline std::uint32_t quantize_quat_component(float f, unsigned bits) {
  if (!(f == f)) return quat_scale(bits);  // NaN -> 0.0
  const float q = static_cast<float>(quat_scale(bits));
  const float c = std::clamp(f, -1.0f, 1.0f);
  return static_cast<std::uint32_t>(floor_to_int(c * q + 0.5f) + static_cast<std::int32_t>(quat_scale(bits)));
}

inline float dequantize_quat_component(std::uint32_t code, unsigned bits) {
  const auto q = static_cast<std::int32_t>(quat_scale(bits));
  return static_cast<float>(static_cast<std::int32_t>(code) - q) / static_cast<float>(q);
}

inline constexpr std::int32_t kFacePositionBias = 1024;
inline constexpr unsigned kFacePositionBits = 12;

inline std::uint32_t quantize_face_position(float p) {
  const float lo = -static_cast<float>(kFacePositionBias);
  const float hi = static_cast<float>((1 << kFacePositionBits) - 1 - kFacePositionBias);
  const float c = (p == p) ? std::clamp(p, lo, hi) : 0.0f;
  return static_cast<std::uint32_t>(floor_to_int(c + 0.5f) + kFacePositionBias);
}

inline float dequantize_face_position(std::uint32_t code) {
  return static_cast<float>(static_cast<std::int32_t>(code) - kFacePositionBias);
}

}  // namespace signts::codec
