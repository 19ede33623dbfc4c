// SPDX-License-Identifier: MIT
#pragma once
// Minimal quaternion and vector arithmetic for codec v4 (docs/format/v4.md §6).
//
// READ ME FIRST: the decoder's reconstruction is normative down to the bit, so
// every operation here is written out in binary32 (+, -, *, /, sqrt, all
// correctly rounded by IEEE 754) in a fixed order, and the v4 sources are
// compiled with -ffp-contract=off (no fused multiply-add). Encoder and decoder
// then reconstruct identical values on every IEEE-754 platform: no drift.
// Quaternions are (w, x, y, z), Hamilton convention, as glm.
#include <cmath>

namespace signts::codec::v4 {

struct V3 {
  float x = 0, y = 0, z = 0;
};
struct Q {
  float w = 1, x = 0, y = 0, z = 0;
};

inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator*(float s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline float dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline float norm2(V3 a) { return dot(a, a); }

inline Q mul(Q a, Q b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}
inline Q conj(Q a) { return {a.w, -a.x, -a.y, -a.z}; }
inline float qdot(Q a, Q b) { return a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z; }
/// Unit length, w >= 0 (q and -q are the same rotation). A zero quaternion gives identity.
inline Q normalize_pos(Q a) {
  const float n2 = a.w * a.w + a.x * a.x + a.y * a.y + a.z * a.z;
  if (!(n2 > 1e-30f)) return Q{};
  const float s = (a.w < 0 ? -1.0f : 1.0f) / std::sqrt(n2);
  return {a.w * s, a.x * s, a.y * s, a.z * s};
}
/// Rotates v by the unit quaternion q: v + 2w (u x v) + 2 u x (u x v).
inline V3 rotate(Q q, V3 v) {
  const V3 u{q.x, q.y, q.z};
  const V3 t = 2.0f * cross(u, v);
  return v + q.w * t + cross(u, t);
}
/// 1 - |<a, b>|: 0 for the same rotation, about angle^2 / 8 for small angles.
inline float qdistance(Q a, Q b) { return 1.0f - std::fabs(qdot(a, b)); }

}  // namespace signts::codec::v4
