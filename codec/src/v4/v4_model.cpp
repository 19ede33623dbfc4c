// SPDX-License-Identifier: MIT
// Shared encoder/decoder state of codec v4: docs/format/v4.md §4-6 (normative).
#include "v4_model.hpp"

#include <algorithm>
#include <cmath>

#include "signts/codec/rotation.hpp"
#include "signts/core/assert.hpp"

namespace signts::codec::v4 {

int intra_neighbour(std::size_t bone) {
  if (bone < kBodyBones + kFaceBones) return -1;
  const std::size_t first = bone - (bone - kBodyBones - kFaceBones) % kHandBones;
  const std::size_t i = bone - first;
  if (i == 0) return -1;
  const std::size_t finger = (i - 1) / 4, segment = (i - 1) % 4;
  if (finger < 2) return -1;  // thumb and index: the rest pose
  return static_cast<int>(first + 1 + (finger - 1) * 4 + segment);
}

std::uint8_t coded_groups(std::uint8_t valid) {
  const std::uint8_t body = 1u << static_cast<unsigned>(Group::Body);
  return static_cast<std::uint8_t>((valid & kAllGroupsValid) != 0 ? (valid | body) : 0);
}

// docs/format/v4.md §5.1: step[b][a] = scale(b) / 32 * T / reach[b][a], where
// reach[b][a] is the largest distance from the axis a of bone b's frame over
// its control vectors: the bone vector (0, length, 0), the three shell vectors
// of 30 mm, and the joint offsets of its children that are not face points.
Steps Steps::derive(const StreamHeader& h, const V4Parameters& p) {
  Steps s;
  const Skeleton& skel = Skeleton::standard();
  const float tol = static_cast<float>(p.max_error_um) / 1000.0f;
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    std::array<V3, 8> v{};
    std::size_t n = 0;
    v[n++] = {0, h.lengths[b], 0};
    v[n++] = {kShellMm, 0, 0};
    v[n++] = {0, kShellMm, 0};
    v[n++] = {0, 0, kShellMm};
    float reach[3] = {0, 0, 0};
    auto add = [&](V3 c) {
      reach[0] = std::max(reach[0], std::sqrt(c.y * c.y + c.z * c.z));
      reach[1] = std::max(reach[1], std::sqrt(c.x * c.x + c.z * c.z));
      reach[2] = std::max(reach[2], std::sqrt(c.x * c.x + c.y * c.y));
    };
    for (std::size_t i = 0; i < n; ++i) add(v[i]);
    for (std::size_t c = b + 1; c < kBoneCount; ++c)
      if (skel.bones[c].parent == static_cast<int>(b) && !is_face(c))
        add({h.positions[c].x, h.positions[c].y, h.positions[c].z});
    const Group g = skel.bones[b].group;
    const std::uint8_t scale =
        g == Group::Body ? p.body_scale : (g == Group::Face ? p.face_scale : p.hand_scale);
    const float k = static_cast<float>(scale) / 32.0f * tol;
    for (int a = 0; a < 3; ++a) s.rot[b][static_cast<std::size_t>(a)] = k / reach[a];
    const float finest = std::min(std::min(s.rot[b][0], s.rot[b][1]), s.rot[b][2]);
    s.key_rot[b] = {finest, finest, finest};
  }
  s.pos = static_cast<float>(p.face_position_scale) / 32.0f * tol;
  s.root_pos = static_cast<float>(p.root_position_scale) / 32.0f * tol;
  return s;
}

// docs/format/v4.md §4.4: initial context states, restored at every key frame.
void Contexts::reset() {
  for (auto& g : valid) g = {BitModel{}, BitModel{}};
  for (auto& set : group_moves)
    for (auto& g : set) std::fill(std::begin(g), std::end(g), BitModel{});
  for (auto& set : bone_moves)
    for (auto& b : set)
      for (auto& pm : b) std::fill(std::begin(pm), std::end(pm), BitModel{});
  for (auto& set : zero)
    for (auto& bone : set)
      for (auto& comp : bone)
        for (auto& z : comp) std::fill(std::begin(z), std::end(z), BitModel{});
  for (auto& set : sign)
    for (auto& bone : set)
      for (auto& comp : bone) std::fill(std::begin(comp), std::end(comp), BitModel{});
  for (auto& set : exp_bone)
    for (auto& bone : set)
      for (auto& comp : bone)
        for (auto& mag : comp) std::fill(std::begin(mag), std::end(mag), BitModel{});
  for (auto& set : mant)
    for (auto& comp : set) std::fill(std::begin(comp), std::end(comp), BitModel{});
  for (auto& set : exp_comp)
    for (auto& comp : set) std::fill(std::begin(comp), std::end(comp), BitModel{});
}

Model::Model(const StreamHeader& h, const V4Parameters& p) : steps_(Steps::derive(h, p)) {
  ctx_init_.reset();
  const Skeleton& skel = Skeleton::standard();
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    const Bone& r = skel.rest[b];
    const glm::quat q = quat_from_matrix(glm::mat3(r.x_axis, r.y_axis, r.z_axis));
    rest_q_[b] = normalize_pos(Q{q.w, q.x, q.y, q.z});
    rest_p_[b] = {h.positions[b].x, h.positions[b].y, h.positions[b].z};
  }
  reset_key();
}

void Model::reset_key() {
  ctx_ = ctx_init_;
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    Track& t = tracks_[b];
    t = Track{};
    t.q1 = t.q2 = rest_q_[b];
    t.p1 = t.p2 = rest_p_[b];
  }
  prev_valid_ = kAllGroupsValid;
  prev_group_moves_.fill(1);
}

// v4_residual(b, c) {                               docs/format/v4.md §3.3
//   code_nonzero                          ae(v)
//   if (code_nonzero) {
//     code_negative                       ae(v)
//     do { exponent_more                  ae(v) } while (exponent_more)   // e = count of 1s
//     code_mantissa                       bp(e)  // |code| = 2^e + code_mantissa
//   }
// }
void write_residual(RangeEncoder& rc, Contexts& c, bool key, std::size_t bone, std::size_t comp,
                    std::uint8_t& state, std::int32_t code, unsigned before) {
  const unsigned set = key ? 1 : 0;
  const std::size_t idx = key ? bone_class(bone) : inter_index(bone);
  rc.encode(c.zero[set][idx][comp][detail::kZeroCtx[state]][before], code != 0);
  if (code == 0) {
    state = 0;
    return;
  }
  const bool neg = code < 0;
  rc.encode(c.sign[set][bone_class(bone)][comp][detail::kSignCtx[state]], neg);
  const unsigned mag = state >= 3 ? 1 : 0;
  const auto m = static_cast<std::uint32_t>(neg ? -static_cast<std::int64_t>(code) : code);
  unsigned e = 0;
  while ((m >> (e + 1)) != 0) ++e;
  SIGNTS_ASSERT(e < kMaxExponent, "v4 residual code out of range");
  for (unsigned i = 0; i < e; ++i) rc.encode(detail::exp_ctx(c, set, idx, comp, mag, i), 1);
  rc.encode(detail::exp_ctx(c, set, idx, comp, mag, e), 0);
  if (e > 0) {
    rc.encode(c.mant[set][comp][e], (m >> (e - 1)) & 1u);
    rc.encode_bypass(m & ((1u << (e - 1)) - 1u), e - 1);
  }
  state = static_cast<std::uint8_t>((neg ? 2 : 1) + (m > 1 ? 2 : 0));
}

}  // namespace signts::codec::v4
