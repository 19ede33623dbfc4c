// SPDX-License-Identifier: MIT
#pragma once
// Triangle soup built on the CPU each frame from a few primitives
// (ellipsoids, tapered capsules, flat polygons), drawn with one
// glDrawElements call. Vectors keep their capacity, so memory is constant.
#include <cstdint>
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>
#include <vector>

namespace signts::render {

struct Rgb {
  std::uint8_t r, g, b;
};

/// Interleaved vertex as glVertexPointer / glNormalPointer / glColorPointer read it.
struct Vertex {
  float pos[3];
  float normal[3];
  std::uint8_t rgba[4];
};

/// One cross-section of a loft: an ellipse around `centre` in the plane of
/// `x_axis` and `z_axis` (unit, orthogonal), with semi-axis `rx` along X and
/// `rz_front` / `rz_back` along +Z / -Z (an egg-shaped section).
struct Ring {
  glm::vec3 centre;
  glm::vec3 x_axis;
  glm::vec3 z_axis;
  float rx, rz_front, rz_back;
};

class Mesh {
 public:
  void clear();
  /// Ellipsoid with semi-axes `radii` along the columns of the rotation `axes`.
  void ellipsoid(glm::vec3 centre, const glm::mat3& axes, glm::vec3 radii, Rgb colour);
  void sphere(glm::vec3 centre, float radius, Rgb colour);
  /// The cone tangent to spheres (p0, r0) and (p1, r1), without the spheres.
  void frustum(glm::vec3 p0, glm::vec3 p1, float r0, float r1, Rgb colour);
  /// frustum() plus both end spheres: a smooth tapered capsule.
  void capsule(glm::vec3 p0, glm::vec3 p1, float r0, float r1, Rgb colour);
  /// A smooth surface through `count` rings (torso, head); normals come from
  /// the surface itself. The ends stay open: make the end rings small.
  void loft(const Ring* rings, int count, int segments, Rgb colour);
  /// A flat convex polygon facing `normal` (fan from the first point).
  void polygon(const glm::vec3* points, int count, glm::vec3 normal, Rgb colour);

  const std::vector<Vertex>& vertices() const { return vertices_; }
  const std::vector<std::uint32_t>& indices() const { return indices_; }
  std::size_t triangle_count() const { return indices_.size() / 3; }

 private:
  std::uint32_t add_vertex(glm::vec3 p, glm::vec3 n, Rgb c);
  std::vector<Vertex> vertices_;
  std::vector<std::uint32_t> indices_;
};

}  // namespace signts::render
