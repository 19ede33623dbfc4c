// SPDX-License-Identifier: MIT
// BodyAnimationFrame syntax, quantisation and reconstruction: docs/format/v1.md.
#include "v1_frame.hpp"

#include <glm/mat3x3.hpp>

#include "signts/codec/quantize.hpp"
#include "signts/codec/rotation.hpp"

namespace signts::codec::v1 {
namespace {
using core::Error;
using core::ErrorCode;
using core::Location;

bool is_face(std::size_t bone) { return bone >= kBodyBones && bone < kBodyBones + kFaceBones; }
}  // namespace

unsigned quat_bits(std::size_t bone) {
  if (bone < kBodyBones) return kBodyQuatBits;
  return is_face(bone) ? kFaceQuatBits : kHandQuatBits;
}

QuantFrame quantize_frame(const Frame& frame) {
  SIGNTS_ASSERT(frame.bones.size() == kBoneCount, "v1 frames have 78 bones");
  QuantFrame q;
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    const Bone& bone = frame.bones[b];
    const glm::quat r = quat_from_matrix(glm::mat3(bone.x_axis, bone.y_axis, bone.z_axis));
    const unsigned bits = quat_bits(b);
    const float comp[4] = {r.x, r.y, r.z, r.w};  // bitstream order qx qy qz qw
    for (std::size_t c = 0; c < 4; ++c)
      q.quat[b][c] = static_cast<std::uint16_t>(quantize_quat_component(comp[c], bits));
  }
  for (std::size_t f = 0; f < kFaceBones; ++f) {
    const glm::vec3& p = frame.bones[kBodyBones + f].position;
    for (int c = 0; c < 3; ++c)
      q.face_pos[f][static_cast<std::size_t>(c)] = static_cast<std::uint16_t>(quantize_face_position(p[c]));
  }
  return q;
}

core::Result<void> dequantize_frame(const QuantFrame& q, const StreamHeader& h, Frame& out) {
  SIGNTS_RETURN_IF_ERROR(check_frame(q));
  ComponentValues v{};
  for (std::size_t b = 0; b < kBoneCount; ++b)
    for (std::size_t k = 0; k < 4; ++k) v[b][k] = dequantize_quat_component(q.quat[b][k], quat_bits(b));
  return reconstruct_frame(v, q.face_pos, h, out);
}

core::Result<void> check_frame(const QuantFrame& q) {
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    const unsigned bits = quat_bits(b);
    std::array<float, 4> v{};
    for (std::size_t k = 0; k < 4; ++k) {
      if (q.quat[b][k] > quat_max_code(bits))
        return Error(ErrorCode::BadValue, "bone " + std::to_string(b) + ": reserved quaternion code " +
                                              std::to_string(q.quat[b][k]));
      v[k] = dequantize_quat_component(q.quat[b][k], bits);
    }
    const glm::quat r(v[3], v[0], v[1], v[2]);
    if (glm::dot(r, r) == 0.0f)
      return Error(ErrorCode::BadValue, "bone " + std::to_string(b) + ": all-zero quaternion");
  }
  return {};
}

core::Result<void> reconstruct_frame(const ComponentValues& v,
                                     const std::array<std::array<std::uint16_t, 3>, kFaceBones>& face_pos,
                                     const StreamHeader& h, Frame& out) {
  out.bones.resize(kBoneCount);
  out.valid = kAllGroupsValid;
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    const glm::quat r(v[b][3], v[b][0], v[b][1], v[b][2]);
    if (glm::dot(r, r) == 0.0f)
      return Error(ErrorCode::BadValue, "bone " + std::to_string(b) + ": all-zero quaternion");
    const glm::mat3 m = matrix_from_quat(r);  // renormalises
    Bone& bone = out.bones[b];
    bone.length = h.lengths[b];
    bone.x_axis = m[0];
    bone.y_axis = m[1];
    bone.z_axis = m[2];
    bone.position = h.positions[b];
  }
  for (std::size_t f = 0; f < kFaceBones; ++f)
    for (int c = 0; c < 3; ++c)
      out.bones[kBodyBones + f].position[c] =
          dequantize_face_position(face_pos[f][static_cast<std::size_t>(c)]);
  return {};
}

// BodyAnimationFrame {                          docs/format/v1.md §2
//   BodySection      16 x { qx qy qz qw : bit(10) }                      640 bits
//   FaceSection      20 x { qx qy qz qw : bit(12); px py pz : bit(12) } 1680 bits
//   LeftHandSection  21 x { qx qy qz qw : bit(10) }                      840 bits
//   RightHandSection 21 x { qx qy qz qw : bit(10) }                      840 bits
// }
void write_frame(core::BitWriter& w, const QuantFrame& q) {
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    const unsigned bits = quat_bits(b);
    for (std::uint16_t c : q.quat[b]) w.write_bits(c, bits);
    if (is_face(b))
      for (std::uint16_t p : q.face_pos[b - kBodyBones]) w.write_bits(p, kFacePositionBits);
  }
}

core::Result<QuantFrame> read_frame(core::BitReader& r) {
  QuantFrame q;
  const std::size_t start = r.bit_position();
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    const unsigned bits = quat_bits(b);
    for (auto& c : q.quat[b]) c = static_cast<std::uint16_t>(r.read_bits(bits));
    if (is_face(b))
      for (auto& p : q.face_pos[b - kBodyBones])
        p = static_cast<std::uint16_t>(r.read_bits(kFacePositionBits));
    if (r.error())
      return Error(ErrorCode::Truncated, "BodyAnimationFrame ends inside bone " + std::to_string(b),
                   Location::at_byte((start / 8)));
  }
  return q;
}

}  // namespace signts::codec::v1
