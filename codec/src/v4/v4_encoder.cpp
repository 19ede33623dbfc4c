// SPDX-License-Identifier: MIT
// Codec v4 encoder (docs/format/v4.md §8, informative): closed-loop and
// error-bounded. Bones are coded parents first. For each bone the encoder
// knows the decoder's reconstruction of the parent, so it aims the bone from
// the *reconstructed* joint at the original's control points (end point,
// children's joints, shell vertices): errors do not add up down the arm. It
// then picks, among the codes near the rounded residual, the cheapest whose
// object-space errors stay within the tolerance (zero first: a bone that stays
// within tolerance of its prediction costs a fraction of a bit).
#include <algorithm>
#include <cmath>

#include "signts/codec/rotation.hpp"
#include "signts/core/assert.hpp"
#include "v4_codec.hpp"
#include "v4_model.hpp"

namespace signts::codec::v4 {
namespace {

// Error budgets as fractions of the tolerance T (encoder choices, not syntax).
inline constexpr float kJointBudget = 0.6f;  // end points and children's joints
inline constexpr float kShellBudget = 0.9f;  // shell vertices (joint error included)
// The head's shell: the face points hang on it, and their 30 mm shell vertices
// turn with it. With the head at 0.9 T, a face point would spend rotation codes
// to undo the head's twist (its position codes undo the rest); at 0.6 T the
// head pays a little more, once, and the 20 face points mostly nothing
// (session 10: -1.1 % over the 32 real clips, -2 to -4.5 % on most clips with
// a face; docs/codecs.md).
inline constexpr float kFaceParentShellBudget = 0.6f;
inline constexpr float kFaceBudget = 0.6f;  // face points
// The root's position error moves every point of the body: it takes a small
// share of T, and the bones below aim from the reconstructed root (§8).
inline constexpr float kRootBudget = 0.15f;
/// Rounds of the local search when the rounded residual fails its check (§8).
inline constexpr int kSearchRounds = 8;
/// The squared error ratio over which the search goes on past the six face
/// neighbours: 20 % over the budget.
inline constexpr float kFarScore = 1.2f * 1.2f;
inline constexpr float kShellWeight = 0.3f;  // weight of shell vertices when aiming

struct ControlPoint {
  V3 v;        // in the bone's frame
  float inv2;  // 1 / allowed error^2
  float w;     // weight when aiming
};

struct BoneControl {
  std::array<ControlPoint, 8> pts{};
  std::array<int, 8> child{};  // the child whose joint a point is, or -1 (end point, shell)
  std::size_t n = 0;
};

V3 to_v3(const glm::vec3& v) { return {v.x, v.y, v.z}; }

std::int32_t round_code(float t) {
  const float c = std::clamp(t, -16000000.0f, 16000000.0f);
  return static_cast<std::int32_t>(std::lround(c));
}

class V4Encoder final : public Encoder {
 public:
  V4Encoder(StreamHeader h, const V4Parameters& p) : Encoder(std::move(h)), params_(p), model_(header_, p) {
    tol_ = static_cast<float>(p.max_error_um) / 1000.0f;
    const Skeleton& skel = Skeleton::standard();
    for (std::size_t b = 0; b < kBoneCount; ++b) {
      BoneControl& c = control_[b];
      const float joint2 = 1.0f / ((kJointBudget * tol_) * (kJointBudget * tol_));
      c.child.fill(-1);
      c.pts[c.n++] = {{0, header_.lengths[b], 0}, joint2, 1.0f};
      bool face_parent = false;
      for (std::size_t k = b + 1; k < kBoneCount; ++k) {
        if (skel.bones[k].parent != static_cast<int>(b)) continue;
        if (is_face(k)) {  // coded on its own: not a control point, but it makes b the head
          face_parent = true;
          continue;
        }
        const V3 o = to_v3(header_.positions[k]);
        if (norm2(o) > 1e-6f && c.n < c.pts.size()) {
          c.child[c.n] = static_cast<int>(k);
          c.pts[c.n++] = {o, joint2, 1.0f};
        }
      }
      const float shell = (face_parent ? kFaceParentShellBudget : kShellBudget) * tol_;
      const float shell2 = 1.0f / (shell * shell);
      for (V3 s : {V3{kShellMm, 0, 0}, V3{0, kShellMm, 0}, V3{0, 0, kShellMm}})
        if (c.n < c.pts.size()) c.pts[c.n++] = {s, shell2, kShellWeight};
      parent_[b] = skel.bones[b].parent;
    }
    for (std::size_t b = kBoneCount; b-- > 0;) {  // the groups in each bone's subtree
      subtree_groups_[b] =
          static_cast<std::uint8_t>(subtree_groups_[b] | (1u << static_cast<unsigned>(skel.bones[b].group)));
      if (parent_[b] >= 0) subtree_groups_[static_cast<std::size_t>(parent_[b])] |= subtree_groups_[b];
    }
  }
  void encode(const Frame& frame, std::vector<AccessUnit>& out) override;

 private:
  void original_globals(const Frame& f);
  void code_bone(bool key, std::size_t b);
  V3 code_position(bool key, std::size_t b, Q rgp, V3 rpp);
  using Code = std::array<std::int32_t, 3>;
  // The far search of code_bone() (docs/format/v4.md §8), out of line: it is rare.
  [[gnu::cold, gnu::noinline]] Code search_far(std::size_t b, bool key, Q pred, Q rgp, V3 joint, Code code,
                                               float best) const;
  void write_bones(RangeEncoder& rc, bool key, std::uint8_t coded);
  Q aim(std::size_t b, V3 joint) const;
  // Inlined into code_bone(), its hot caller (with a second caller, search_far(), GCC
  // stopped inlining it: 8 % more encode time).
  [[gnu::always_inline]] inline float max_error(std::size_t b, Q rg, V3 joint) const;
  // max_error() of the rotation that codes `k` give from `pred` (1e30 for none).
  [[gnu::always_inline]] inline float code_error(std::size_t b, bool key, Q pred, Q rgp, V3 joint,
                                                 const std::int32_t* k) const {
    Q c;
    if (!model_.reconstruct_rotation(b, key, pred, k, c)) return 1e30f;
    return max_error(b, mul(rgp, c), joint);
  }

  V4Parameters params_;
  Model model_;
  float tol_ = 1;
  std::array<BoneControl, kBoneCount> control_{};
  std::array<int, kBoneCount> parent_{};
  std::array<std::uint8_t, kBoneCount> subtree_groups_{};
  std::array<std::uint8_t, kBoneCount> active_{};  // this frame's control points that count (bit i: pts[i])
  void choose_active(std::uint8_t valid);
  std::array<V3, 8> want_{};         // the current bone's control points in the original
  std::array<Q, kBoneCount> og_{};   // original global rotations
  std::array<V3, kBoneCount> op_{};  // original global joint positions
  std::array<Q, kBoneCount> rg_{};   // reconstructed global rotations
  std::array<V3, kBoneCount> rp_{};  // reconstructed global joint positions
  std::array<std::array<std::int32_t, kComps>, kBoneCount> codes_{};  // this frame's residual codes
  std::uint64_t frame_index_ = 0;
};

void V4Encoder::original_globals(const Frame& f) {
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    const Bone& bone = f.bones[b];
    const glm::quat g = quat_from_matrix(glm::mat3(bone.x_axis, bone.y_axis, bone.z_axis));
    const Q q = normalize_pos(Q{g.w, g.x, g.y, g.z});
    // v4 carries positions for face points and the root (revision 3); every
    // other bone sits where the header puts it. Aiming at the frame's own joint
    // offsets would make rotations chase offsets the stream cannot carry, so
    // the target is the posture as carried.
    const V3 pos = has_position(b) ? to_v3(bone.position) : to_v3(header_.positions[b]);
    const int p = parent_[b];
    if (p < 0) {
      og_[b] = q;
      op_[b] = pos;
    } else {
      const auto pi = static_cast<std::size_t>(p);
      og_[b] = normalize_pos(mul(og_[pi], q));
      op_[b] = op_[pi] + rotate(og_[pi], pos);
    }
  }
}

// The global rotation that best places the bone's control points, seen from
// the reconstructed joint: a small rotation delta applied to the original,
// from the normal equations sum w ([u]x^T [u]x) delta = sum w (e x u).
Q V4Encoder::aim(std::size_t b, V3 joint) const {
  const V3 e = joint - op_[b];
  if (norm2(e) < 1e-8f) return og_[b];
  float a[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  V3 rhs{};
  const BoneControl& c = control_[b];
  for (std::size_t i = 0; i < c.n; ++i) {
    if (((active_[b] >> i) & 1u) == 0) continue;
    const V3 u = rotate(og_[b], c.pts[i].v);
    const float w = c.pts[i].w, uu = norm2(u);
    const float uv[3] = {u.x, u.y, u.z};
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) a[r][k] += w * ((r == k ? uu : 0.0f) - uv[r] * uv[k]);
    rhs = rhs + w * cross(e, u);
  }
  const float det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                    a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                    a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  if (!(std::fabs(det) > 1e-12f)) return og_[b];
  auto solve = [&](int col) {  // Cramer's rule
    float m[3][3];
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) m[r][k] = a[r][k];
    const float v[3] = {rhs.x, rhs.y, rhs.z};
    for (int r = 0; r < 3; ++r) m[r][col] = v[r];
    return (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
            m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
            m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])) /
           det;
  };
  const V3 d{solve(0), solve(1), solve(2)};
  return normalize_pos(mul(Q{1.0f, 0.5f * d.x, 0.5f * d.y, 0.5f * d.z}, og_[b]));
}

// The largest control-point error of a candidate, relative to its budget (<= 1 passes).
float V4Encoder::max_error(std::size_t b, Q rg, V3 joint) const {
  const BoneControl& c = control_[b];
  float worst = 0;
  for (std::size_t i = 0; i < c.n; ++i) {
    if (((active_[b] >> i) & 1u) == 0) continue;
    const V3 got = joint + rotate(rg, c.pts[i].v);
    worst = std::max(worst, norm2(got - want_[i]) * c.pts[i].inv2);
  }
  return worst;  // squared: compared with 1
}

V3 V4Encoder::code_position(bool key, std::size_t b, Q rgp, V3 rpp) {
  V3 target = rotate(conj(rgp), op_[b] - rpp);
  const V3 pred = model_.predict_position(b, key);
  const float step = model_.steps().position(b);
  // A point beyond what a decoder accepts (a root 1 km away, a face point 10 m
  // from the head: a wild input) is aimed at the limit, a rounding step
  // inside it, so that the stream still decodes; eval shows the error.
  const float limit = max_position_mm(b) - step;
  target = {std::clamp(target.x, -limit, limit), std::clamp(target.y, -limit, limit),
            std::clamp(target.z, -limit, limit)};
  const V3 d = target - pred;
  std::int32_t code[3] = {round_code(d.x / step), round_code(d.y / step), round_code(d.z / step)};
  const float budget = (b == kRootBone ? kRootBudget : kFaceBudget) * tol_;
  const float budget2 = budget * budget;
  for (int k = 0; k < 3; ++k) {  // toward the prediction while the point stays within budget
    if (code[k] == 0) continue;
    const std::int32_t keep = code[k];
    code[k] = 0;
    if (norm2(model_.reconstruct_position(b, pred, code) - target) > budget2) code[k] = keep;
  }
  for (std::size_t k = 0; k < 3; ++k) codes_[b][3 + k] = code[k];
  return model_.reconstruct_position(b, pred, code);
}

// All 26 neighbours of the best code so far, again and again (at most
// kSearchRounds times) while it is more than 20 % over budget: the cheapest
// that passes is taken and moved toward the prediction, else the nearest to
// passing is searched from (docs/format/v4.md §8).
V4Encoder::Code V4Encoder::search_far(std::size_t b, bool key, Q pred, Q rgp, V3 joint, Code code,
                                      float best) const {
  auto score = [&](const std::int32_t* k) { return code_error(b, key, pred, rgp, joint, k); };
  for (int round = 0; round < kSearchRounds && best > kFarScore; ++round) {
    std::int32_t next[3] = {code[0], code[1], code[2]};
    float next_e = best;
    std::int64_t pass_cost = -1;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const std::int32_t c[3] = {code[0] + dx, code[1] + dy, code[2] + dz};
          const float e = score(c);
          if (e <= 1.0f) {
            const std::int64_t cost = std::int64_t{std::abs(c[0])} + std::abs(c[1]) + std::abs(c[2]);
            if (pass_cost >= 0 && cost >= pass_cost) continue;
            pass_cost = cost;
          } else if (pass_cost >= 0 || e >= next_e) {
            continue;
          }
          next_e = e;
          next[0] = c[0], next[1] = c[1], next[2] = c[2];
        }
    if (next_e >= best) break;  // none nearer
    best = next_e;
    code = {next[0], next[1], next[2]};
    if (pass_cost < 0) continue;
    for (int k = 0; k < 3; ++k) {  // one step toward the prediction, while within budget
      if (code[k] == 0) continue;
      const std::int32_t keep = code[k];
      code[k] -= keep > 0 ? 1 : -1;
      if (score(code.data()) > 1.0f) code[k] = keep;
    }
    break;
  }
  return code;
}

void V4Encoder::code_bone(bool key, std::size_t b) {
  const int p = parent_[b];
  const Q rgp = p < 0 ? Q{} : rg_[static_cast<std::size_t>(p)];
  const V3 rpp = p < 0 ? V3{} : rp_[static_cast<std::size_t>(p)];
  V3 local = to_v3(header_.positions[b]);
  if (has_position(b)) local = code_position(key, b, rgp, rpp);
  const V3 joint = rpp + rotate(rgp, local);
  const Q pred = model_.predict_rotation(b, key);
  const auto& step = model_.steps().rotation(b, key);
  Q q;
  auto score = [&](const std::int32_t* k) { return code_error(b, key, pred, rgp, joint, k); };
  const BoneControl& ctl = control_[b];
  for (std::size_t i = 0; i < ctl.n; ++i) want_[i] = op_[b] + rotate(og_[b], ctl.pts[i].v);
  std::int32_t code[3] = {0, 0, 0};
  float best = 0;
  if (score(code) <= 1.0f) {
    // The prediction is within budget: nothing to aim or round.
  } else {
    // Face points have no children and their position is coded on its own:
    // aiming them would only make their rotation chase the position's rounding.
    const Q target = normalize_pos(mul(conj(rgp), is_face(b) ? og_[b] : aim(b, joint)));
    const Q r = normalize_pos(mul(conj(pred), target));
    if (model_.twist_coded(b)) {
      // Revision 4, finger segments: the swing that turns the predicted
      // direction onto the target's (the shortest arc from y to r's y axis),
      // and the target's twist against rest, each against its prediction.
      const V3 d = rotate(r, V3{0, 1, 0});
      const Q arc = normalize_pos(Q{1.0f + d.y, d.z, 0.0f, -d.x});
      const float mrp = 4.0f / (1.0f + arc.w);
      const float tw = twist_mrp(twist_axis(model_.rest(b), target));
      code[0] = round_code(mrp * arc.x / step[0]);
      code[1] = round_code((tw - model_.predicted_twist(b)) / (step[1] * 0.25f));
      code[2] = round_code(mrp * arc.z / step[2]);
    } else {
      const float mrp = 4.0f / (1.0f + r.w);  // modified Rodrigues parameters, in code units below
      code[0] = round_code(mrp * r.x / step[0]);
      code[1] = round_code(mrp * r.y / step[1]);
      code[2] = round_code(mrp * r.z / step[2]);
    }
    if ((best = score(code)) <= 1.0f) {
      for (int k = 0; k < 3; ++k) {  // one step toward the prediction, while within budget
        if (code[k] == 0) continue;
        const std::int32_t keep = code[k];
        code[k] -= keep > 0 ? 1 : -1;
        if (score(code) > 1.0f) code[k] = keep;
      }
    } else {  // rounding is not within budget (inherited error): try the neighbours
      std::int32_t best_code[3] = {code[0], code[1], code[2]};
      for (int k = 0; k < 3; ++k)
        for (int s = -1; s <= 1; s += 2) {
          std::int32_t c[3] = {code[0], code[1], code[2]};
          c[k] += s;
          const float e = score(c);
          if (e < best) {
            best = e;
            best_code[0] = c[0], best_code[1] = c[1], best_code[2] = c[2];
          }
        }
      code[0] = best_code[0], code[1] = best_code[1], code[2] = best_code[2];
      // Far over still: a residual so large that a coarse step no longer acts
      // about the bone's own axis alone (a limb swung by over 90 degrees in one
      // frame) leaves every face neighbour far from passing.
      if (best > kFarScore) {
        const Code far = search_far(b, key, pred, rgp, joint, {code[0], code[1], code[2]}, best);
        code[0] = far[0], code[1] = far[1], code[2] = far[2];
      }
    }
  }
  if (!model_.reconstruct_rotation(b, key, pred, code, q)) {
    // Every candidate is beyond a half turn (a coarse step far from the
    // prediction, e.g. a finger's twist near 180 degrees at a tolerance of many
    // mm): the prediction itself is always valid, and the next unit corrects.
    code[0] = code[1] = code[2] = 0;
    const bool ok = model_.reconstruct_rotation(b, key, pred, code, q);
    SIGNTS_ASSERT(ok, "v4 prediction is not a valid rotation");
  }
  for (std::size_t k = 0; k < 3; ++k) codes_[b][k] = code[k];
  model_.commit(b, q, local);
  rg_[b] = normalize_pos(mul(rgp, q));
  rp_[b] = joint;
}

// group_moves, then v4_bone() per coded bone (docs/format/v4.md §3.1-3.2), from
// the codes the closed loop chose for the whole frame.
void V4Encoder::write_bones(RangeEncoder& rc, bool key, std::uint8_t coded) {
  Contexts& c = model_.contexts();
  const unsigned set = key ? 1 : 0;
  const Skeleton& skel = Skeleton::standard();
  std::array<bool, kBoneCount> moves{};
  std::uint8_t group_moves = 0;
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    for (std::int32_t k : codes_[b]) moves[b] = moves[b] || k != 0;
    if (moves[b])
      group_moves =
          static_cast<std::uint8_t>(group_moves | (1u << static_cast<unsigned>(skel.bones[b].group)));
  }
  for (unsigned g = 0; g < kGroupCount; ++g) {
    if (((coded >> g) & 1u) == 0) continue;
    std::uint8_t& prev = model_.prev_group_moves(g);
    const unsigned bit = (group_moves >> g) & 1u;
    rc.encode(c.group_moves[set][g][prev], bit);
    prev = static_cast<std::uint8_t>(bit);
  }
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    const unsigned g = static_cast<unsigned>(skel.bones[b].group);
    if (((coded >> g) & 1u) == 0) continue;
    Track& t = model_.track(b);
    if (((group_moves >> g) & 1u) != 0) {
      const unsigned pm = parent_[b] < 0 ? 1u : (moves[static_cast<std::size_t>(parent_[b])] ? 1u : 0u);
      rc.encode(c.bone_moves[set][key ? bone_class(b) : inter_index(b)][t.prev_moves][pm],
                moves[b] ? 1u : 0u);
      t.prev_moves = moves[b] ? 1 : 0;
    }
    if (!moves[b]) {
      mark_still(t);
      continue;
    }
    unsigned before = 0;  // a component of this bone coded before is non-zero
    if (has_position(b))
      for (std::size_t k = 3; k < 6; ++k) {
        write_residual(rc, c, key, b, k, t.prev_state[k], codes_[b][k], before);
        before |= codes_[b][k] != 0 ? 1u : 0u;
      }
    for (std::size_t k = 0; k < 3; ++k) {
      write_residual(rc, c, key, b, k, t.prev_state[k], codes_[b][k], before);
      before |= codes_[b][k] != 0 ? 1u : 0u;
    }
  }
}

// A bone of a group the frame flags invalid is coded only for the bones of
// valid groups that hang below it (the arm above a tracked hand, the neck
// below a tracked face): its own points are not measured, but they hold the
// chain steady (dropping them made the valid bones below dearer). So a bone
// keeps its end point and shell while a valid group hangs below it, and the
// joint of each child with one below that child; a bone with none (the legs,
// the arm of an untracked hand) sends its prediction, almost nothing
// (session 13: -1.7 % over the 32 real clips, -2 to -16 % on the 15 with a
// group missing; docs/codecs.md).
void V4Encoder::choose_active(std::uint8_t valid) {
  const Skeleton& skel = Skeleton::standard();
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    const BoneControl& c = control_[b];
    if (((valid >> static_cast<unsigned>(skel.bones[b].group)) & 1u) != 0) {
      active_[b] = 0xFF;
      continue;
    }
    std::uint8_t m = 0;
    for (std::size_t i = 0; i < c.n; ++i) {
      const std::size_t below = c.child[i] >= 0 ? static_cast<std::size_t>(c.child[i]) : b;
      if ((subtree_groups_[below] & valid) != 0) m = static_cast<std::uint8_t>(m | (1u << i));
    }
    active_[b] = m;
  }
}

// v4_access_unit()                                  docs/format/v4.md §3.1
void V4Encoder::encode(const Frame& frame, std::vector<AccessUnit>& out) {
  SIGNTS_ASSERT(frame.bones.size() == kBoneCount, "v4 frames have 78 bones");
  const bool key = frame_index_ % params_.key_interval == 0;
  if (key) model_.reset_key();
  model_.begin_frame();
  RangeEncoder rc;
  rc.encode_bypass(key ? 1 : 0, 1);
  rc.encode_bypass(static_cast<std::uint32_t>(frame_index_ & ((1u << kSeqBits) - 1)), kSeqBits);
  Contexts& c = model_.contexts();
  const std::uint8_t valid = frame.valid & kAllGroupsValid;
  for (unsigned g = 0; g < kGroupCount; ++g)
    rc.encode(c.valid[g][(model_.prev_valid() >> g) & 1u], (valid >> g) & 1u);
  model_.set_prev_valid(valid);
  original_globals(frame);
  const Skeleton& skel = Skeleton::standard();
  const std::uint8_t coded = coded_groups(valid);
  choose_active(valid);
  for (auto& k : codes_) k.fill(0);
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    if (((coded >> static_cast<unsigned>(skel.bones[b].group)) & 1u) != 0) {
      code_bone(key, b);
      continue;
    }
    model_.interrupt(b);  // not coded: the decoder keeps its value
    const Track& t = model_.track(b);
    const int p = parent_[b];
    const Q rgp = p < 0 ? Q{} : rg_[static_cast<std::size_t>(p)];
    const V3 rpp = p < 0 ? V3{} : rp_[static_cast<std::size_t>(p)];
    rg_[b] = normalize_pos(mul(rgp, t.q1));
    rp_[b] = rpp + rotate(rgp, has_position(b) ? t.p1 : to_v3(header_.positions[b]));
  }
  write_bones(rc, key, coded);
  out.push_back(rc.finish());
  ++frame_index_;
}

}  // namespace

V4Parameters parameters_for(const EncoderConfig& config, FrameRate rate) {
  V4Parameters p;
  const double um = std::clamp(std::round(static_cast<double>(config.max_error_mm) * 1000.0), 1.0, 65535.0);
  p.max_error_um = static_cast<std::uint16_t>(um);
  const int interval =
      config.key_interval > 0 ? config.key_interval : static_cast<int>(std::max(1.0, std::round(rate.fps())));
  p.key_interval = static_cast<std::uint8_t>(std::clamp(interval, 1, 255));
  p.target_kbps_x10 =
      static_cast<std::uint16_t>(std::clamp(std::round(config.target_kbps * 10.0), 0.0, 65535.0));
  if (config.v4_revision != 0) p.revision = static_cast<std::uint8_t>(config.v4_revision);
  return p;
}

core::Result<std::unique_ptr<Encoder>> make_encoder(StreamHeader header, const EncoderConfig& config) {
  header.codec = CodecId::V4;
  header.frames_per_au = 1;
  const V4Parameters p = parameters_for(config, header.rate);
  header.tables = {make_v4_table(p)};
  return std::unique_ptr<Encoder>(std::make_unique<V4Encoder>(std::move(header), p));
}

}  // namespace signts::codec::v4
