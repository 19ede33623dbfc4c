// SPDX-License-Identifier: MIT
#include "mesh.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <glm/geometric.hpp>

namespace signts::render {
namespace {

constexpr float kPi = 3.14159265358979f;

/// Unit-sphere directions on a latitude/longitude grid of (stacks + 1) rings
/// of (slices + 1) points; the seam is duplicated so indexing stays regular.
struct SphereTable {
  int slices = 0, stacks = 0;
  std::vector<glm::vec3> dirs;
};

SphereTable make_table(int slices, int stacks) {
  SphereTable t{slices, stacks, {}};
  for (int i = 0; i <= stacks; ++i) {
    const float phi = kPi * static_cast<float>(i) / static_cast<float>(stacks);  // 0 at +Z pole
    for (int j = 0; j <= slices; ++j) {
      const float th = 2 * kPi * static_cast<float>(j) / static_cast<float>(slices);
      t.dirs.emplace_back(std::sin(phi) * std::cos(th), std::sin(phi) * std::sin(th), std::cos(phi));
    }
  }
  return t;
}

/// Coarser grids for smaller radii (mm): a 9 mm finger needs far fewer
/// triangles than a 100 mm head to look round at broadcast sizes.
const SphereTable& table_for(float radius) {
  static const std::array<SphereTable, 4> kTables = {make_table(10, 6), make_table(14, 8), make_table(22, 14),
                                                     make_table(36, 24)};
  if (radius >= 60) return kTables[3];
  if (radius >= 24) return kTables[2];
  if (radius >= 9) return kTables[1];
  return kTables[0];
}

int ring_segments(float radius) { return radius >= 30 ? 24 : radius >= 12 ? 16 : 12; }

/// Two unit vectors perpendicular to unit `a` and to each other.
void basis(glm::vec3 a, glm::vec3& e1, glm::vec3& e2) {
  const glm::vec3 h = std::abs(a.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
  e1 = glm::normalize(glm::cross(a, h));
  e2 = glm::cross(a, e1);
}

}  // namespace

void Mesh::clear() {
  vertices_.clear();
  indices_.clear();
}

std::uint32_t Mesh::add_vertex(glm::vec3 p, glm::vec3 n, Rgb c) {
  vertices_.push_back(Vertex{{p.x, p.y, p.z}, {n.x, n.y, n.z}, {c.r, c.g, c.b, 255}});
  return static_cast<std::uint32_t>(vertices_.size() - 1);
}

void Mesh::ellipsoid(glm::vec3 centre, const glm::mat3& axes, glm::vec3 radii, Rgb colour) {
  const SphereTable& t = table_for(std::max(radii.x, std::max(radii.y, radii.z)));
  const auto base = static_cast<std::uint32_t>(vertices_.size());
  const glm::vec3 inv = 1.0f / radii;
  for (const glm::vec3& u : t.dirs)  // normal of an ellipsoid: axes * (u / radii)
    add_vertex(centre + axes * (u * radii), glm::normalize(axes * (u * inv)), colour);
  const auto row = static_cast<std::uint32_t>(t.slices + 1);
  for (int i = 0; i < t.stacks; ++i)
    for (int j = 0; j < t.slices; ++j) {
      const std::uint32_t a = base + static_cast<std::uint32_t>(i) * row + static_cast<std::uint32_t>(j);
      indices_.insert(indices_.end(), {a, a + row, a + 1, a + 1, a + row, a + row + 1});
    }
}

void Mesh::sphere(glm::vec3 centre, float radius, Rgb colour) {
  ellipsoid(centre, glm::mat3(1), glm::vec3(radius), colour);
}

void Mesh::frustum(glm::vec3 p0, glm::vec3 p1, float r0, float r1, Rgb colour) {
  const glm::vec3 d = p1 - p0;
  const float len = glm::length(d);
  if (len <= std::abs(r0 - r1) + 1e-3f) return;  // one sphere contains the other
  const glm::vec3 a = d / len;
  glm::vec3 e1, e2;
  basis(a, e1, e2);
  // The tangent cone touches each sphere where the normal leans toward the
  // thinner end by phi, sin(phi) = (r0 - r1) / len.
  const float s = (r0 - r1) / len, c = std::sqrt(1 - s * s);
  const int n = ring_segments(std::max(r0, r1));
  const auto base = static_cast<std::uint32_t>(vertices_.size());
  for (int j = 0; j <= n; ++j) {
    const float th = 2 * kPi * static_cast<float>(j) / static_cast<float>(n);
    const glm::vec3 radial = std::cos(th) * e1 + std::sin(th) * e2;
    const glm::vec3 normal = radial * c + a * s;
    add_vertex(p0 + normal * r0, normal, colour);
    add_vertex(p1 + normal * r1, normal, colour);
  }
  for (int j = 0; j < n; ++j) {
    const std::uint32_t k = base + 2 * static_cast<std::uint32_t>(j);
    indices_.insert(indices_.end(), {k, k + 2, k + 1, k + 1, k + 2, k + 3});
  }
}

void Mesh::capsule(glm::vec3 p0, glm::vec3 p1, float r0, float r1, Rgb colour) {
  frustum(p0, p1, r0, r1, colour);
  sphere(p0, r0, colour);
  sphere(p1, r1, colour);
}

void Mesh::loft(const Ring* rings, int count, int segments, Rgb colour) {
  if (count < 2 || segments < 3) return;
  const auto base = static_cast<std::uint32_t>(vertices_.size());
  const auto row = static_cast<std::uint32_t>(segments);
  for (int i = 0; i < count; ++i) {
    const Ring& r = rings[i];
    for (int j = 0; j < segments; ++j) {
      const float th = 2 * kPi * static_cast<float>(j) / static_cast<float>(segments);
      const float s = std::sin(th);
      add_vertex(
          r.centre + r.x_axis * (r.rx * std::cos(th)) + r.z_axis * (s * (s > 0 ? r.rz_front : r.rz_back)),
          glm::vec3(0), colour);
    }
  }
  // Normal from the surface: across (around the ring) x along (ring to ring),
  // with one-sided differences at the end rings; flipped to face outward.
  auto p = [&](int i, int j) {
    const Vertex& v = vertices_[base + static_cast<std::uint32_t>(i) * row +
                                static_cast<std::uint32_t>((j + segments) % segments)];
    return glm::vec3(v.pos[0], v.pos[1], v.pos[2]);
  };
  for (int i = 0; i < count; ++i)
    for (int j = 0; j < segments; ++j) {
      const glm::vec3 around = p(i, j + 1) - p(i, j - 1);
      const glm::vec3 along = p(std::min(i + 1, count - 1), j) - p(std::max(i - 1, 0), j);
      glm::vec3 n = glm::cross(along, around);
      if (glm::dot(n, p(i, j) - rings[i].centre) < 0) n = -n;
      const float len = glm::length(n);
      n = len > 1e-9f ? n / len : glm::vec3(0, 1, 0);
      float* dst =
          vertices_[base + static_cast<std::uint32_t>(i) * row + static_cast<std::uint32_t>(j)].normal;
      dst[0] = n.x, dst[1] = n.y, dst[2] = n.z;
    }
  for (std::uint32_t i = 0; i + 1 < static_cast<std::uint32_t>(count); ++i)
    for (std::uint32_t j = 0; j < row; ++j) {
      const std::uint32_t a = base + i * row + j, b = base + i * row + (j + 1) % row;
      indices_.insert(indices_.end(), {a, a + row, b, b, a + row, b + row});
    }
}

void Mesh::polygon(const glm::vec3* points, int count, glm::vec3 normal, Rgb colour) {
  if (count < 3) return;
  const auto base = static_cast<std::uint32_t>(vertices_.size());
  for (int i = 0; i < count; ++i) add_vertex(points[i], normal, colour);
  for (int i = 1; i + 1 < count; ++i)
    indices_.insert(indices_.end(),
                    {base, base + static_cast<std::uint32_t>(i), base + static_cast<std::uint32_t>(i) + 1});
}

}  // namespace signts::render
