// SPDX-License-Identifier: MIT
// V2Frame syntax, coding and reconstruction: docs/format/v2.md §3.
#include "v2_frame.hpp"

#include <cmath>
#include <glm/mat3x3.hpp>
#include <string>

#include "signts/codec/quantize.hpp"
#include "signts/codec/rotation.hpp"
#include "v1/v1_frame.hpp"

namespace signts::codec::v2 {
namespace {
using core::Error;
using core::ErrorCode;
using core::Location;

constexpr const char* kComponentName[4] = {"qx", "qy", "qz", "qw"};

bool is_face(std::size_t bone) { return bone >= kBodyBones && bone < kBodyBones + kFaceBones; }

std::string where(std::size_t bone, std::size_t c) {
  return "bone " + std::to_string(bone) + " " + kComponentName[c];
}

float symbol_value(const CodedComponent& c, unsigned bits) {
  switch (c.symbol) {
    case Symbol::Literal:
      return dequantize_quat_component(c.code, bits);
    case Symbol::Zero:
      return 0.0f;
    case Symbol::PlusOne:
      return 1.0f;
    case Symbol::MinusOne:
      return -1.0f;
  }
  return 0.0f;
}

bool decodes_to_zero(const std::array<CodedComponent, 4>& coded, std::size_t bone,
                     const V2ComponentTable& t) {
  const unsigned bits = v1::quat_bits(bone);
  for (std::size_t c = 0; c < 4; ++c) {
    const float v = t.transmitted[bone][c] ? symbol_value(coded[c], bits)
                                           : dequantize_quat_component(t.default_code[bone][c], bits);
    if (v != 0.0f) return false;
  }
  return true;
}

/// The zero-quaternion guard of code_frame(): literals instead of '00', and if
/// every literal is still code 0.0, the largest component moves one step off 0.
void avoid_zero_quaternion(const std::array<float, 4>& v, std::size_t bone, const V2ComponentTable& t,
                           std::array<CodedComponent, 4>& coded) {
  const unsigned bits = v1::quat_bits(bone);
  for (std::size_t c = 0; c < 4; ++c)
    if (t.transmitted[bone][c] && coded[c].symbol == Symbol::Zero)
      coded[c] = {Symbol::Literal, static_cast<std::uint16_t>(quantize_quat_component(v[c], bits))};
  if (!decodes_to_zero(coded, bone, t)) return;
  std::size_t best = 4;
  for (std::size_t c = 0; c < 4; ++c)
    if (t.transmitted[bone][c] && (best == 4 || std::fabs(v[c]) > std::fabs(v[best]))) best = c;
  if (best == 4) return;  // cannot happen: parse_v2_components() rejects such tables
  const std::uint32_t zero = quat_scale(bits);
  coded[best] = {Symbol::Literal, static_cast<std::uint16_t>(v[best] < 0 ? zero - 1 : zero + 1)};
}
}  // namespace

std::array<float, 4> component_values(const Bone& bone) {
  const glm::quat q = quat_from_matrix(glm::mat3(bone.x_axis, bone.y_axis, bone.z_axis));  // canonical sign
  return {q.x, q.y, q.z, q.w};
}

CodedComponent classify(float value, unsigned bits, const V2Parameters& p) {
  if (std::fabs(value) < p.zero_interval) return {Symbol::Zero, 0};
  if (value > p.one_interval) return {Symbol::PlusOne, 0};
  if (value < -p.one_interval) return {Symbol::MinusOne, 0};
  return {Symbol::Literal, static_cast<std::uint16_t>(quantize_quat_component(value, bits))};
}

CodedFrame code_frame(const Frame& frame, const FrameTables& t) {
  SIGNTS_ASSERT(frame.bones.size() == kBoneCount, "v2 frames have 78 bones");
  CodedFrame f;
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    const auto v = component_values(frame.bones[b]);
    const unsigned bits = v1::quat_bits(b);
    for (std::size_t c = 0; c < 4; ++c)
      if (t.components.transmitted[b][c]) f.quat[b][c] = classify(v[c], bits, t.parameters);
    if (decodes_to_zero(f.quat[b], b, t.components)) avoid_zero_quaternion(v, b, t.components, f.quat[b]);
  }
  for (std::size_t i = 0; i < kFaceBones; ++i) {
    const glm::vec3& p = frame.bones[kBodyBones + i].position;
    for (int c = 0; c < 3; ++c)
      f.face_pos[i][static_cast<std::size_t>(c)] = static_cast<std::uint16_t>(quantize_face_position(p[c]));
  }
  return f;
}

// quat_component(n) {                           docs/format/v2.md §3.2
//   is_literal                 1
//   if (is_literal)
//     literal_code             n     // v1 code: i = floor(f*q + 0.5) + q, q = 2^(n-1) - 1
//   else {
//     is_one                   1     // '00' -> 0.0
//     if (is_one) is_negative  1     // '010' -> +1.0, '011' -> -1.0
//   }
// }
void write_component(core::BitWriter& w, const CodedComponent& c, unsigned bits) {
  switch (c.symbol) {
    case Symbol::Literal:
      w.write_bits(1, 1);
      w.write_bits(c.code, bits);
      return;
    case Symbol::Zero:
      w.write_bits(0b00, 2);
      return;
    case Symbol::PlusOne:
      w.write_bits(0b010, 3);
      return;
    case Symbol::MinusOne:
      w.write_bits(0b011, 3);
      return;
  }
}

core::Result<CodedComponent> read_component(core::BitReader& r, unsigned bits) {
  const std::size_t start = r.bit_position() / 8;
  CodedComponent c;
  if (r.read_flag()) {
    c.symbol = Symbol::Literal;
    c.code = static_cast<std::uint16_t>(r.read_bits(bits));
  } else if (!r.read_flag()) {
    c.symbol = Symbol::Zero;
  } else {
    c.symbol = r.read_flag() ? Symbol::MinusOne : Symbol::PlusOne;
  }
  if (r.error()) return Error(ErrorCode::CorruptPrefixCode, "code word cut short", Location::at_byte(start));
  if (c.symbol == Symbol::Literal && c.code > quat_max_code(bits))
    return Error(ErrorCode::BadValue, "reserved literal code " + std::to_string(c.code),
                 Location::at_byte(start));
  return c;
}

// V2Frame() {                                   docs/format/v2.md §3.1
//   for (b = 0; b < 78; b++) {
//     for (c = 0; c < 4; c++)                   // qx qy qz qw
//       if (transmitted[b][c]) quat_component(quat_bits(b))   // 10 body/hands, 12 face
//     if (16 <= b && b < 36)
//       for (k = 0; k < 3; k++) face_position  12   // px py pz, bias 1024
//   }
//   while (!bytealigned()) padding_bit  1 = '0'
// }
void write_frame(core::BitWriter& w, const CodedFrame& f, const V2ComponentTable& t) {
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    const unsigned bits = v1::quat_bits(b);
    for (std::size_t c = 0; c < 4; ++c)
      if (t.transmitted[b][c]) write_component(w, f.quat[b][c], bits);
    if (is_face(b))
      for (std::uint16_t p : f.face_pos[b - kBodyBones]) w.write_bits(p, kFacePositionBits);
  }
  w.align_to_byte(false);
}

core::Result<CodedFrame> read_frame(core::BitReader& r, const V2ComponentTable& t) {
  CodedFrame f;
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    const unsigned bits = v1::quat_bits(b);
    for (std::size_t c = 0; c < 4; ++c) {
      if (!t.transmitted[b][c]) continue;
      auto coded = read_component(r, bits);
      if (!coded)
        return Error(coded.error().code, where(b, c) + ": " + coded.error().detail, coded.error().where);
      f.quat[b][c] = *coded;
    }
    if (!is_face(b)) continue;
    const std::size_t start = r.bit_position() / 8;
    for (auto& p : f.face_pos[b - kBodyBones]) p = static_cast<std::uint16_t>(r.read_bits(kFacePositionBits));
    if (r.error())
      return Error(ErrorCode::Truncated,
                   "bone " + std::to_string(b) + ": frame ends inside the face position",
                   Location::at_byte(start));
  }
  r.skip_bits((8 - r.bit_position() % 8) % 8);  // padding: decoders ignore its value
  return f;
}

std::array<std::array<float, 4>, kBoneCount> decoded_components(const CodedFrame& f,
                                                                const V2ComponentTable& t) {
  std::array<std::array<float, 4>, kBoneCount> v{};
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    const unsigned bits = v1::quat_bits(b);
    for (std::size_t c = 0; c < 4; ++c)
      v[b][c] = t.transmitted[b][c] ? symbol_value(f.quat[b][c], bits)
                                    : dequantize_quat_component(t.default_code[b][c], bits);
  }
  return v;
}

core::Result<void> reconstruct(const CodedFrame& f, const V2ComponentTable& t, const StreamHeader& h,
                               Frame& out) {
  return v1::reconstruct_frame(decoded_components(f, t), f.face_pos, h, out);
}

}  // namespace signts::codec::v2
