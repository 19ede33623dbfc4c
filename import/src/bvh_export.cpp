// SPDX-License-Identifier: MIT
// BVH export of our 78-bone skeleton (docs/format/import.md §BVH export).
//
// READ ME FIRST: zero rotations in the written file = our rest pose, with
// every joint frame aligned to object space. OFFSET = rest joint position
// relative to the parent joint in object space (mm). A joint's rotation
// channels hold D_parentᵀ·D_b with D_b = G_b·O_bᵀ (its global rotation relative
// to its rest global rotation O_b), as Z, X, Y Euler angles in degrees
// (R = Rz·Rx·Ry). Position channels (root, and joints whose position moves)
// hold O_parent·p (the local position in the parent's rest-aligned frame).
#include <cmath>
#include <cstdio>
#include <glm/matrix.hpp>

#include "frame_math.hpp"
#include "signts/core/file.hpp"
#include "signts/import/bvh.hpp"

namespace signts::import {
namespace {

using detail::GlobalPose;

constexpr double kDeg = 180.0 / 3.14159265358979323846;

struct ExportPlan {
  std::vector<std::vector<std::size_t>> children;
  std::vector<std::size_t> order;  // depth-first
  std::vector<bool> moving;        // gets position channels
  GlobalPose rest;
};

void visit(ExportPlan& p, std::size_t b) {
  p.order.push_back(b);
  for (std::size_t c : p.children[b]) visit(p, c);
}

ExportPlan make_plan(const codec::Clip& clip) {
  const codec::Skeleton& sk = clip.skeleton;
  ExportPlan p;
  p.children.resize(sk.size());
  p.moving.assign(sk.size(), false);
  for (std::size_t b = 0; b < sk.size(); ++b)
    if (sk.bones[b].parent >= 0) p.children[static_cast<std::size_t>(sk.bones[b].parent)].push_back(b);
  for (std::size_t b = 0; b < sk.size(); ++b)
    if (sk.bones[b].parent < 0) visit(p, b);
  for (const auto& f : clip.frames)
    for (std::size_t b = 0; b < sk.size() && b < f.bones.size(); ++b)
      if (glm::length(f.bones[b].position - sk.rest[b].position) > 1e-4f || sk.bones[b].parent < 0)
        p.moving[b] = true;
  p.rest = detail::global_pose(sk, sk.rest);
  return p;
}

std::string fmt3(const glm::dvec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.6f %.6f %.6f", v.x, v.y, v.z);
  return buf;
}

void write_joint(std::string& out, const codec::Clip& clip, const ExportPlan& p, std::size_t b, int depth) {
  const codec::Skeleton& sk = clip.skeleton;
  const std::string ind(static_cast<std::size_t>(depth), '\t');
  const int parent = sk.bones[b].parent;
  out += ind + (parent < 0 ? "ROOT " : "JOINT ") + sk.bones[b].name + "\n" + ind + "{\n";
  const glm::dvec3 off = parent < 0 ? p.rest.position[b]
                                    : p.rest.position[b] - p.rest.position[static_cast<std::size_t>(parent)];
  out += ind + "\tOFFSET " + fmt3(off) + "\n";
  out += ind + (p.moving[b] ? "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                            : "\tCHANNELS 3 Zrotation Xrotation Yrotation\n");
  for (std::size_t c : p.children[b]) write_joint(out, clip, p, c, depth + 1);
  if (p.children[b].empty()) {
    const glm::dvec3 tip = p.rest.rotation[b] * glm::dvec3(0, sk.rest[b].length, 0);
    out += ind + "\tEnd Site\n" + ind + "\t{\n" + ind + "\t\tOFFSET " + fmt3(tip) + "\n" + ind + "\t}\n";
  }
  out += ind + "}\n";
}

// R = Rz(a)·Rx(b)·Ry(c); r(i, j) = row i, column j. Returns degrees (a, b, c).
glm::dvec3 euler_zxy(const glm::dmat3& m) {
  auto r = [&m](int i, int j) { return m[j][i]; };
  const double cb = std::hypot(r(2, 0), r(2, 2));
  const double b = std::atan2(r(2, 1), cb);
  if (cb < 1e-9)
    return glm::dvec3(std::atan2(r(1, 0), r(0, 0)), b, 0.0) * kDeg;  // gimbal lock: put it all in Z
  return glm::dvec3(std::atan2(-r(0, 1), r(1, 1)), b, std::atan2(-r(2, 0), r(2, 2))) * kDeg;
}

void write_frame(std::string& out, const codec::Clip& clip, const ExportPlan& p, const codec::Frame& frame) {
  const codec::Skeleton& sk = clip.skeleton;
  const GlobalPose g = detail::global_pose(sk, frame.bones);
  char buf[160];
  for (std::size_t i = 0; i < p.order.size(); ++i) {
    const std::size_t b = p.order[i];
    const int parent = sk.bones[b].parent;
    const glm::dmat3 d = g.rotation[b] * glm::transpose(p.rest.rotation[b]);
    glm::dmat3 local = d;
    if (parent >= 0) {
      const auto pu = static_cast<std::size_t>(parent);
      local = glm::transpose(g.rotation[pu] * glm::transpose(p.rest.rotation[pu])) * d;
    }
    if (p.moving[b]) {
      const glm::dvec3 pos = parent < 0 ? glm::dvec3(frame.bones[b].position)
                                        : p.rest.rotation[static_cast<std::size_t>(parent)] *
                                              glm::dvec3(frame.bones[b].position);
      std::snprintf(buf, sizeof buf, "%.9g %.9g %.9g ", pos.x, pos.y, pos.z);
      out += buf;
    }
    const glm::dvec3 e = euler_zxy(local);
    std::snprintf(buf, sizeof buf, "%.9g %.9g %.9g", e.x, e.y, e.z);
    out += buf;
    out += i + 1 < p.order.size() ? " " : "\n";
  }
}

}  // namespace

std::string format_bvh(const codec::Clip& clip) {
  const ExportPlan p = make_plan(clip);
  std::string out = "HIERARCHY\n";
  for (std::size_t b = 0; b < clip.skeleton.size(); ++b)
    if (clip.skeleton.bones[b].parent < 0) write_joint(out, clip, p, b, 0);
  char buf[96];
  std::snprintf(buf, sizeof buf, "MOTION\nFrames: %zu\nFrame Time: %.9g\n", clip.frames.size(),
                1.0 / clip.rate.fps());
  out += buf;
  for (const auto& f : clip.frames) write_frame(out, clip, p, f);
  return out;
}

core::Result<void> export_bvh(const codec::Clip& clip, const std::string& path) {
  if (!clip.rate.valid())
    return core::Error(core::ErrorCode::InvalidArgument, "clip has no valid frame rate");
  for (const auto& f : clip.frames)
    if (f.bones.size() != clip.skeleton.size())
      return core::Error(core::ErrorCode::InvalidArgument, "frame bone count does not match the skeleton");
  return core::write_text_atomic(path, format_bvh(clip));
}

}  // namespace signts::import
