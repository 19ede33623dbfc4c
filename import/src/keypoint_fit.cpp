// SPDX-License-Identifier: MIT
// Keypoints -> bone orientations (docs/format/import.md §Keypoint fitting).
//
// READ ME FIRST: each fitted bone gets a target GLOBAL rotation whose Y' runs
// from its joint's point to its child's point and whose twist comes from a
// neighbouring point (elbow plane for the arm, palm plane for the hand and
// fingers, eye line for the head, shoulder line for the chest). Lengths and
// joint positions stay those of our skeleton. Targets are turned into local
// values level by level (torso; head and arms; hands), and each level's gaps
// are filled before the next level is expressed relative to it.
#include "keypoint_fit.hpp"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/matrix.hpp>
#include <optional>

#include "frame_math.hpp"
#include "keypoint_layout.hpp"

namespace signts::import::detail {
namespace {

using codec::Group;
using codec::Skeleton;

constexpr float kMinJoiningElbowConfidence = 0.1f;

struct Targets {
  std::vector<std::optional<glm::dmat3>> global;  // per bone
  std::array<std::optional<glm::vec3>, 20> face;  // head-local positions, mm
};

struct Fitter {
  const Skeleton& sk = Skeleton::standard();
  GlobalPose rest = global_pose(Skeleton::standard(), Skeleton::standard().rest);
  const CanonicalSequence* seq = nullptr;

  std::size_t bone(const std::string& name) const { return static_cast<std::size_t>(sk.find(name)); }
  glm::dvec3 rest_axis(std::size_t b, int axis) const { return rest.rotation[b][axis]; }
  glm::dmat3 delta(std::size_t b, const glm::dmat3& g) const { return g * glm::transpose(rest.rotation[b]); }

  bool torso(const CanonicalFrame& f, Targets& t) const;
  bool head(const CanonicalFrame& f, Targets& t) const;
  std::optional<glm::dmat3> head_from_face(const std::array<Pt, 20>& fc) const;
  bool arm(CanonicalFrame f, int side, Targets& t) const;
  bool elbow_usable(const Pt& s, const Pt& e, const Pt& w, std::size_t ub, std::size_t fb) const;
  bool hand(const CanonicalFrame& f, int side, Targets& t);
  glm::dvec3 palm_x(const std::array<Pt, 21>& h, int side) const;
  void measure_palms();
  std::array<std::optional<glm::dvec3>, 2> prev_palm_x_;
  std::array<double, 2> palm_width_{0, 0};  // 90th percentile of the projected palm width
  bool face(const CanonicalFrame& f, Targets& t) const;
};

glm::dmat3 slerp_rot(const glm::dmat3& a, const glm::dmat3& b, double w) {
  glm::dquat qa = glm::quat_cast(a), qb = glm::quat_cast(b);
  if (glm::dot(qa, qb) < 0) qb = -qb;
  return glm::mat3_cast(glm::normalize(glm::slerp(qa, qb, w)));
}

double smoothstep01(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

bool Fitter::torso(const CanonicalFrame& f, Targets& t) const {
  const Pt &l = f.body[kLShoulder], &r = f.body[kRShoulder];
  if (!l.ok || !r.ok) return false;
  glm::dvec3 up(0, 1, 0);
  const Pt &lh = f.body[kLHip], &rh = f.body[kRHip];
  if (lh.ok && rh.ok && lh.conf >= 0.5f && rh.conf >= 0.5f) up = 0.5 * (l.p + r.p) - 0.5 * (lh.p + rh.p);
  // The chest takes the measured direction, and the spine bends by a third and
  // two thirds of its turn, so the avatar's shoulders over its hips lean about
  // 0.6 times as much as the measured ones. Turning the chest further until they
  // lean alike was tried (session 16) and dropped: a monocular tracker's depth
  // makes the lean (MediaPipe's z put the bundled signer 23 degrees forward,
  // that fit 45), and the short spine would show that error in full.
  const auto chest = frame_from_y(up, l.p - r.p, glm::dvec3(1, 0, 0));
  if (!chest) return false;
  const std::size_t c = bone("chest");
  const glm::dmat3 d = delta(c, *chest);
  t.global[bone("spine_lower")] = slerp_rot(glm::dmat3(1.0), d, 1.0 / 3) * rest.rotation[bone("spine_lower")];
  t.global[bone("spine_upper")] = slerp_rot(glm::dmat3(1.0), d, 2.0 / 3) * rest.rotation[bone("spine_upper")];
  t.global[c] = *chest;
  return true;
}

// The head's rotation from the face: Y' chin -> forehead, X' right -> left
// outer eye corner. On a real face (MediaPipe's canonical face model) the
// forehead point stands over the chin (0.7 degrees apart); on our avatar it
// sits 10 mm before it, so a round trip of our own .pose export tilts the head
// 4.5 degrees back. Turning the head by the face against our rest face was
// tried (session 16) and dropped: it tilted every real head 4 degrees back.
std::optional<glm::dmat3> Fitter::head_from_face(const std::array<Pt, 20>& fc) const {
  return frame_from_y(fc[0].p - fc[1].p, fc[12].p - fc[8].p, glm::dvec3(1, 0, 0));
}

bool Fitter::head(const CanonicalFrame& f, Targets& t) const {
  std::optional<glm::dmat3> h;
  const auto& fc = f.face;  // 0 forehead, 1 chin, 8 right eye outer, 12 left eye outer
  if (fc[0].ok && fc[1].ok && fc[8].ok && fc[12].ok) h = head_from_face(fc);
  const auto& b = f.body;
  if (!h && b[kLEye].ok && b[kREye].ok && b[kLShoulder].ok && b[kRShoulder].ok) {
    const glm::dvec3 eyes = 0.5 * (b[kLEye].p + b[kREye].p), sh = 0.5 * (b[kLShoulder].p + b[kRShoulder].p);
    const glm::dvec3 across = b[kLEar].ok && b[kREar].ok ? b[kLEar].p - b[kREar].p : b[kLEye].p - b[kREye].p;
    // As for the face: the eyes over the shoulders' midpoint lean 20 degrees
    // forward on the rest avatar (when the body has depth), so the head turns
    // by the measured frame against the rest one.
    const auto m = frame_from_y(eyes - sh, across, glm::dvec3(1, 0, 0));
    const std::size_t f0 = codec::group_range(codec::Group::Face).first;
    const auto& r = rest.position;
    const glm::dvec3 keep(1, 1, seq->body_3d ? 1 : 0);
    const glm::dvec3 rest_eyes = 0.25 * (r[f0 + 8] + r[f0 + 9] + r[f0 + 12] + r[f0 + 13]);
    const glm::dvec3 rest_sh = 0.5 * (r[bone("l_upper_arm")] + r[bone("r_upper_arm")]);
    const auto rest_frame =
        frame_from_y(keep * (rest_eyes - rest_sh), glm::dvec3(1, 0, 0), glm::dvec3(0, 0, 1));
    if (m && rest_frame) h = *m * glm::transpose(*rest_frame) * rest.rotation[bone("head")];
  }
  if (!h || !t.global[bone("chest")]) return false;
  const std::size_t hb = bone("head"), nb = bone("neck");
  t.global[hb] = *h;
  t.global[nb] =
      slerp_rot(delta(bone("chest"), *t.global[bone("chest")]), delta(hb, *h), 0.5) * rest.rotation[nb];
  return true;
}

// Without usable depth, lift the elbow and wrist toward the camera so that
// the segments keep our lengths (signing happens in front of the body).
void lift_arm(CanonicalFrame& f, int side, double mm_per_unit, double upper_mm, double fore_mm) {
  Pt& s = f.body[side == 0 ? kLShoulder : kRShoulder];
  Pt& e = f.body[side == 0 ? kLElbow : kRElbow];
  Pt& w = f.body[side == 0 ? kLWrist : kRWrist];
  auto lift = [mm_per_unit](const Pt& from, Pt& to, double len_mm) {
    const double l = glm::length(glm::dvec2(to.p - from.p)) * mm_per_unit;
    to.p.z = from.p.z + std::sqrt(std::max(0.0, len_mm * len_mm - l * l)) / mm_per_unit;
  };
  lift(s, e, upper_mm);
  lift(e, w, fore_mm);
}

glm::dmat3 limb_frame(const Fitter& fit, std::size_t b, const glm::dvec3& y, const glm::dvec3& hinge_z,
                      double hinge_w) {
  const glm::dvec3 ry = fit.rest_axis(b, 1);
  const glm::dvec3 x_swing = rotation_between(ry, y) * fit.rest_axis(b, 0);
  glm::dvec3 x = x_swing;
  if (hinge_w > 0) x = hinge_w * glm::cross(glm::normalize(y), hinge_z) + (1 - hinge_w) * x_swing;
  return *frame_from_y(y, x, x_swing);
}

// An elbow the tracker is unsure of (confidence 0.1 to 0.3: at the picture's
// edge, or hidden by the other arm) between a shoulder and a wrist it sees is
// taken when both segments are within reach of our arm (a projection is never
// longer than the bone; 1.5 times for the scale's error): it only joins two
// seen points, and the wrist carries the hand where the tracker sees it
// (docs/format/import.md §7).
bool Fitter::elbow_usable(const Pt& s, const Pt& e, const Pt& w, std::size_t ub, std::size_t fb) const {
  if (e.ok) return true;
  if (!s.ok || !w.ok || !(e.conf > kMinJoiningElbowConfidence)) return false;
  const double mm = seq->world ? 1000.0 : seq->image_mm_per_unit;
  return glm::length(e.p - s.p) * mm <= 1.5 * sk.rest[ub].length &&
         glm::length(w.p - e.p) * mm <= 1.5 * sk.rest[fb].length;
}

bool Fitter::arm(CanonicalFrame f, int side, Targets& t) const {
  const std::string p = side == 0 ? "l_" : "r_";
  const Pt &s = f.body[side == 0 ? kLShoulder : kRShoulder], &e = f.body[side == 0 ? kLElbow : kRElbow];
  const Pt& w = f.body[side == 0 ? kLWrist : kRWrist];
  const std::size_t ub = bone(p + "upper_arm"), fb = bone(p + "forearm");
  if (!s.ok || !w.ok || !elbow_usable(s, e, w, ub, fb) || !t.global[bone("chest")]) return false;
  if (!seq->body_3d) lift_arm(f, side, seq->image_mm_per_unit, sk.rest[ub].length, sk.rest[fb].length);
  const glm::dvec3 u = e.p - s.p, fo = w.p - e.p;
  if (glm::length(u) < 1e-9 || glm::length(fo) < 1e-9) return false;
  const glm::dvec3 n = glm::cross(glm::normalize(fo), glm::normalize(u));
  const double sin_elbow = glm::length(n);
  const double hinge_w = smoothstep01((sin_elbow - 0.1) / 0.25);
  const glm::dvec3 z = hinge_w > 0 ? n / sin_elbow : glm::dvec3(0.0);
  t.global[ub] = limb_frame(*this, ub, u, z, hinge_w);
  t.global[fb] = limb_frame(*this, fb, fo, z, hinge_w);
  return true;
}

// Palm X' (thumb side) from the index and little MCPs. In 3D, an edge-on palm
// keeps the previous frame's X'. In 2D the lost depth of X' is put back from
// its foreshortening (|x| / palm width), on the side nearest the previous frame.
glm::dvec3 Fitter::palm_x(const std::array<Pt, 21>& h, int side) const {
  const glm::dvec3 y = glm::normalize(h[9].p - h[0].p);
  const glm::dvec3 hint = h[5].p - h[17].p;
  glm::dvec3 perp = hint - glm::dot(hint, y) * y;
  auto& prev = prev_palm_x_[static_cast<std::size_t>(side)];
  if (seq->hand_3d[side]) {
    if (glm::length(perp) < 0.25 * glm::length(hint) && prev) perp = *prev - glm::dot(*prev, y) * y;
    return perp;
  }
  const double width = std::max(palm_width_[static_cast<std::size_t>(side)], glm::length(perp));
  if (!(width > 0)) return prev ? *prev : glm::dvec3(0, 0, 1);
  const glm::dvec3 in_plane = perp / width;
  const double depth = std::sqrt(std::max(0.0, 1.0 - glm::dot(in_plane, in_plane)));
  const glm::dvec3 a = in_plane + glm::dvec3(0, 0, depth), b = in_plane - glm::dvec3(0, 0, depth);
  return prev && glm::dot(b, *prev) > glm::dot(a, *prev) ? b : a;
}

bool Fitter::hand(const CanonicalFrame& f, int side, Targets& t) {
  const auto& h = f.hand[static_cast<std::size_t>(side)];
  for (const Pt& pt : h)
    if (!pt.ok) return false;
  const Group g = side == 0 ? Group::LeftHand : Group::RightHand;
  const std::size_t wb = codec::wrist_bone(g);
  if (glm::length(h[9].p - h[0].p) < 1e-9) return false;
  const auto wrist = frame_from_y(h[9].p - h[0].p, palm_x(h, side), glm::dvec3(0, 0, 1));
  if (!wrist) return false;
  prev_palm_x_[static_cast<std::size_t>(side)] = (*wrist)[0];
  t.global[wb] = *wrist;
  // Fingers: the rest orientation relative to the fitted parent, swung by the
  // shortest arc onto the segment (twist follows the palm; continuous in time).
  for (int finger = 0; finger < 5; ++finger)
    for (int seg = 0; seg < 4; ++seg) {
      const std::size_t b = codec::finger_bone(g, finger, seg);
      const auto parent = static_cast<std::size_t>(sk.bones[b].parent);
      const std::size_t from = seg == 0 ? 0 : static_cast<std::size_t>(1 + finger * 4 + seg - 1);
      const std::size_t to = static_cast<std::size_t>(1 + finger * 4 + seg);
      const glm::dmat3 start = *t.global[parent] * axes_of(sk.rest[b]);
      const glm::dvec3 y = h[to].p - h[from].p;
      t.global[b] = glm::length(y) > 1e-9 ? rotation_between(start[1], y) * start : start;
    }
  return true;
}

bool Fitter::face(const CanonicalFrame& f, Targets& t) const {
  for (const Pt& pt : f.face)
    if (!pt.ok) return false;
  const auto& fc = f.face;
  const auto h = head_from_face(fc);  // the head's frame: the points in it are head-local
  if (!h) return false;
  glm::dvec3 c(0.0), c_rest(0.0);
  for (std::size_t i = 0; i < 20; ++i) {
    c += fc[i].p / 20.0;
    c_rest += glm::dvec3(sk.rest[codec::kBodyBones + i].position) / 20.0;
  }
  for (std::size_t i = 0; i < 20; ++i) {
    const glm::dvec3 local = glm::transpose(*h) * (fc[i].p - c) * seq->image_mm_per_unit + c_rest;
    t.face[i] = glm::vec3(glm::clamp(local, glm::dvec3(-1024.0), glm::dvec3(1024.0)));
  }
  return true;
}

void Fitter::measure_palms() {
  for (std::size_t side = 0; side < 2; ++side) {
    std::vector<double> w;
    for (const auto& f : seq->frames) {
      const auto& h = f.hand[side];
      if (!h[0].ok || !h[5].ok || !h[9].ok || !h[17].ok || glm::length(h[9].p - h[0].p) < 1e-9) continue;
      const glm::dvec3 y = glm::normalize(h[9].p - h[0].p), hint = h[5].p - h[17].p;
      w.push_back(glm::length(hint - glm::dot(hint, y) * y));
    }
    if (w.empty()) continue;
    std::sort(w.begin(), w.end());
    palm_width_[side] = w[w.size() * 9 / 10];
  }
}

// Writes the targets of `units` as local values, then fills their gaps.
void assemble(codec::Clip& clip, const std::vector<Targets>& targets, const std::vector<FitUnit>& units,
              const GapPolicy& gaps) {
  const Skeleton& sk = clip.skeleton;
  for (std::size_t f = 0; f < clip.frames.size(); ++f) {
    GlobalPose g = global_pose(sk, clip.frames[f].bones);
    for (const FitUnit& u : units) {
      if (!u.present[f]) continue;
      for (std::size_t b : u.bones) {
        const auto& tg = targets[f].global[b];
        if (!tg) continue;
        const int parent = sk.bones[b].parent;
        const glm::dmat3 pg = parent < 0 ? glm::dmat3(1.0) : g.rotation[static_cast<std::size_t>(parent)];
        set_axes(clip.frames[f].bones[b], glm::transpose(pg) * *tg);
        g.rotation[b] = *tg;
      }
    }
  }
  fill_gaps(clip, units, gaps);
}

FitUnit unit_of(const Fitter& fit, std::initializer_list<const char*> names, std::size_t frames) {
  FitUnit u;
  for (const char* n : names) u.bones.push_back(fit.bone(n));
  u.present.assign(frames, false);
  return u;
}

FitUnit group_unit(Group g, std::size_t frames) {
  FitUnit u;
  const auto r = codec::group_range(g);
  for (std::size_t i = 0; i < r.count; ++i) u.bones.push_back(r.first + i);
  u.present.assign(frames, false);
  return u;
}

// The fit units, in the order of codec::Group validity: torso, head, arms, hands, face.
struct Units {
  FitUnit torso, head, larm, rarm, lhand, rhand, face;
  Units(const Fitter& fit, std::size_t n)
      : torso(unit_of(fit, {"spine_lower", "spine_upper", "chest"}, n)),
        head(unit_of(fit, {"neck", "head"}, n)),
        larm(unit_of(fit, {"l_upper_arm", "l_forearm"}, n)),
        rarm(unit_of(fit, {"r_upper_arm", "r_forearm"}, n)),
        lhand(group_unit(Group::LeftHand, n)),
        rhand(group_unit(Group::RightHand, n)),
        face(group_unit(Group::Face, n)) {}
};

std::uint8_t bit(Group g, bool on) {
  return static_cast<std::uint8_t>(on ? 1u << static_cast<unsigned>(g) : 0u);
}

// Fits frame f: targets, face positions and validity flags.
void fit_frame(Fitter& fit, const CanonicalFrame& cf, std::size_t f, Units& u, Targets& t,
               codec::Frame& out) {
  t.global.assign(fit.sk.size(), std::nullopt);
  u.torso.present[f] = fit.torso(cf, t);
  u.head.present[f] = fit.head(cf, t);
  u.larm.present[f] = fit.arm(cf, 0, t);
  u.rarm.present[f] = fit.arm(cf, 1, t);
  u.lhand.present[f] = fit.hand(cf, 0, t);
  u.rhand.present[f] = fit.hand(cf, 1, t);
  u.face.present[f] = fit.face(cf, t);
  for (std::size_t i = 0; i < 20; ++i)
    if (t.face[i]) out.bones[codec::kBodyBones + i].position = *t.face[i];
  // An arm the tracker does not see (out of frame, occluded) is filled like
  // any gap (docs/format/import.md §9) while the torso, the head and the
  // other arm are seen: the body stays valid, so the tracked arm carries its
  // hand where it signs instead of the whole body resting.
  const bool body = u.torso.present[f] && u.head.present[f] && (u.larm.present[f] || u.rarm.present[f]);
  out.valid = bit(Group::Body, body) | bit(Group::Face, u.face.present[f]) |
              bit(Group::LeftHand, u.lhand.present[f]) | bit(Group::RightHand, u.rhand.present[f]);
}

}  // namespace

core::Result<codec::Clip> fit_keypoints(const KeypointData& data, double fps, const GapPolicy& gaps,
                                        std::string& layout, int rotate_cw, UprightTurn* turn) {
  SIGNTS_ASSIGN_OR_RETURN(CanonicalSequence seq, canonicalize(data));
  layout = seq.layout;
  const UprightTurn upright = turn_upright(seq, rotate_cw);
  if (turn) *turn = upright;
  Fitter fit;
  fit.seq = &seq;
  fit.measure_palms();
  const std::size_t n = seq.frames.size();
  Units u(fit, n);
  std::vector<Targets> targets(n);
  codec::Clip clip;
  clip.rate = rate_from_fps(fps);
  clip.frames.assign(n, codec::rest_frame(clip.skeleton));
  for (std::size_t f = 0; f < n; ++f) fit_frame(fit, seq.frames[f], f, u, targets[f], clip.frames[f]);
  assemble(clip, targets, {u.torso}, gaps);
  assemble(clip, targets, {u.head, u.larm, u.rarm}, gaps);
  assemble(clip, targets, {u.lhand, u.rhand}, gaps);
  fill_gaps(clip, {u.face}, gaps);
  return clip;
}

}  // namespace signts::import::detail
