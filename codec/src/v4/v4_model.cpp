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

Q Model::predict_rotation(std::size_t b, bool key) {
  const Track& t = tracks_[b];
  Q base;
  if (key || t.depth == 0) {
    const int nb = intra_neighbour(b);
    if (nb < 0 || tracks_[static_cast<std::size_t>(nb)].depth == 0) {
      base = rest_q_[b];
    } else {
      const auto n = static_cast<std::size_t>(nb);
      base = normalize_pos(mul(rest_q_[b], mul(conj(rest_q_[n]), tracks_[n].q1)));
    }
  } else if (t.depth == 1) {
    base = t.q1;
  } else if (!(t.err_lin < t.err_hold)) {
    base = t.q1;
  } else {
    base = t.lin;
  }
  base_q_[b] = base;
  // Face points share the head's frame: the mean innovation (in that frame) of
  // the face points already coded in this unit is applied to this one.
  if (!is_face(b)) return base;
  has_common_[b] = face_n_ > 0;
  if (face_n_ == 0) return base;
  common_q_[b] = normalize_pos(mul(normalize_pos(face_dq_), base));
  return t.cq_off < t.cq_on ? base : common_q_[b];
}

V3 Model::predict_position(std::size_t b, bool key) {
  const Track& t = tracks_[b];
  V3 base;
  if (key || t.depth == 0)
    base = rest_p_[b];
  else if (t.depth == 1)
    base = t.p1;
  else if (!(t.perr_lin < t.perr_hold))
    base = t.p1;
  else
    base = t.p1 + (t.p1 - t.p2);
  base_p_[b] = base;
  if (!is_face(b) || face_n_ == 0) return base;
  const float inv = 1.0f / static_cast<float>(face_n_);
  return base + V3{face_dp_.x * inv, face_dp_.y * inv, face_dp_.z * inv};
}

bool Model::reconstruct_rotation(std::size_t b, bool key, Q pred, const std::int32_t code[3], Q& out) const {
  if ((code[0] | code[1] | code[2]) == 0) {  // §5.2: a zero residual is the prediction itself
    out = pred;
    return true;
  }
  const auto& step = steps_.rotation(b, key);
  // Modified Rodrigues parameters s = axis * tan(angle / 4), one code = step / 4:
  // q = ((1 - |s|^2), 2 s) / (1 + |s|^2), well conditioned up to a half turn.
  const V3 s{static_cast<float>(code[0]) * (step[0] * 0.25f), static_cast<float>(code[1]) * (step[1] * 0.25f),
             static_cast<float>(code[2]) * (step[2] * 0.25f)};
  const float n2 = norm2(s);
  if (!(n2 <= 1.0f)) return false;
  const float k = 1.0f / (1.0f + n2);
  out = normalize_pos(mul(pred, Q{(1.0f - n2) * k, 2.0f * s.x * k, 2.0f * s.y * k, 2.0f * s.z * k}));
  return true;
}

V3 Model::reconstruct_position(std::size_t b, V3 pred, const std::int32_t code[3]) const {
  const float step = steps_.position(b);
  return pred + V3{static_cast<float>(code[0]) * step, static_cast<float>(code[1]) * step,
                   static_cast<float>(code[2]) * step};
}

void Model::commit(std::size_t b, Q q, V3 p) {
  Track& t = tracks_[b];
  if (is_face(b)) {
    face_dp_ = face_dp_ + (p - base_p_[b]);
    const Q d = normalize_pos(mul(q, conj(base_q_[b])));
    face_dq_ = Q{face_dq_.w + d.w, face_dq_.x + d.x, face_dq_.y + d.y, face_dq_.z + d.z};
    ++face_n_;
    if (has_common_[b]) {
      t.cq_on = t.cq_on * 0.75f + qdistance(common_q_[b], q);
      t.cq_off = t.cq_off * 0.75f + qdistance(base_q_[b], q);
    }
  }
  if (t.depth >= 2) {
    t.err_hold = t.err_hold * 0.75f + qdistance(t.q1, q);
    t.err_lin = t.err_lin * 0.75f + qdistance(t.lin, q);
    if (has_position(b)) {
      const V3 plin = t.p1 + (t.p1 - t.p2);
      t.perr_hold = t.perr_hold * 0.75f + norm2(p - t.p1);
      t.perr_lin = t.perr_lin * 0.75f + norm2(p - plin);
    }
  }
  t.q2 = t.q1;
  t.q1 = q;
  t.p2 = t.p1;
  t.p1 = p;
  if (t.depth < 2) ++t.depth;
  if (t.depth == 2) {  // §6.2: a bone that did not turn extrapolates to where it is
    const bool still = t.q1.w == t.q2.w && t.q1.x == t.q2.x && t.q1.y == t.q2.y && t.q1.z == t.q2.z;
    t.lin = still ? t.q1 : normalize_pos(mul(t.q1, mul(conj(t.q2), t.q1)));
  }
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
