// SPDX-License-Identifier: MIT
// BVH -> 78 bones (docs/format/import.md §Retargeting).
//
// READ ME FIRST: for a bone b driven by source joint j,
//   B_b(t) = H · W · G_j(t) · C_b,   C_b = Wᵀ · H_rigᵀ · A_b · O_b
// where G_j(t) is j's global rotation from the BVH (relative to the root's
// when the map pins the root), W turns the source's zero pose into our object
// space (identity for body rigs; a palm-frame fit for hand-only rigs), H is
// the heading correction that makes the mean over the frames face +Z (body
// rigs), H_rig the same turn for the rig's zero pose (identity for a rig built
// facing +Z), O_b is our rest global rotation and A_b the rest alignment: the
// rotation (about +Z first, see rotation_between_frontal_first) taking our rest
// bone direction to the source bone's zero-pose direction turned by H_rig · W. So the bone's Y' points where
// the source segment points, and its twist follows the source joint's rotation relative to its rest. Unmapped
// bones stay rigid with their parent.
#include "retarget.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/matrix.hpp>
#include <numbers>

#include "frame_math.hpp"

namespace signts::import::detail {
namespace {

using codec::Skeleton;

struct Plan {
  std::vector<int> source;           // per our bone: source joint or -1
  std::vector<glm::dmat3> offset;    // C_b
  std::vector<glm::dvec3> zero_pos;  // source zero-pose joint positions
  double typical_offset = 1;         // typical_offset(): the rig's length scale
  std::vector<int> root_of;          // per source joint: its root joint
  glm::dmat3 w{1.0};
  glm::dmat3 h{1.0};
  std::string twist_note;               // calibrate_torso_twist(): the torso bones turned
  double root_scale = 0;                // our mm per source unit (root motion), 0 = none
  std::vector<glm::dvec3> root_offset;  // per frame: pelvis offset from rest, object space, mm
};

std::vector<glm::dvec3> zero_pose_positions(const BvhData& bvh) {
  std::vector<glm::dvec3> p(bvh.joints.size());
  for (std::size_t j = 0; j < bvh.joints.size(); ++j) {
    const int parent = bvh.joints[j].parent;
    p[j] = (parent < 0 ? glm::dvec3(0.0) : p[static_cast<std::size_t>(parent)]) + bvh.joints[j].offset;
  }
  return p;
}

// Our bone whose rest joint lies at b's tip (a chain continuation), or -1.
int tip_bone(const Skeleton& sk, const GlobalPose& rest, std::size_t b) {
  const glm::dvec3 tip = rest.position[b] + rest.rotation[b] * glm::dvec3(0, sk.rest[b].length, 0);
  for (std::size_t c = b + 1; c < sk.size(); ++c) {
    int a = sk.bones[c].parent;
    while (a >= 0 && static_cast<std::size_t>(a) != b) a = sk.bones[static_cast<std::size_t>(a)].parent;
    if (a >= 0 && glm::length(rest.position[c] - tip) < 0.5) return static_cast<int>(c);
  }
  return -1;
}

// The rig's own length scale: the median of its non-zero joint offsets (file units).
double typical_offset(const BvhData& bvh) {
  std::vector<double> l;
  for (const BvhJoint& j : bvh.joints)
    if (const double v = glm::length(j.offset); v > 0 && std::isfinite(v)) l.push_back(v);
  if (l.empty()) return 1.0;
  std::nth_element(l.begin(), l.begin() + static_cast<std::ptrdiff_t>(l.size() / 2), l.end());
  return l[l.size() / 2];
}

// Direction of the source segment that starts at joint j, zero pose (source-local = world there).
// Offsets under kNegligibleOffset of the rig's typical offset point nowhere:
// exporters write "zero" offsets with rounding noise (CC_Base_Head -> FacialBone,
// 0.9 um in a rig of 5 cm bones), whose direction is arbitrary.
constexpr double kNegligibleOffset = 1e-3;
std::optional<glm::dvec3> source_direction(const BvhData& bvh, const Plan& plan, int j, int tip_joint) {
  const auto ju = static_cast<std::size_t>(j);
  const double scale = kNegligibleOffset * plan.typical_offset;
  if (tip_joint >= 0) {
    const glm::dvec3 d = plan.zero_pos[static_cast<std::size_t>(tip_joint)] - plan.zero_pos[ju];
    if (glm::length(d) > scale) return glm::normalize(d);
  }
  glm::dvec3 best(0.0);
  for (std::size_t c = ju + 1; c < bvh.joints.size(); ++c)
    if (bvh.joints[c].parent == j && glm::length(bvh.joints[c].offset) > glm::length(best))
      best = bvh.joints[c].offset;
  if (bvh.joints[ju].end_site && glm::length(*bvh.joints[ju].end_site) > glm::length(best))
    best = *bvh.joints[ju].end_site;
  if (glm::length(best) > scale) return glm::normalize(best);
  if (bvh.joints[ju].parent >= 0 && glm::length(bvh.joints[ju].offset) > scale)
    return glm::normalize(bvh.joints[ju].offset);
  return std::nullopt;
}

// Hand-only rigs: rotation taking the source palm frame (wrist, middle, index, little MCP) onto ours.
glm::dmat3 palm_alignment(const Plan& plan, const GlobalPose& rest) {
  for (const codec::Group hand : {codec::Group::LeftHand, codec::Group::RightHand}) {
    const std::size_t w = codec::wrist_bone(hand), m = codec::finger_bone(hand, 2, 1);
    const std::size_t i = codec::finger_bone(hand, 1, 1), l = codec::finger_bone(hand, 4, 1);
    if (plan.source[w] < 0 || plan.source[m] < 0 || plan.source[i] < 0 || plan.source[l] < 0) continue;
    auto src = [&](std::size_t b) { return plan.zero_pos[static_cast<std::size_t>(plan.source[b])]; };
    const auto fs = frame_from_y(src(m) - src(w), src(i) - src(l), glm::dvec3(0, 0, 1));
    const auto fo = frame_from_y(rest.position[m] - rest.position[w], rest.position[i] - rest.position[l],
                                 glm::dvec3(0, 0, 1));
    if (fs && fo) return *fo * glm::transpose(*fs);
  }
  return glm::dmat3(1.0);
}

// The source joints of the left/right pair that gives the heading (thighs, else
// upper arms, else clavicles); false when the map drives none of the pairs.
bool heading_pair(const Plan& plan, int& l, int& r) {
  const Skeleton& sk = Skeleton::standard();
  for (const char* pair : {"thigh", "upper_arm", "clavicle"}) {
    l = plan.source[static_cast<std::size_t>(sk.find(std::string("l_") + pair))];
    r = plan.source[static_cast<std::size_t>(sk.find(std::string("r_") + pair))];
    if (l >= 0 && r >= 0) return true;
  }
  return false;
}

glm::dmat3 yaw_rotation(double yaw) {
  return glm::dmat3(glm::mat3_cast(glm::angleAxis(yaw, glm::dvec3(0, 1, 0))));
}

// Rotation about +Y making the source's left (l_ minus r_ joint) point to +X,
// from the mean over all frames of that horizontal direction.
glm::dmat3 heading_correction(const BvhData& bvh, const Plan& plan) {
  std::vector<glm::dvec3> pos(bvh.joints.size());
  std::vector<glm::dmat3> rot(bvh.joints.size());
  int l = -1, r = -1;
  if (!heading_pair(plan, l, r)) return glm::dmat3(1.0);
  glm::dvec2 sum(0.0);
  for (std::size_t f = 0; f < bvh.frame_count; ++f) {
    const auto frame = bvh.frame(f);
    for (std::size_t j = 0; j < bvh.joints.size(); ++j) {
      const int p = bvh.joints[j].parent;
      const glm::dmat3 lr = bvh_local_rotation(bvh, j, frame);
      const glm::dvec3 t = bvh_local_translation(bvh, j, frame);
      rot[j] = p < 0 ? lr : rot[static_cast<std::size_t>(p)] * lr;
      pos[j] = p < 0 ? t : pos[static_cast<std::size_t>(p)] + rot[static_cast<std::size_t>(p)] * t;
    }
    const glm::dvec3 left = pos[static_cast<std::size_t>(l)] - pos[static_cast<std::size_t>(r)];
    const double len = std::hypot(left.x, left.z);
    if (len > 1e-9) sum += glm::dvec2(left.x, left.z) / len;
  }
  if (glm::length(sum) < 1e-9) return glm::dmat3(1.0);
  const double yaw = -std::atan2(-sum.y, sum.x);  // angle that brings (x, z) onto +X
  return yaw_rotation(yaw);
}

// The rig's own heading (import.md §3): the turn about +Y making its zero-pose left
// (same pair as heading_correction) point to +X. Rigs are built facing an axis, so
// within kRigHeadingSnapDeg of a quarter turn it is that quarter turn, exactly (the
// identity for a rig facing +Z: its bones align as before).
constexpr double kRigHeadingSnapDeg = 5.0;
glm::dmat3 rig_heading(const Plan& plan) {
  int l = -1, r = -1;
  if (!heading_pair(plan, l, r)) return glm::dmat3(1.0);
  const glm::dvec3 left =
      plan.zero_pos[static_cast<std::size_t>(l)] - plan.zero_pos[static_cast<std::size_t>(r)];
  if (!(std::hypot(left.x, left.z) > 1e-9)) return glm::dmat3(1.0);
  const double yaw = std::atan2(left.z, left.x);  // turn about +Y taking (x, z) onto +X
  const double quarter = std::round(yaw / (std::numbers::pi / 2));
  if (std::fabs(yaw - quarter * (std::numbers::pi / 2)) > kRigHeadingSnapDeg * std::numbers::pi / 180)
    return yaw_rotation(yaw);
  // Exact quarter turns about +Y: columns are the images of +X, +Y, +Z.
  switch ((static_cast<int>(quarter) % 4 + 4) % 4) {
    case 1:
      return glm::dmat3(0, 0, -1, 0, 1, 0, 1, 0, 0);
    case 2:
      return glm::dmat3(-1, 0, 0, 0, 1, 0, 0, 0, -1);
    case 3:
      return glm::dmat3(0, 0, 1, 0, 1, 0, -1, 0, 0);
    default:
      return glm::dmat3(1.0);
  }
}

// Source global position of joint j in frame f (forward kinematics along its chain).
glm::dvec3 source_position(const BvhData& bvh, int j, std::span<const float> frame) {
  std::vector<int> chain;
  for (int a = j; a >= 0; a = bvh.joints[static_cast<std::size_t>(a)].parent) chain.push_back(a);
  glm::dvec3 p(0.0);
  glm::dmat3 r(1.0);
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    const auto a = static_cast<std::size_t>(*it);
    p += r * bvh_local_translation(bvh, a, frame);
    r = r * bvh_local_rotation(bvh, a, frame);
  }
  return p;
}

// Our body proportions over the source's: summed joint-to-joint distances of the
// mapped body bones whose chain continuation is mapped too (zero pose), ours / theirs.
double body_scale(const Plan& plan, const GlobalPose& rest) {
  const Skeleton& sk = Skeleton::standard();
  double ours = 0, theirs = 0;
  for (std::size_t b = 0; b < codec::kBodyBones; ++b) {
    const int tb = tip_bone(sk, rest, b);
    if (plan.source[b] < 0 || tb < 0 || plan.source[static_cast<std::size_t>(tb)] < 0) continue;
    const auto tbu = static_cast<std::size_t>(tb);
    ours += glm::length(rest.position[tbu] - rest.position[b]);
    theirs += glm::length(plan.zero_pos[static_cast<std::size_t>(plan.source[tbu])] -
                          plan.zero_pos[static_cast<std::size_t>(plan.source[b])]);
  }
  return theirs > 1e-9 ? ours / theirs : 0.0;
}

// Root motion (docs/format/import.md §3.3): the pelvis joint follows the source
// pelvis joint's global position, scaled by body_scale, relative to its median
// over the clip, turned by the heading.
void plan_root_motion(const BvhData& bvh, const RigMap& map, const GlobalPose& rest, Plan& plan) {
  const int j = plan.source[0];
  if (!map.root_motion || map.pin_root || map.positions || j < 0 || bvh.frame_count == 0) return;
  plan.root_scale = body_scale(plan, rest);
  if (plan.root_scale <= 0) return;
  std::vector<glm::dvec3> p(bvh.frame_count);
  for (std::size_t f = 0; f < bvh.frame_count; ++f) p[f] = source_position(bvh, j, bvh.frame(f));
  glm::dvec3 median(0.0);
  std::vector<double> axis(bvh.frame_count);
  for (int a = 0; a < 3; ++a) {
    for (std::size_t f = 0; f < p.size(); ++f) axis[f] = p[f][a];
    std::nth_element(axis.begin(), axis.begin() + static_cast<std::ptrdiff_t>(axis.size() / 2), axis.end());
    median[a] = axis[axis.size() / 2];
  }
  plan.root_offset.resize(p.size());
  for (std::size_t f = 0; f < p.size(); ++f)
    plan.root_offset[f] = plan.h * plan.w * ((p[f] - median) * plan.root_scale);
}

std::string calibrate_torso_twist(const BvhData& bvh, const RigMap& map, const GlobalPose& rest, Plan& plan);

core::Result<Plan> make_plan(const BvhData& bvh, const RigMap& map) {
  const Skeleton& sk = Skeleton::standard();
  Plan plan;
  plan.source.assign(sk.size(), -1);
  plan.offset.assign(sk.size(), glm::dmat3(1.0));
  plan.zero_pos = zero_pose_positions(bvh);
  plan.typical_offset = typical_offset(bvh);
  std::vector<int> tips(sk.size(), -1);
  for (const auto& e : map.entries) {
    const int b = sk.find(e.bone), j = bvh.find(e.joint);
    if (b < 0)
      return core::Error(core::ErrorCode::BadValue,
                         "map names bone '" + e.bone + "', which the skeleton lacks");
    if (j < 0)
      return core::Error(core::ErrorCode::NotFound,
                         "map (" + map.name + ") names joint '" + e.joint + "', which the BVH lacks");
    plan.source[static_cast<std::size_t>(b)] = j;
    if (!e.tip.empty() && (tips[static_cast<std::size_t>(b)] = bvh.find(e.tip)) < 0)
      return core::Error(core::ErrorCode::NotFound,
                         "map (" + map.name + ") names tip joint '" + e.tip + "', which the BVH lacks");
  }
  plan.root_of.resize(bvh.joints.size());
  for (std::size_t j = 0; j < bvh.joints.size(); ++j) {
    const int p = bvh.joints[j].parent;
    plan.root_of[j] = p < 0 ? static_cast<int>(j) : plan.root_of[static_cast<std::size_t>(p)];
  }
  const GlobalPose rest = global_pose(sk, sk.rest);
  glm::dmat3 h_rig(1.0);  // the rig's zero-pose heading; the bones align in a rig turned to face +Z
  if (map.pin_root) {
    plan.w = palm_alignment(plan, rest);
  } else if (!map.signts_rest && bvh.frame_count > 0) {
    plan.h = heading_correction(bvh, plan);
    h_rig = rig_heading(plan);
  }
  const bool turned = h_rig != glm::dmat3(1.0);
  for (std::size_t b = 0; b < sk.size(); ++b) {
    if (plan.source[b] < 0) continue;
    int tip = tips[b];
    if (tip < 0) {
      const int tb = tip_bone(sk, rest, b);
      if (tb >= 0) tip = plan.source[static_cast<std::size_t>(tb)];
    }
    auto dir = source_direction(bvh, plan, plan.source[b], tip);
    // The head's segment goes up the skull. A head joint whose longest child is
    // the jaw or an eye (SMPL-X: jaw, left_eye_smplhf, right_eye_smplhf) points
    // forward and down, and the face looked at the floor: when that direction is
    // over 60 degrees from the neck's, the neck's is taken (the skull sits on it).
    if (dir && b == static_cast<std::size_t>(sk.find("head"))) {
      const int neck = bvh.joints[static_cast<std::size_t>(plan.source[b])].parent;
      const auto up = neck >= 0 ? source_direction(bvh, plan, neck, plan.source[b]) : std::nullopt;
      if (up && glm::dot(*dir, *up) < 0.5) dir = up;
    }
    const glm::dvec3 ours = rest.rotation[b] * glm::dvec3(0, 1, 0);
    const bool align_rest = dir && !map.signts_rest;
    const glm::dmat3 align =
        align_rest ? rotation_between_frontal_first(ours, turned ? h_rig * (plan.w * *dir) : plan.w * *dir)
                   : glm::dmat3(1.0);
    plan.offset[b] = turned ? glm::transpose(plan.w) * glm::transpose(h_rig) * align * rest.rotation[b]
                            : glm::transpose(plan.w) * align * rest.rotation[b];
  }
  plan.twist_note = calibrate_torso_twist(bvh, map, rest, plan);
  plan_root_motion(bvh, map, rest, plan);
  return plan;
}

void source_globals(const BvhData& bvh, bool pin_root, std::size_t f, std::vector<glm::dmat3>& g);

// A rig whose zero pose does not say which way its torso faces (Bandai-Namco's:
// every bone along ±X, the pose built by the rotations; SMPL-X exports turned
// from Z-up) leaves the rest alignment's twist about the bone a guess, and the
// chest or the head came out turned by a quarter turn or more against the
// pelvis, in every frame. A torso bone (spine to head) whose mean twist against
// its parent over the clip passes kMaxMeanTwistDeg is turned back about its own
// axis by that mean: no signer holds the chest or the head so far round for a
// whole clip, so that mean is the rig's convention, not the motion. The pelvis
// keeps the heading the hips give it (heading_correction). Returns the bones
// turned, with their angles, for the note.
// The neck and the head turn further than the spine: a signer who looks aside
// for a whole short clip stays so (a role shift); the rigs this is for are off
// by a quarter turn or more. And the twists must agree (their resultant over
// 0.7 of the samples), or the mean of a twist that swings says nothing.
constexpr double kMaxMeanTwistDeg = 60.0, kMaxMeanHeadTwistDeg = 80.0, kMinTwistConcentration = 0.7;
std::string calibrate_torso_twist(const BvhData& bvh, const RigMap& map, const GlobalPose& rest, Plan& plan) {
  const Skeleton& sk = Skeleton::standard();
  if (map.pin_root || map.signts_rest || bvh.frame_count == 0) return {};
  // The chain from the pelvis up, bone indices in parent order (pelvis 0 ... head).
  std::vector<std::size_t> chain{0};
  for (const char* name : {"spine_lower", "spine_upper", "chest", "neck", "head"})
    chain.push_back(static_cast<std::size_t>(sk.find(name)));
  // The source's global rotations of the chain's joints, once per sampled frame.
  const std::size_t step = std::max<std::size_t>(1, bvh.frame_count / 1000);  // at most ~1000 frames
  std::vector<std::vector<glm::dmat3>> src_chain;
  std::vector<glm::dmat3> src(bvh.joints.size());
  for (std::size_t f = 0; f < bvh.frame_count; f += step) {
    source_globals(bvh, map.pin_root, f, src);
    auto& row = src_chain.emplace_back(chain.size());
    for (std::size_t i = 0; i < chain.size(); ++i)
      if (const int j = plan.source[chain[i]]; j >= 0)
        row[i] = plan.h * plan.w * src[static_cast<std::size_t>(j)];
  }
  std::string note;
  for (std::size_t ci = 1; ci < chain.size(); ++ci) {
    const std::size_t b = chain[ci], p = chain[ci - 1];
    if (plan.source[b] < 0) continue;
    const glm::dmat3 rest_rel = glm::transpose(rest.rotation[p]) * rest.rotation[b];
    double sum_sin = 0, sum_cos = 0;
    for (const auto& row : src_chain) {
      // Our global rotation of each bone of the chain up to b (unmapped: rigid with its parent).
      glm::dmat3 parent(1.0), ours(1.0);
      for (std::size_t i = 0; i <= ci; ++i) {
        parent = ours;
        ours =
            plan.source[chain[i]] < 0 ? parent * axes_of(sk.rest[chain[i]]) : row[i] * plan.offset[chain[i]];
      }
      const glm::dquat q = glm::quat_cast(glm::transpose(rest_rel) * (glm::transpose(parent) * ours));
      const double twist = 2 * std::atan2(q.y, q.w);
      sum_sin += std::sin(twist);
      sum_cos += std::cos(twist);
    }
    const double mean = std::atan2(sum_sin, sum_cos);
    const std::string& name = sk.bones[b].name;
    const bool head = name == "neck" || name == "head";
    if (!(std::fabs(mean) * 180 / std::numbers::pi > (head ? kMaxMeanHeadTwistDeg : kMaxMeanTwistDeg)) ||
        std::hypot(sum_sin, sum_cos) < kMinTwistConcentration * static_cast<double>(src_chain.size()))
      continue;
    plan.offset[b] = plan.offset[b] * glm::dmat3(glm::mat3_cast(glm::angleAxis(-mean, glm::dvec3(0, 1, 0))));
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s %+.0f", name.c_str(), mean * 180 / std::numbers::pi);
    note += (note.empty() ? "" : ", ") + std::string(buf);
  }
  return note;
}

void source_globals(const BvhData& bvh, bool pin_root, std::size_t f, std::vector<glm::dmat3>& g) {
  const auto frame = bvh.frame(f);
  for (std::size_t j = 0; j < bvh.joints.size(); ++j) {
    const int p = bvh.joints[j].parent;
    const glm::dmat3 r = bvh_local_rotation(bvh, j, frame);
    g[j] = p < 0 ? (pin_root ? glm::dmat3(1.0) : r) : g[static_cast<std::size_t>(p)] * r;
  }
}

bool has_position_channels(const BvhJoint& joint) {
  for (const BvhChannel c : joint.channels)
    if (c <= BvhChannel::ZPosition) return true;
  return false;
}

// Position channels -> our bone position (map option "positions", our own rig).
glm::vec3 channel_position(const BvhData& bvh, std::size_t j, std::span<const float> frame,
                           const glm::dmat3& src_parent, const glm::dmat3& our_parent) {
  const glm::dvec3 t = bvh_local_translation(bvh, j, frame);
  return glm::vec3(glm::transpose(our_parent) * (src_parent * t));
}

codec::Frame retarget_frame(const BvhData& bvh, const Plan& plan, const RigMap& map, std::size_t f,
                            std::vector<glm::dmat3>& src) {
  const Skeleton& sk = Skeleton::standard();
  source_globals(bvh, map.pin_root, f, src);
  codec::Frame out{sk.rest, codec::kAllGroupsValid};
  if (!plan.root_offset.empty()) out.bones[0].position += glm::vec3(plan.root_offset[f]);
  std::vector<glm::dmat3> ours(sk.size());
  for (std::size_t b = 0; b < sk.size(); ++b) {
    const int parent = sk.bones[b].parent;
    const glm::dmat3 pg = parent < 0 ? glm::dmat3(1.0) : ours[static_cast<std::size_t>(parent)];
    const int j = plan.source[b];
    if (j < 0) {
      ours[b] = pg * axes_of(sk.rest[b]);
      continue;
    }
    const auto ju = static_cast<std::size_t>(j);
    ours[b] = plan.h * plan.w * src[ju] * plan.offset[b];
    set_axes(out.bones[b], glm::transpose(pg) * ours[b]);
    const int sp = bvh.joints[ju].parent;
    if (!map.positions || !has_position_channels(bvh.joints[ju])) continue;
    if (parent >= 0 && sp != plan.source[static_cast<std::size_t>(parent)]) continue;
    const glm::dmat3 src_parent =
        sp < 0 ? glm::dmat3(1.0) : plan.h * plan.w * src[static_cast<std::size_t>(sp)];
    out.bones[b].position = channel_position(bvh, ju, bvh.frame(f), src_parent, pg);
  }
  return out;
}

// The source joint that drives the first of `bones` that the map drives, or -1.
int mapped_joint(const BvhData& bvh, const RigMap& map, std::initializer_list<const char*> bones) {
  for (const char* b : bones)
    for (const auto& e : map.entries)
      if (e.bone == b) return bvh.find(e.joint);
  return -1;
}

// A signed axis: +X 0, +Y 1, +Z 2, -X 3, -Y 4, -Z 5.
const char* axis_name(int a) {
  static const char* const kNames[6] = {"+X", "+Y", "+Z", "-X", "-Y", "-Z"};
  return kNames[a];
}

// Body rigs: the axis along which the head stands above the pelvis in the
// animated motion (the mean of head - pelvis over all frames, to the nearest
// signed axis); +Y (1) when the map drives neither or the motion says nothing.
int source_up_axis(const BvhData& bvh, const RigMap& map) {
  const int top = mapped_joint(bvh, map, {"head", "neck", "chest", "spine_upper"});
  const int bottom = mapped_joint(bvh, map, {"pelvis", "spine_lower"});
  if (top < 0 || bottom < 0 || top == bottom) return 1;
  glm::dvec3 sum(0.0);
  for (std::size_t f = 0; f < bvh.frame_count; ++f) {
    const glm::dvec3 d = source_position(bvh, top, bvh.frame(f)) - source_position(bvh, bottom, bvh.frame(f));
    if (const double l = glm::length(d); l > 0 && std::isfinite(l)) sum += d / l;
  }
  if (!(glm::length(sum) > 0)) return 1;
  int best = 0;
  for (int a = 1; a < 3; ++a)
    if (std::fabs(sum[a]) > std::fabs(sum[best])) best = a;
  return sum[best] < 0 ? best + 3 : best;
}

// The same motion in a world whose up is +Y: every offset, end site and root
// position turned by the quarter turn U taking `up` to +Y, every rotation
// conjugated (U R Uᵀ). U permutes the axes with signs, so a channel about (or
// along) axis k becomes one about axis j = U(k) with its value times U's sign:
// exact, the channel order kept.
BvhData turned_y_up(const BvhData& in, int up) {
  // Columns: where +X, +Y, +Z go (U e_k = sign[k] * e_axis[k]).
  std::array<int, 3> axis{0, 1, 2};
  std::array<double, 3> sign{1, 1, 1};
  switch (up) {
    case 2:  // +Z up: Rx(-90), (x, y, z) -> (x, z, -y)
      axis = {0, 2, 1}, sign = {1, -1, 1};
      break;
    case 5:  // -Z up: Rx(+90), (x, y, z) -> (x, -z, y)
      axis = {0, 2, 1}, sign = {1, 1, -1};
      break;
    case 0:  // +X up: Rz(+90), (x, y, z) -> (-y, x, z)
      axis = {1, 0, 2}, sign = {1, -1, 1};
      break;
    case 3:  // -X up: Rz(-90), (x, y, z) -> (y, -x, z)
      axis = {1, 0, 2}, sign = {-1, 1, 1};
      break;
    case 4:  // -Y up: Rz(180), (x, y, z) -> (-x, -y, z)
      axis = {0, 1, 2}, sign = {-1, -1, 1};
      break;
    default:
      return in;
  }
  auto turn = [&](const glm::dvec3& v) {
    glm::dvec3 r(0.0);
    for (int k = 0; k < 3; ++k)
      r[axis[static_cast<std::size_t>(k)]] += sign[static_cast<std::size_t>(k)] * v[k];
    return r;
  };
  BvhData out = in;
  std::vector<float> value_sign(in.channel_count, 1.0f);
  for (BvhJoint& j : out.joints) {
    j.offset = turn(j.offset);
    if (j.end_site) j.end_site = turn(*j.end_site);
    for (std::size_t c = 0; c < j.channels.size(); ++c) {
      const auto code = static_cast<int>(j.channels[c]);
      const int k = code % 3, base = code - k;  // XPosition..ZPosition = 0..2, XRotation.. = 3..5
      j.channels[c] = static_cast<BvhChannel>(base + axis[static_cast<std::size_t>(k)]);
      value_sign[j.first_channel + c] = static_cast<float>(sign[static_cast<std::size_t>(k)]);
    }
  }
  for (std::size_t i = 0; i < out.values.size(); ++i) out.values[i] *= value_sign[i % in.channel_count];
  return out;
}

// A bone placed more than 1 km from its parent (a root position of 1e30 in the
// file) is nonsense that no clip carries (the v4 stream refuses a root beyond
// 1 km): refused here, at the frame's line, rather than later in another tool.
constexpr double kMaxPositionMm = 1.0e6;
core::Result<void> check_positions(const BvhData& bvh, const codec::Clip& clip, std::size_t f) {
  for (std::size_t b = 0; b < clip.skeleton.size(); ++b) {
    const glm::vec3 p = clip.frames[f].bones[b].position;
    if (std::fabs(p.x) <= kMaxPositionMm && std::fabs(p.y) <= kMaxPositionMm &&
        std::fabs(p.z) <= kMaxPositionMm)
      continue;
    char at[64];
    std::snprintf(at, sizeof at, "%.3g", double(glm::length(glm::dvec3(p))));
    const std::uint32_t line = f < bvh.frame_line.size() ? bvh.frame_line[f] : 0;
    return core::Error(core::ErrorCode::BadValue,
                       "frame " + std::to_string(f) + ": its positions put " + clip.skeleton.bones[b].name +
                           " " + at + " mm from " + (b == 0 ? "the origin" : "its parent") +
                           " (more than 1 km): the file's positions look wrong",
                       core::Location::at_line(line));
  }
  return {};
}

}  // namespace

core::Result<codec::Clip> retarget_bvh(const BvhData& source, const RigMap& map, std::string* up_note,
                                       std::string* twist_note) {
  // A world whose up is not +Y (Z-up mocap: Vicon, 3ds Max) is turned first (import.md §3).
  BvhData turned;
  const BvhData* use = &source;
  if (!map.pin_root && !map.signts_rest && source.frame_count > 0) {
    if (const int up = source_up_axis(source, map); up != 1) {
      turned = turned_y_up(source, up);
      use = &turned;
      if (up_note)
        *up_note = std::string(axis_name(up)) + " (the head above the pelvis along " + axis_name(up) +
                   "): turned to +Y";
    }
  }
  const BvhData& bvh = *use;
  SIGNTS_ASSIGN_OR_RETURN(const Plan plan, make_plan(bvh, map));
  if (twist_note) *twist_note = plan.twist_note;
  codec::Clip clip;
  std::uint8_t valid = 0;
  for (std::size_t b = 0; b < clip.skeleton.size(); ++b)
    if (plan.source[b] >= 0)
      valid |= static_cast<std::uint8_t>(1u << static_cast<unsigned>(clip.skeleton.bones[b].group));
  std::vector<glm::dmat3> src(bvh.joints.size());
  clip.frames.reserve(bvh.frame_count);
  for (std::size_t f = 0; f < bvh.frame_count; ++f) {
    clip.frames.push_back(retarget_frame(bvh, plan, map, f, src));
    clip.frames.back().valid = valid;
    SIGNTS_RETURN_IF_ERROR(check_positions(bvh, clip, f));
  }
  return clip;
}

}  // namespace signts::import::detail
