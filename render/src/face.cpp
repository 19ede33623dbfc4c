// SPDX-License-Identifier: MIT
// The head. Static parts (cranium, hair, ears, nose, upper jaw) follow the
// head bone; the features follow the 20 face points, which are children of
// the head and move with the expression: the brows are drawn through the
// brow points, each eye opens between its upper and lower lid points and
// spans its inner and outer corners, the lips run from mouth corner to
// mouth corner through the lip points, the dark mouth opening is the
// polygon inside them, and the jaw hangs from the chin point.
//
// Head frame: origin at the neck joint, +Y up, +Z out of the face, +X to
// the avatar's left; the face surface is at about z = 85 mm.
#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <iterator>

#include "avatar.hpp"

namespace signts::render {
namespace {

using codec::Bone;
namespace p = palette;

/// Face point indices (codec/src/skeleton.cpp, add_face order).
enum Face : std::size_t {
  kForehead = 16,
  kChin,
  kMouthLeft,
  kMouthRight,
  kLipUpperOuter,
  kLipLowerOuter,
  kLipUpperInner,
  kLipLowerInner,
  kEyeRightOuter,
  kEyeRightInner,
  kLidRightUpper,
  kLidRightLower,
  kEyeLeftOuter,
  kEyeLeftInner,
  kLidLeftUpper,
  kLidLeftLower,
  kBrowRightMid,
  kBrowRightInner,
  kBrowLeftMid,
  kBrowLeftInner,
};

/// Head cross-sections in the head frame: height y, front/back centre cz,
/// half-width rx, front and back depth. Fitted to the rest face points:
/// chin (0, 5, 78), lips z ~ 90, eyes z ~ 80, forehead (0, 150, 88).
struct HeadSection {
  float y, cz, rx, rz_front, rz_back;
};
constexpr HeadSection kHead[] = {
    {-14, 28, 22, 30, 24}, {-4, 22, 40, 52, 40},   {8, 17, 50, 62, 50},    {25, 13, 58, 72, 58},
    {45, 9, 64, 79, 68},   {70, 5, 70, 84, 80},    {95, 0, 75, 86, 88},    {120, -4, 78, 88, 94},
    {150, -8, 78, 95, 96}, {180, -12, 71, 88, 92}, {202, -15, 54, 66, 72}, {216, -18, 26, 32, 36},
    {221, -19, 4, 5, 5},
};

/// The skull and face surface; sections below the mouth follow the chin
/// point, so the jaw drops when the mouth opens.
void build_face_surface(std::span<const Bone> g, const Bone& h, Mesh& m) {
  const glm::mat3 ax = axes_of(h);
  const glm::vec3 chin_rest = at(h, codec::Skeleton::standard().rest[kChin].position);
  const glm::vec3 jaw = g[kChin].position - chin_rest;
  Ring rings[std::size(kHead)];
  for (std::size_t i = 0; i < std::size(kHead); ++i) {
    const HeadSection& s = kHead[i];
    const float w = std::clamp((60 - s.y) / 55, 0.0f, 1.0f);
    rings[i] = Ring{at(h, {0, s.y, s.cz}) + w * jaw, ax[0], ax[2], s.rx, s.rz_front, s.rz_back};
  }
  m.loft(rings, static_cast<int>(std::size(kHead)), 40, p::kSkin);
}

void build_skull(const Bone& h, Mesh& m) {
  const glm::mat3 ax = axes_of(h);
  m.ellipsoid(at(h, {0, 160, -14}), ax, {83, 74, 92}, p::kHair);        // hairline at y ~ 178
  m.ellipsoid(at(h, {0, 130, -40}), ax, {80, 85, 72}, p::kHair);        // back of the head
  m.capsule(at(h, {0, 110, 85}), at(h, {0, 82, 100}), 6, 8, p::kSkin);  // nose bridge
  m.ellipsoid(at(h, {0, 78, 101}), ax, {11, 10, 10}, p::kSkin);         // nose tip
  for (float side : {-1.0f, 1.0f}) {
    m.ellipsoid(at(h, {side * 10, 76, 92}), ax, {6, 5, 6}, p::kSkin);      // nostril wing
    m.ellipsoid(at(h, {side * 78, 108, -10}), ax, {9, 25, 15}, p::kSkin);  // ear
  }
}

void build_eye(std::span<const Bone> g, const Bone& h, std::size_t outer, Mesh& m) {
  const glm::mat3 ax = axes_of(h);
  const glm::vec3 o = g[outer].position, i = g[outer + 1].position;
  const glm::vec3 up = g[outer + 2].position, low = g[outer + 3].position;
  const glm::vec3 corner_mid = 0.5f * (o + i);
  const float half_width = 0.5f * glm::length(o - i);
  const float half_open = std::max(0.8f, 0.5f * glm::dot(up - low, ax[1]));
  // Centre between the lids vertically, between the corners across.
  const glm::vec3 centre = corner_mid + ax[1] * (glm::dot(0.5f * (up + low) - corner_mid, ax[1]));
  m.ellipsoid(centre, ax, {half_width, half_open, 5}, p::kEyeWhite);
  const float iris = std::min(5.5f, half_open);
  m.ellipsoid(centre + ax[2] * 3.4f, ax, {5.5f, iris, 3}, p::kIris);
  m.ellipsoid(centre + ax[2] * 5.0f, ax, {2.4f, std::min(2.4f, half_open), 1.8f}, p::kBrow);  // pupil
  const glm::vec3 lash = ax[2] * 1.5f;
  m.capsule(o + lash, up + lash, 1.3f, 1.8f, p::kBrow);  // upper lid line
  m.capsule(up + lash, i + lash, 1.8f, 1.3f, p::kBrow);
}

void build_brow(std::span<const Bone> g, const Bone& h, std::size_t mid, Mesh& m) {
  const glm::vec3 md = g[mid].position, in = g[mid + 1].position;
  const glm::vec3 out = md + 0.8f * (md - in) - axes_of(h)[1] * 4.0f - axes_of(h)[2] * 4.0f;
  m.capsule(in, md, 3.4f, 3.8f, p::kBrow);
  m.capsule(md, out, 3.8f, 2.2f, p::kBrow);
}

/// A lip: capsules along the parabola from corner `a` through `mid` to
/// corner `b`, thickest in the middle.
void lip(glm::vec3 a, glm::vec3 mid, glm::vec3 b, float r_corner, float r_mid, Mesh& m) {
  constexpr int kSegments = 6;
  const glm::vec3 control = 2.0f * mid - 0.5f * (a + b);  // the curve passes through mid at t = 0.5
  glm::vec3 prev = a;
  float prev_r = r_corner;
  for (int k = 1; k <= kSegments; ++k) {
    const float t = static_cast<float>(k) / kSegments;
    const glm::vec3 q = (1 - t) * (1 - t) * a + 2 * t * (1 - t) * control + t * t * b;
    const float r = r_corner + (r_mid - r_corner) * std::sin(3.14159265f * t);
    m.capsule(prev, q, prev_r, r, p::kLips);
    prev = q;
    prev_r = r;
  }
}

void build_mouth(std::span<const Bone> g, const Bone& h, Mesh& m) {
  const glm::mat3 ax = axes_of(h);
  const glm::vec3 left = g[kMouthLeft].position, right = g[kMouthRight].position;
  const glm::vec3 up_in = g[kLipUpperInner].position, low_in = g[kLipLowerInner].position;
  const glm::vec3 upper = 0.5f * (g[kLipUpperOuter].position + up_in);
  const glm::vec3 lower = 0.5f * (g[kLipLowerOuter].position + low_in);
  const glm::vec3 back = -ax[2] * 1.5f;
  const glm::vec3 hole[4] = {left + back, up_in + back, right + back, low_in + back};  // CCW from the front
  m.polygon(hole, 4, ax[2], p::kMouth);
  lip(left, upper, right, 2.4f, 4.4f, m);
  lip(left, lower, right, 2.6f, 5.2f, m);
}

}  // namespace

void build_head(std::span<const Bone> global, Mesh& mesh) {
  const Bone& h = global[5];
  build_face_surface(global, h, mesh);
  build_skull(h, mesh);
  build_eye(global, h, kEyeRightOuter, mesh);
  build_eye(global, h, kEyeLeftOuter, mesh);
  build_brow(global, h, kBrowRightMid, mesh);
  build_brow(global, h, kBrowLeftMid, mesh);
  build_mouth(global, h, mesh);
}

}  // namespace signts::render
