// SPDX-License-Identifier: MIT
// Keypoint layouts -> canonical points (docs/format/import.md §Keypoints, §Face points).
#include "keypoint_layout.hpp"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <optional>
#include <vector>

namespace signts::import::detail {
namespace {

constexpr double kShoulderWidthMm = 360;
constexpr float kMinBodyConfidence = 0.3f;
constexpr float kMinHandConfidence = 0.2f;  // median of a hand's 21 points (fill_hand)

std::string norm(std::string_view s) {
  std::string out;
  for (char c : s)
    if (std::isalnum(static_cast<unsigned char>(c)))
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// Normalised point names per body point (MediaPipe, OpenPose, COCO spellings).
const std::vector<std::string>& aliases(std::size_t p) {
  static const std::vector<std::string> kAliases[kBodyPointCount] = {{"nose"},
                                                                     {"lefteye", "leye"},
                                                                     {"righteye", "reye"},
                                                                     {"leftear", "lear"},
                                                                     {"rightear", "rear"},
                                                                     {"leftshoulder", "lshoulder"},
                                                                     {"rightshoulder", "rshoulder"},
                                                                     {"leftelbow", "lelbow"},
                                                                     {"rightelbow", "relbow"},
                                                                     {"leftwrist", "lwrist"},
                                                                     {"rightwrist", "rwrist"},
                                                                     {"lefthip", "lhip"},
                                                                     {"righthip", "rhip"}};
  return kAliases[p];
}

// Our 20 face points (face bone order) as MediaPipe FaceMesh indices, and as
// iBUG-68 indices (averaged when two are given; -1 = derived, see face_point_68).
struct FaceDef {
  int mesh;
  int ibug_a, ibug_b;
};
constexpr FaceDef kFace[20] = {{10, -1, -1},  {152, 8, 8},   {291, 54, 54}, {61, 48, 48},  {0, 51, 51},
                               {17, 57, 57},  {13, 62, 62},  {14, 66, 66},  {33, 36, 36},  {133, 39, 39},
                               {159, 37, 38}, {145, 40, 41}, {263, 45, 45}, {362, 42, 42}, {386, 43, 44},
                               {374, 46, 47}, {105, 19, 19}, {107, 21, 21}, {334, 24, 24}, {336, 22, 22}};

const KeypointComponent* first_of(const KeypointData& d, std::initializer_list<const char*> names) {
  for (const char* n : names)
    if (const auto* c = d.find(n)) return c;
  return nullptr;
}

struct Axes {
  double z_scale = 1;  // multiply raw z by this (MediaPipe normalised z -> pixels)
  bool use_z = false;
  double sx = 1, sy = 1;  // world landmarks: divide x, y by the canvas size
};

// z usable? flat (preprocessed) z is dropped; normalised z (|z| < 2 while x is in pixels) is scaled by the
// width.
Axes axes_for(const KeypointData& d, const KeypointComponent* c) {
  Axes a;
  if (!c || d.dims < 3 || c->format.size() < 4) return a;
  double zmin = 1e300, zmax = -1e300, xmin = 1e300, xmax = -1e300;
  for (std::size_t f = 0; f < d.frame_count(); ++f)
    for (std::size_t i = 0; i < c->points.size(); ++i) {
      const Keypoint& k = d.at(f, c->first + i);
      if (k.confidence <= 0) continue;
      zmin = std::min(zmin, double{k.z}), zmax = std::max(zmax, double{k.z});
      xmin = std::min(xmin, double{k.x}), xmax = std::max(xmax, double{k.x});
    }
  if (zmax < zmin || xmax <= xmin) return a;
  // Normalised z (MediaPipe: about the scale of x / width) is small beside x in
  // pixels; z in pixels is of x's size. The cut: 2, or 2 % of x's range (a
  // signer near the camera has wrists at z -2 and more).
  if (std::max(std::fabs(zmin), std::fabs(zmax)) < std::max(2.0, 0.02 * (xmax - xmin)) && xmax - xmin > 4 &&
      d.width > 0)
    a.z_scale = d.width;
  a.use_z = (zmax - zmin) * a.z_scale >= 1e-3 * (xmax - xmin);  // flat (preprocessed) z is dropped
  return a;
}

Pt convert(const Keypoint& k, const Axes& a, float min_conf) {
  Pt p;
  p.ok = k.confidence > min_conf;
  p.conf = k.confidence;
  p.p = glm::dvec3(k.x / a.sx, -k.y / a.sy, a.use_z ? -k.z * a.z_scale : 0.0);
  return p;
}

void fill_body(const KeypointData& d, const KeypointComponent* c, const Axes& a, CanonicalSequence& s) {
  std::array<int, kBodyPointCount> idx;
  idx.fill(-1);
  for (std::size_t p = 0; p < kBodyPointCount; ++p)
    for (std::size_t i = 0; i < c->points.size() && idx[p] < 0; ++i)
      for (const auto& al : aliases(p))
        if (norm(c->points[i]) == al) idx[p] = static_cast<int>(i);
  for (std::size_t f = 0; f < s.frames.size(); ++f)
    for (std::size_t p = 0; p < kBodyPointCount; ++p)
      if (idx[p] >= 0)
        s.frames[f].body[p] =
            convert(d.at(f, c->first + static_cast<std::size_t>(idx[p])), a, kMinBodyConfidence);
}

void fill_hand(const KeypointData& d, const KeypointComponent* c, std::size_t side, CanonicalSequence& s) {
  if (!c || c->points.size() != 21) return;
  const Axes a = axes_for(d, c);
  s.hand_3d[side] = a.use_z;
  for (std::size_t f = 0; f < s.frames.size(); ++f) {
    auto& hand = s.frames[f].hand[side];
    std::array<float, 21> conf;
    for (std::size_t i = 0; i < 21; ++i) {
      hand[i] = convert(d.at(f, c->first + i), a, 0.0f);
      conf[i] = hand[i].conf;
    }
    // OpenPose writes a hand for every person, with confidences of 0.01-0.2 where
    // it found none: a hand whose median point is under kMinHandConfidence is a
    // guess, and missing (MediaPipe's hands are 1.0, MMPose's 0.6-0.7 in the median).
    std::nth_element(conf.begin(), conf.begin() + 10, conf.end());
    if (conf[10] < kMinHandConfidence)
      for (Pt& pt : hand) pt.ok = false;
  }
}

Pt mean(const Pt& a, const Pt& b) { return {0.5 * (a.p + b.p), a.ok && b.ok, std::min(a.conf, b.conf)}; }

void fill_face(const KeypointData& d, const KeypointComponent* c, bool mesh, CanonicalSequence& s) {
  if (!c) return;
  const Axes a = axes_for(d, c);
  std::array<int, 20> mesh_idx;
  mesh_idx.fill(-1);
  if (mesh)
    for (std::size_t k = 0; k < 20; ++k)
      for (std::size_t i = 0; i < c->points.size(); ++i)
        if (c->points[i] == std::to_string(kFace[k].mesh)) mesh_idx[k] = static_cast<int>(i);
  if (!mesh && c->points.size() < 68) return;
  for (std::size_t f = 0; f < s.frames.size(); ++f) {
    auto pt = [&](int i) { return convert(d.at(f, c->first + static_cast<std::size_t>(i)), a, 0.0f); };
    auto& face = s.frames[f].face;
    for (std::size_t k = 0; k < 20; ++k) {
      if (mesh) {
        face[k] = mesh_idx[k] >= 0 ? pt(mesh_idx[k]) : Pt{};
        continue;
      }
      if (kFace[k].ibug_a >= 0) {
        face[k] = mean(pt(kFace[k].ibug_a), pt(kFace[k].ibug_b));
        continue;
      }
      // Forehead (no iBUG point): above the brows by 0.6 of the nose length (27 -> 33).
      const Pt brows = mean(pt(19), pt(24)), root = pt(27), tip = pt(33);
      face[k] = {brows.p + 0.6 * (root.p - tip.p), brows.ok && root.ok && tip.ok,
                 std::min(brows.conf, root.conf)};
    }
  }
}

double median_shoulder_width(const KeypointData& d, const KeypointComponent* c, const Axes& a) {
  if (!c) return 0;
  CanonicalSequence tmp;
  tmp.frames.resize(d.frame_count());
  fill_body(d, c, a, tmp);
  std::vector<double> w;
  for (const auto& f : tmp.frames)
    if (f.body[kLShoulder].ok && f.body[kRShoulder].ok)
      w.push_back(glm::length(f.body[kLShoulder].p - f.body[kRShoulder].p));
  if (w.empty()) return 0;
  std::nth_element(w.begin(), w.begin() + static_cast<long>(w.size() / 2), w.end());
  return w[w.size() / 2];
}

// The signer's up in the picture (our X, Y: image right, image up) in one
// frame, from each cue it has: chin -> forehead (the face), and mid-shoulders
// -> nose or the eyes (the body), else mid-hips -> mid-shoulders. Two cues
// that disagree cancel out in the vote, so a face fitted to the wrong
// points cannot turn a body that stands upright.
std::vector<glm::dvec2> up_cues(const CanonicalFrame& f) {
  std::vector<glm::dvec2> cues;
  const auto& fc = f.face;  // 0 forehead, 1 chin
  if (fc[0].ok && fc[1].ok && glm::length(glm::dvec2(fc[0].p - fc[1].p)) > 0)
    cues.emplace_back(fc[0].p - fc[1].p);
  const auto& b = f.body;
  if (!b[kLShoulder].ok || !b[kRShoulder].ok) return cues;
  const glm::dvec3 sh = 0.5 * (b[kLShoulder].p + b[kRShoulder].p);
  // The head: the mean of the nose, eyes and ears seen (one wrong point moves it less).
  glm::dvec3 sum(0.0);
  int n = 0;
  for (const std::size_t k : {kNose, kLEye, kREye, kLEar, kREar})
    if (b[k].ok) sum += b[k].p, ++n;
  if (const glm::dvec3 head = sum / static_cast<double>(std::max(n, 1));
      n > 0 && glm::length(glm::dvec2(head - sh)) > 0) {
    cues.emplace_back(head - sh);
    return cues;
  }
  const Pt &lh = b[kLHip], &rh = b[kRHip];
  if (cues.empty() && lh.ok && rh.ok && lh.conf >= 0.5f && rh.conf >= 0.5f) {
    const glm::dvec2 up(sh - 0.5 * (lh.p + rh.p));
    if (glm::length(up) > 0) cues.push_back(up);
  }
  return cues;
}

// The picture turned clockwise by `quarters` quarter turns (X right, Y up).
glm::dvec3 turn_cw(const glm::dvec3& p, int quarters) {
  switch (quarters) {
    case 1:
      return {p.y, -p.x, p.z};
    case 2:
      return {-p.x, -p.y, p.z};
    case 3:
      return {-p.y, p.x, p.z};
    default:
      return p;
  }
}

}  // namespace

UprightTurn turn_upright(CanonicalSequence& seq, int requested_cw) {
  UprightTurn t;
  std::array<double, 4> votes{};
  for (const auto& f : seq.frames) {
    const auto cues = up_cues(f);
    if (cues.empty()) continue;
    ++t.cues;
    // Clockwise angle of the head from the picture's up, in quarters; each cue
    // half a vote when the frame has two.
    std::array<int, 4> frame_votes{};
    for (const auto& up : cues) {  // within 30 degrees of a quarter, else no vote
      const double a = std::atan2(up.x, up.y) / (std::acos(-1.0) / 2);
      if (std::fabs(a - std::round(a)) <= 1.0 / 3.0)
        ++frame_votes[static_cast<std::size_t>(((std::lround(a) % 4) + 4) % 4)];
    }
    for (std::size_t q = 0; q < 4; ++q)
      votes[q] += static_cast<double>(frame_votes[q]) / static_cast<double>(cues.size());
  }
  const auto best = static_cast<std::size_t>(std::max_element(votes.begin(), votes.end()) - votes.begin());
  t.head_quarter = static_cast<int>(best);
  t.votes = static_cast<std::size_t>(std::floor(votes[best]));
  int quarters = 0;
  if (requested_cw >= 0) {
    t.automatic = false;
    quarters = (requested_cw / 90) % 4;
  } else if (best != 0 && t.cues >= 3 && 10 * votes[best] >= 6 * static_cast<double>(t.cues)) {
    quarters = static_cast<int>((4 - best) % 4);
  }
  t.degrees_cw = quarters * 90;
  if (quarters == 0) return t;
  for (auto& f : seq.frames) {
    for (Pt& p : f.body) p.p = turn_cw(p.p, quarters);
    for (auto& h : f.hand)
      for (Pt& p : h) p.p = turn_cw(p.p, quarters);
    for (Pt& p : f.face) p.p = turn_cw(p.p, quarters);
  }
  return t;
}

int face_mesh_index(std::size_t k) { return k < 20 ? kFace[k].mesh : -1; }

PictureUnitsGuess picture_units(const KeypointData& d) {
  PictureUnitsGuess g;
  if (d.width != 0 || d.height != 0) return g;
  std::vector<float> extent;
  float xmin = 0, xmax = 0;
  for (const Keypoint& k : d.points) {
    if (!(k.confidence > 0)) continue;
    xmin = extent.empty() ? k.x : std::min(xmin, k.x), xmax = extent.empty() ? k.x : std::max(xmax, k.x);
    extent.push_back(std::max(std::fabs(k.x), std::fabs(k.y)));
  }
  if (extent.size() < 2 || !(xmax > xmin)) return g;
  std::sort(extent.begin(), extent.end());
  auto quantile = [&](double q) {
    return double(extent[static_cast<std::size_t>(q * double(extent.size() - 1))]);
  };
  g.median = quantile(0.5), g.p90 = quantile(0.9);
  constexpr double kNormalisedMedian = 1.05, kNormalisedP90 = 2.0, kPixelMedian = 4.0;
  g.units = g.median <= kNormalisedMedian && g.p90 <= kNormalisedP90 ? PictureUnits::Normalised
            : g.median > kPixelMedian                                ? PictureUnits::Pixels
                                                                     : PictureUnits::Doubtful;
  return g;
}

std::optional<double> estimate_aspect(const KeypointData& d, std::string* how) {
  // On a person facing the camera (measured on the real clips here with a
  // known canvas, upright ones): shoulder width / height of the shoulders over
  // the hips 0.68-0.86, median 0.72; over the eyes 1.36-1.73, median 1.5.
  constexpr double kOverHips = 0.72, kOverEyes = 1.5;
  const auto* body = first_of(d, {"POSE_LANDMARKS", "pose_keypoints_2d", "BODY"});
  if (!body) return std::nullopt;
  CanonicalSequence s;
  s.frames.resize(d.frame_count());
  fill_body(d, body, Axes{}, s);
  std::vector<double> hips, eyes;
  for (const auto& f : s.frames) {
    const auto& b = f.body;
    if (!b[kLShoulder].ok || !b[kRShoulder].ok) continue;
    const double width = std::fabs(b[kLShoulder].p.x - b[kRShoulder].p.x);
    const double sh = 0.5 * (b[kLShoulder].p.y + b[kRShoulder].p.y);
    if (b[kLHip].ok && b[kRHip].ok && b[kLHip].conf >= 0.5f && b[kRHip].conf >= 0.5f) {
      const double h = sh - 0.5 * (b[kLHip].p.y + b[kRHip].p.y);
      if (h > 0 && width > 0) hips.push_back(kOverHips * h / width);
    }
    if (b[kLEye].ok && b[kREye].ok) {
      const double h = 0.5 * (b[kLEye].p.y + b[kREye].p.y) - sh;
      if (h > 0 && width > 0) eyes.push_back(kOverEyes * h / width);
    }
  }
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  double log_sum = 0;
  int cues = 0;
  std::string used;
  if (!hips.empty()) log_sum += std::log(median(hips)), ++cues, used = "their height over the hips";
  if (!eyes.empty())
    log_sum += std::log(median(eyes)), ++cues,
        used += (used.empty() ? "" : " and ") + std::string("the eyes' height over them");
  if (cues == 0) return std::nullopt;
  double aspect = std::exp(log_sum / cues);
  for (const double common : {16.0 / 9, 4.0 / 3, 1.0, 3.0 / 4, 9.0 / 16})
    if (std::fabs(std::log(aspect / common)) < std::log(1.08)) aspect = common;
  if (how) *how = "from the body: the shoulders' width against " + used;
  return aspect;
}

core::Result<CanonicalSequence> canonicalize(const KeypointData& d) {
  CanonicalSequence s;
  const auto* image_body = first_of(d, {"POSE_LANDMARKS", "pose_keypoints_2d", "BODY"});
  const auto* world_body = d.find("POSE_WORLD_LANDMARKS");
  const auto* face = first_of(d, {"FACE_LANDMARKS", "face_keypoints_2d", "FACE"});
  const auto* lh = first_of(d, {"LEFT_HAND_LANDMARKS", "hand_left_keypoints_2d", "LEFT_HAND"});
  const auto* rh = first_of(d, {"RIGHT_HAND_LANDMARKS", "hand_right_keypoints_2d", "RIGHT_HAND"});
  if (!image_body && !lh && !rh)
    return core::Error(
        core::ErrorCode::Unsupported,
        "no known keypoint layout (want MediaPipe Holistic, OpenPose or COCO-WholeBody components)");
  const bool mesh = face && face->name == "FACE_LANDMARKS";
  // What the layout is, as the meta's `source` says: MediaPipe; OpenPose
  // BODY_25 with hands and face (137 points), BODY_25 alone, its COCO-18
  // model; COCO-WholeBody (MMPose, AlphaPose: 133), Halpe (136, 26) or the
  // 17 MS-COCO points alone. A part counts where its component has points.
  const auto has = [&d](const KeypointComponent* c) {  // seen in some frame (OpenPose writes empty arrays)
    if (c == nullptr) return false;
    for (std::size_t f = 0; f < d.frame_count(); ++f)
      for (std::size_t k = 0; k < c->points.size(); ++k)
        if (d.at(f, c->first + k).confidence > 0) return true;
    return false;
  };
  const std::size_t body_points = image_body ? image_body->points.size() : 0;
  const bool parts = has(face) || has(lh) || has(rh);
  // MediaPipe by its component names, with or without the face mesh (a face
  // the holistic model was not asked for still leaves a MediaPipe layout).
  const bool mediapipe = mesh || (image_body && image_body->name == "POSE_LANDMARKS") ||
                         (lh && lh->name == "LEFT_HAND_LANDMARKS") ||
                         (rh && rh->name == "RIGHT_HAND_LANDMARKS");
  if (mediapipe)
    s.layout = body_points > 0 && body_points < 33 ? "mediapipe-reduced" : "mediapipe-holistic";
  else if (image_body && image_body->name == "BODY")
    s.layout = body_points == 26   ? (parts ? "halpe-136" : "halpe-26")
               : parts             ? "coco-wholebody"
               : body_points == 17 ? "coco-17"
                                   : "coco-" + std::to_string(body_points);
  else if (body_points == 17)
    s.layout = parts ? "coco-17-hands-face" : "coco-17";
  else if (body_points == 18)
    s.layout = parts ? "openpose-coco18-hands-face" : "openpose-coco18";
  else
    s.layout = body_points == 25 && !parts ? "openpose-body25" : "openpose-137";
  s.frames.resize(d.frame_count());
  Axes body_axes = axes_for(d, image_body);
  const KeypointComponent* body = image_body;
  if (world_body && world_body->points.size() == 33 && d.dims >= 3) {
    body = world_body;
    body_axes = Axes{1, true, d.width ? double(d.width) : 1.0, d.height ? double(d.height) : 1.0};
    s.world = true;
  }
  s.body_3d = body_axes.use_z;
  if (body) fill_body(d, body, body_axes, s);
  fill_hand(d, lh, 0, s);
  fill_hand(d, rh, 1, s);
  fill_face(d, face, mesh, s);
  const double w = median_shoulder_width(d, image_body, Axes{});
  s.image_mm_per_unit = w > 0 ? kShoulderWidthMm / w : 1.0;
  return s;
}

}  // namespace signts::import::detail
