// SPDX-License-Identifier: MIT
#pragma once
// The state that encoder and decoder of codec v4 share (docs/format/v4.md §5-6):
// quantiser steps derived from the header, adaptive contexts, and per bone the
// last reconstructions with the backward-adaptive choice of predictor.
// The encoder runs the same Model as the decoder, so it predicts from exactly
// what the decoder will reconstruct.
#include <array>
#include <cstdint>
#include <span>
#include <type_traits>

#include "quat.hpp"
#include "range_coder.hpp"
#include "signts/codec/skeleton.hpp"
#include "signts/codec/stream.hpp"
#include "signts/codec/v4_params.hpp"

namespace signts::codec::v4 {

inline constexpr std::size_t kComps = 6;      // 0..2 rotation (x, y, z), 3..5 position (face, root)
inline constexpr unsigned kMaxExponent = 24;  // |code| < 2^24
inline constexpr unsigned kSeqBits = 6;
inline constexpr std::size_t kBoneExpBins = 4;  // exponent bins with per-bone contexts
inline constexpr float kShellMm = 30.0f;        // the shell distance of docs/format/v4.md §5
/// Context indices (docs/format/v4.md §4.3): class(b) < 7, inter(b) < 16 + 7.
inline constexpr std::size_t kCtxIndices = 23;

inline constexpr bool is_face(std::size_t bone) {
  return bone >= kBodyBones && bone < kBodyBones + kFaceBones;
}
/// The root bone (bone 0), whose position the stream carries since revision 3.
inline constexpr std::size_t kRootBone = 0;
/// Bones whose position the stream carries (components 3..5): face points and the root.
inline constexpr bool has_position(std::size_t bone) { return bone == kRootBone || is_face(bone); }
/// The largest reconstructed position component a decoder accepts (docs/format/v4.md
/// §9): a face point 10 m from the head, the root 1 km from the origin. The
/// encoder aims no further, so that every stream it writes decodes.
inline constexpr float kMaxFacePositionMm = 10000.0f;
inline constexpr float kMaxRootPositionMm = 1.0e6f;
inline constexpr float max_position_mm(std::size_t bone) {
  return bone == kRootBone ? kMaxRootPositionMm : kMaxFacePositionMm;
}

namespace detail {
constexpr std::size_t bone_class_of(std::size_t bone) {
  if (bone < kBodyBones) return 0;
  if (is_face(bone)) return 1;
  const std::size_t i = (bone - kBodyBones - kFaceBones) % kHandBones;
  return i == 0 ? 2 : 3 + (i - 1) % 4;
}
// docs/format/v4.md §4.3: inter-frame contexts are shared by the mirrored
// body bones, by all face points and by the same segment of every finger.
constexpr std::size_t inter_index_of(std::size_t bone) {
  if (bone >= kBodyBones) return kBodyBones + bone_class_of(bone);
  if (bone >= 9 && bone <= 11) return bone - 3;  // right clavicle, upper arm, forearm: as the left
  if (bone >= 14) return bone - 2;               // right thigh, shin: as the left
  return bone;
}
struct IndexTables {
  std::array<std::uint8_t, kBoneCount> cls{}, inter{};
};
constexpr IndexTables make_index_tables() {
  IndexTables t;
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    t.cls[b] = static_cast<std::uint8_t>(bone_class_of(b));
    t.inter[b] = static_cast<std::uint8_t>(inter_index_of(b));
  }
  return t;
}
inline constexpr IndexTables kIndex = make_index_tables();
constexpr bool indices_fit() {
  for (std::size_t b = 0; b < kBoneCount; ++b)
    if (kIndex.cls[b] >= kCtxIndices || kIndex.inter[b] >= kCtxIndices) return false;
  return true;
}
static_assert(indices_fit(), "v4 context index out of range");
}  // namespace detail

/// Key-frame context class of a bone (docs/format/v4.md §4.3): 0 body, 1 face,
/// 2 wrist, 3..6 finger segment 1..4.
inline std::size_t bone_class(std::size_t bone) { return detail::kIndex.cls[bone]; }
/// The bone whose reconstruction predicts `bone` in a key frame (the same
/// segment of the previous finger), or -1 for the rest pose.
int intra_neighbour(std::size_t bone);
/// Context index of a bone in inter frames (docs/format/v4.md §4.3).
inline std::size_t inter_index(std::size_t bone) { return detail::kIndex.inter[bone]; }

/// Groups whose bones an access unit codes (docs/format/v4.md §3.2): the valid
/// groups and the body whenever a face or a hand is valid, since their place in
/// object space hangs on it. Bit (1 << group), as the valid flags.
std::uint8_t coded_groups(std::uint8_t valid);

/// Quantiser steps (docs/format/v4.md §5): rotation code unit per bone and
/// axis (radians of rotation per code), and the face-position step (mm).
struct Steps {
  std::array<std::array<float, 3>, kBoneCount> rot{};
  std::array<std::array<float, 3>, kBoneCount> key_rot{};  // key frames: the finest of the three
  float pos = 1;                                           // face points (mm)
  float root_pos = 1;                                      // the root bone (mm), docs/format/v4.md §5.3
  float position(std::size_t b) const { return b == kRootBone ? root_pos : pos; }
  const std::array<float, 3>& rotation(std::size_t b, bool key) const { return key ? key_rot[b] : rot[b]; }
  static Steps derive(const StreamHeader& h, const V4Parameters& p);
};

struct Contexts {
  std::array<std::array<BitModel, 2>, kGroupCount> valid;
  BitModel group_moves[2][kGroupCount][2];    // [set][group][previous flag]
  BitModel bone_moves[2][kCtxIndices][2][2];  // [set][bone or class][previous flag][parent moves]
  // [set][bone or class][component][state]; set 0 = inter, 1 = key frame.
  // [set][bone or class][component][...]; set 0 = inter, 1 = key frame. The
  // component's last code: state 0 zero, 1/2 +/-1, 3/4 larger (+/-).
  // zero: [..][zero, |1|, larger][a component of this bone coded before is non-zero]
  BitModel zero[2][kCtxIndices][kComps][3][2];
  BitModel sign[2][kCtxIndices][kComps][3];                    // [..][last sign: none, +, -]
  BitModel exp_bone[2][kCtxIndices][kComps][2][kBoneExpBins];  // [..][last |code| > 1][bin]
  BitModel mant[2][kComps][kMaxExponent];                      // most significant mantissa bit
  BitModel exp_comp[2][kComps][kMaxExponent];
  /// The initial state (docs/format/v4.md §4.4): every context at p0 = 1/2 with
  /// no observation (revision 3), or, with `trained` (revision 4), the built-in
  /// table of initial probabilities (v4_context_init.inc) where it has an entry.
  void reset(bool trained);
  /// Every context in declaration order, row-major: the index of §4.4's table.
  BitModel* all() { return reinterpret_cast<BitModel*>(this); }
  const BitModel* all() const { return reinterpret_cast<const BitModel*>(this); }
};
/// Contexts in a Contexts (docs/format/v4.md §4.4): 5 476.
inline constexpr std::size_t kContextCount = sizeof(Contexts) / sizeof(BitModel);
static_assert(sizeof(Contexts) == 5476 * sizeof(BitModel), "v4 contexts are a packed array of BitModel");
static_assert(std::is_standard_layout_v<Contexts>);
/// Revision 4 (§6.2): a finger segment uses its neighbour's innovation while
/// that prediction's decayed error is under this share of its own's.
inline constexpr float kNeighbourMargin = 0.6f;
/// The count a trained initial state starts with (revision 4): its probability
/// weighs as 8 observations, so a context still learns within a few frames.
inline constexpr std::uint8_t kTrainedCount = 8;
/// The built-in initial probabilities of revision 4: (context index, p0) pairs,
/// ascending; contexts not listed start untrained.
struct TrainedContext {
  std::uint16_t index;
  std::uint16_t p0;
};
std::span<const TrainedContext> trained_contexts();

/// For the training tool only: models made while it is set start every context
/// untrained, whatever their revision (the table is measured from that start).
void set_untrained_start(bool untrained);
/// For the training tool (codec/tools/v4_train_contexts.cpp) only: called with
/// the contexts a model reached, before each key frame's reset and when the
/// model is destroyed, if it coded a unit since its last reset. Not thread-safe:
/// set it before any model exists.
using ContextObserver = void (*)(const Contexts&);
void set_context_observer(ContextObserver observer);

/// What is remembered per bone between frames.
struct Track {
  Q q1, q2;   // last two reconstructed local rotations
  Q lin;      // constant-velocity extrapolation of q2, q1 (valid when depth == 2)
  V3 p1, p2;  // last two reconstructed positions (face points, root)
  float err_hold = 0, err_lin = 0, perr_hold = 0, perr_lin = 0;
  std::uint8_t depth = 0;                         // reconstructions since the last key frame or gap (0..2)
  std::array<std::uint8_t, kComps> prev_state{};  // 0 zero, 1 +1, 2 -1, 3 > 1, 4 < -1
  std::uint8_t prev_moves = 1;                    // bone_moves of the last coded frame
  // Face points: decayed errors of the rotation prediction with and without
  // the face's common innovation, for the backward-adaptive choice (§6.2).
  float cq_on = 0, cq_off = 0;
  // Finger segments with a neighbour (revision 4): the same with and without
  // the neighbouring finger's innovation (§6.2).
  float nq_on = 0, nq_off = 0;
  // Finger segments (revision 4): the last two reconstructed twist coordinates
  // and the decayed errors of holding and extrapolating them (§6.2).
  float tw1 = 0, tw2 = 0, terr_hold = 0, terr_lin = 0;
};

/// A bone's rotation q against its rest rotation r, split as D = conj(r) ⊗ q =
/// swing ⊗ T with T about the bone's y axis (§5.2, §6.2): only D's w and y
/// components are needed, and T is (dw, 0, dy, 0) scaled to unit length.
/// n = dw^2 + dy^2 is cos^2 of half the swing angle.
struct TwistAxis {
  float dw, dy, n;
};
inline TwistAxis twist_axis(const Q& r, const Q& q) {
  const float dw = r.w * q.w + r.x * q.x + r.y * q.y + r.z * q.z;
  const float dy = r.w * q.y + r.x * q.z - r.y * q.w - r.z * q.x;
  return {dw, dy, dw * dw + dy * dy};
}
/// The modified Rodrigues parameter of T (tan of a quarter of its angle, in
/// [-1, 1]); 0 without a twist part (a half-turn swing).
inline float twist_mrp(const TwistAxis& a) {
  if (!(a.n > 1e-12f)) return 0.0f;
  return (a.dw < 0 ? -a.dy : a.dy) / (std::sqrt(a.n) + std::fabs(a.dw));
}
/// q with its twist T replaced by the twist of modified Rodrigues parameter t:
/// normalize_pos(q ⊗ conj(T) ⊗ twist(t)), both factors about y. T need not be
/// unit length here: the normalisation takes its scale and sign.
inline Q retwist(const Q& q, const TwistAxis& a, float t) {
  const float t2 = t * t;
  const float k = 1.0f / (1.0f + t2);
  const float yw = (1.0f - t2) * k, yy = 2.0f * t * k;  // twist(t)
  float cw = yw, cy = yy;                               // conj(T) ⊗ twist(t)
  if (a.n > 1e-12f) {
    cw = a.dw * yw + a.dy * yy;
    cy = a.dw * yy - a.dy * yw;
  }
  return normalize_pos(Q{q.w * cw - q.y * cy, q.x * cw - q.z * cy, q.w * cy + q.y * cw, q.x * cy + q.z * cw});
}
/// Revision 4: a finger segment's twist is coded on its own while the swing of
/// its prediction from rest is at most 120 degrees (cos^2 of half of it >= 1/4).
inline constexpr float kSwingLimit = 0.25f;

class Model {
 public:
  Model(const StreamHeader& h, const V4Parameters& p);
  ~Model();
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;
  /// Key frame: contexts re-seeded, history cleared, every bone at its rest value.
  void reset_key();
  const Steps& steps() const { return steps_; }
  Contexts& contexts() { return ctx_; }
  Track& track(std::size_t b) { return tracks_[b]; }
  const Track& track(std::size_t b) const { return tracks_[b]; }
  std::uint8_t prev_valid() const { return prev_valid_; }
  void set_prev_valid(std::uint8_t v) { prev_valid_ = v; }
  std::uint8_t& prev_group_moves(std::size_t g) { return prev_group_moves_[g]; }

  /// Start of an access unit: the face's common innovation is cleared (§6.2).
  void begin_frame() {
    coded_ = true;
    have_innov_.fill(false);
    face_dp_ = V3{};
    face_dq_ = Q{0, 0, 0, 0};
    face_n_ = 0;
  }
  Q predict_rotation(std::size_t b, bool key);
  V3 predict_position(std::size_t b, bool key);
  /// pred (x) the rotation of modified Rodrigues parameters code * step / 4, normalised;
  /// false beyond a half turn.
  bool reconstruct_rotation(std::size_t b, bool key, Q pred, const std::int32_t code[3], Q& out) const;
  /// Revision 4 (§6.2): whether bone b's rotation in this unit is coded as a
  /// swing and a twist against rest (set by predict_rotation), and the twist
  /// coordinate it predicts.
  bool twist_coded(std::size_t b) const { return twist_now_[b]; }
  float predicted_twist(std::size_t b) const { return pred_tw_[b]; }
  const Q& rest(std::size_t b) const { return rest_q_[b]; }
  V3 reconstruct_position(std::size_t b, V3 pred, const std::int32_t code[3]) const;
  /// Records a bone's new reconstruction (rotation, and position for face points and the root).
  void commit(std::size_t b, const Q& q, const V3& p);
  /// A group that was not coded in a frame: its bones restart their prediction.
  void interrupt(std::size_t b) {
    if (tracks_[b].depth > 1) tracks_[b].depth = 1;
  }

 private:
  Steps steps_;
  Contexts ctx_;
  Contexts ctx_init_;
  std::array<Track, kBoneCount> tracks_{};
  std::array<Q, kBoneCount> rest_q_{};
  std::array<V3, kBoneCount> rest_p_{};
  std::uint8_t prev_valid_ = kAllGroupsValid;
  std::array<std::uint8_t, kGroupCount> prev_group_moves_{1, 1, 1, 1};
  // Face points coded so far in this unit: the sums of their innovations
  // (reconstruction against the per-point prediction) and their count.
  std::array<Q, kBoneCount> base_q_{};
  std::array<V3, kBoneCount> base_p_{};
  std::array<Q, kBoneCount> common_q_{};  // base with the common innovation (face points)
  std::array<bool, kBoneCount> has_common_{};
  // Revision 4, finger segments (§6.2): whether the neighbouring finger's
  // innovation is used (per the revision), each bone's innovation in this
  // unit (against its base prediction), and the prediction with the
  // neighbour's innovation applied.
  bool neighbour_innovation_ = false;
  std::array<int, kBoneCount> neighbour_{};
  std::array<bool, kBoneCount> innov_source_{};  // some bone's neighbour: its innovation is kept
  std::array<Q, kBoneCount> innov_{};
  std::array<bool, kBoneCount> have_innov_{};
  std::array<Q, kBoneCount> nb_q_{};
  std::array<bool, kBoneCount> has_nb_{};
  // Revision 4, finger segments (§6.2): the twist coded on its own.
  std::array<bool, kBoneCount> finger_twist_{};  // the bone is a finger segment (per the revision)
  std::array<bool, kBoneCount> twist_now_{};     // and its prediction in this unit is within the swing limit
  std::array<float, kBoneCount> pred_tw_{};
  mutable std::array<float, kBoneCount> last_tw_{};  // the twist of the last reconstruction (§6.2)
  /// pred with its twist against rest replaced by the predicted twist (§6.2).
  Q with_predicted_twist(std::size_t b, bool key, Q pred);
  V3 face_dp_{};
  Q face_dq_{0, 0, 0, 0};
  std::uint32_t face_n_ = 0;
  bool coded_ = false;  // a unit began since the last reset (for the context observer)
};

// The per-bone prediction, reconstruction and state update, inline: the
// decoder and the encoder call them for every bone of every frame.
inline Q Model::with_predicted_twist(std::size_t b, bool key, Q pred) {
  const Track& t = tracks_[b];
  const TwistAxis a = twist_axis(rest_q_[b], pred);
  twist_now_[b] = a.n >= kSwingLimit;
  if (!twist_now_[b]) return pred;
  if (key || t.depth == 0) {  // the intra prediction's own twist
    pred_tw_[b] = twist_mrp(a);
    return pred;
  }
  const bool hold = t.depth == 1 || !(t.terr_lin < t.terr_hold);
  pred_tw_[b] = hold ? t.tw1 : t.tw1 + (t.tw1 - t.tw2);
  // Held rotation and held twist: q1 has that twist already (§6.2).
  if (hold && pred.w == t.q1.w && pred.x == t.q1.x && pred.y == t.q1.y && pred.z == t.q1.z) return pred;
  return retwist(pred, a, pred_tw_[b]);
}

inline Q Model::predict_rotation(std::size_t b, bool key) {
  const Track& t = tracks_[b];
  twist_now_[b] = false;
  const bool twist = finger_twist_[b];
  Q base;
  if (key || t.depth == 0) {
    const int nb = neighbour_[b];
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
  // Revision 4: the middle, ring and little finger's segments also try the
  // innovation the same segment of the previous finger had in this unit
  // (fingers tend to bend together), chosen backward-adaptively.
  has_nb_[b] = false;
  if (neighbour_innovation_ && !key && t.depth > 0) {
    const int nb = neighbour_[b];
    if (nb >= 0 && have_innov_[static_cast<std::size_t>(nb)]) {
      has_nb_[b] = true;
      nb_q_[b] = normalize_pos(mul(base, innov_[static_cast<std::size_t>(nb)]));
      // Only when clearly better: a neighbour whose jitter is its own must not
      // be taken on a lucky streak (the 0.6 costs 0.2 % on the 32 real clips
      // and saves 3 % where fingers jitter independently; V4Codec tests).
      const Q r = t.nq_on < t.nq_off * kNeighbourMargin ? nb_q_[b] : base;
      return twist ? with_predicted_twist(b, key, r) : r;
    }
  }
  if (twist) return with_predicted_twist(b, key, base);
  // Face points share the head's frame: the mean innovation (in that frame) of
  // the face points already coded in this unit is applied to this one.
  if (!is_face(b)) return base;
  has_common_[b] = face_n_ > 0;
  if (face_n_ == 0) return base;
  common_q_[b] = normalize_pos(mul(normalize_pos(face_dq_), base));
  return t.cq_off < t.cq_on ? base : common_q_[b];
}

inline V3 Model::predict_position(std::size_t b, bool key) {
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

inline bool Model::reconstruct_rotation(std::size_t b, bool key, Q pred, const std::int32_t code[3],
                                        Q& out) const {
  if ((code[0] | code[1] | code[2]) == 0) {  // §5.2: a zero residual is the prediction itself
    out = pred;
    last_tw_[b] = pred_tw_[b];
    return true;
  }
  const auto& step = steps_.rotation(b, key);
  if (twist_now_[b]) {  // §6.2, revision 4: a swing about x and z, then the twist against rest
    const V3 sv{static_cast<float>(code[0]) * (step[0] * 0.25f), 0.0f,
                static_cast<float>(code[2]) * (step[2] * 0.25f)};
    const float n2 = norm2(sv);
    const float tw = pred_tw_[b] + static_cast<float>(code[1]) * (step[1] * 0.25f);
    if (!(n2 <= 1.0f) || !(tw * tw <= 1.0f)) return false;
    const float k = 1.0f / (1.0f + n2);
    const Q qs = mul(pred, Q{(1.0f - n2) * k, 2.0f * sv.x * k, 0.0f, 2.0f * sv.z * k});
    out = retwist(qs, twist_axis(rest_q_[b], qs), tw);
    last_tw_[b] = tw;
    return true;
  }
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

inline V3 Model::reconstruct_position(std::size_t b, V3 pred, const std::int32_t code[3]) const {
  const float step = steps_.position(b);
  return pred + V3{static_cast<float>(code[0]) * step, static_cast<float>(code[1]) * step,
                   static_cast<float>(code[2]) * step};
}

inline void Model::commit(std::size_t b, const Q& q, const V3& p) {
  Track& t = tracks_[b];
  if (finger_twist_[b]) {  // §6.2, revision 4: the twist history of every finger segment
    // The coded twist, or (not coded this unit) the reconstruction's own.
    const float tw = twist_now_[b] ? last_tw_[b] : twist_mrp(twist_axis(rest_q_[b], q));
    if (t.depth >= 2) {
      const float lin = t.tw1 + (t.tw1 - t.tw2);
      t.terr_hold = t.terr_hold * 0.75f + (tw - t.tw1) * (tw - t.tw1);
      t.terr_lin = t.terr_lin * 0.75f + (tw - lin) * (tw - lin);
    }
    t.tw2 = t.tw1;
    t.tw1 = tw;
  }
  if (innov_source_[b]) {
    innov_[b] = normalize_pos(mul(conj(base_q_[b]), q));
    have_innov_[b] = true;
  }
  if (has_nb_[b]) {
    t.nq_on = t.nq_on * 0.75f + qdistance(nb_q_[b], q);
    t.nq_off = t.nq_off * 0.75f + qdistance(base_q_[b], q);
  }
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

/// A bone coded as still (bone_moves or group_moves 0): its component states become 0.
inline void mark_still(Track& t) {
  t.prev_moves = 0;
  t.prev_state.fill(0);
}

/// v4_residual() (docs/format/v4.md §3.3): the writer (v4_model.cpp), and the
/// reader below (inline: the decoder's hot path).
void write_residual(RangeEncoder& rc, Contexts& c, bool key, std::size_t bone, std::size_t comp,
                    std::uint8_t& state, std::int32_t code, unsigned before);

namespace detail {
inline BitModel& exp_ctx(Contexts& c, unsigned set, std::size_t idx, std::size_t comp, unsigned mag,
                         unsigned bin) {
  return bin < kBoneExpBins ? c.exp_bone[set][idx][comp][mag][bin] : c.exp_comp[set][comp][bin];
}
inline constexpr std::uint8_t kZeroCtx[5] = {0, 1, 1, 2, 2};
inline constexpr std::uint8_t kSignCtx[5] = {0, 1, 2, 1, 2};
}  // namespace detail

/// Returns false when the exponent reaches kMaxExponent (not a valid code).
inline bool read_residual(RangeDecoder& rc, Contexts& c, bool key, std::size_t bone, std::size_t comp,
                          std::uint8_t& state, std::int32_t& code, unsigned before) {
  const unsigned set = key ? 1 : 0;
  const std::size_t idx = key ? bone_class(bone) : inter_index(bone);
  if (rc.decode(c.zero[set][idx][comp][detail::kZeroCtx[state]][before]) == 0) {
    code = 0;
    state = 0;
    return true;
  }
  const bool neg = rc.decode(c.sign[set][bone_class(bone)][comp][detail::kSignCtx[state]]) != 0;
  const unsigned mag = state >= 3 ? 1 : 0;
  unsigned e = 0;
  while (rc.decode(detail::exp_ctx(c, set, idx, comp, mag, e)) != 0)
    if (++e >= kMaxExponent) return false;
  std::uint32_t m = 1;
  if (e > 0) {
    m = (2u + rc.decode(c.mant[set][comp][e])) << (e - 1);
    m += rc.decode_bypass(e - 1);
  }
  code = neg ? -static_cast<std::int32_t>(m) : static_cast<std::int32_t>(m);
  state = static_cast<std::uint8_t>((neg ? 2 : 1) + (m > 1 ? 2 : 0));
  return true;
}

}  // namespace signts::codec::v4
