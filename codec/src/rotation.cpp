// SPDX-License-Identifier: MIT
#include "signts/codec/rotation.hpp"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

namespace signts::codec {
namespace {

float orthonormality_error(const glm::mat3& m) {
  // The six distinct entries of M^T M against the identity.
  const float e0 = std::fabs(glm::dot(m[0], m[0]) - 1.0f), e1 = std::fabs(glm::dot(m[1], m[1]) - 1.0f);
  const float e2 = std::fabs(glm::dot(m[2], m[2]) - 1.0f), e3 = std::fabs(glm::dot(m[0], m[1]));
  const float e4 = std::fabs(glm::dot(m[0], m[2])), e5 = std::fabs(glm::dot(m[1], m[2]));
  return std::max(std::max(std::max(e0, e1), std::max(e2, e3)), std::max(e4, e5));
}

bool usable(const glm::vec3& v) { return std::isfinite(v.x + v.y + v.z) && glm::dot(v, v) > 1e-12f; }

// Gram-Schmidt from the most trustworthy axes: Y' first (the bone direction), then X'.
glm::mat3 gram_schmidt(const glm::mat3& m) {
  glm::vec3 x = m[0], y = m[1], z = m[2];
  if (!usable(y)) y = usable(x) && usable(z) ? glm::cross(z, x) : glm::vec3(0, 1, 0);
  if (!usable(y)) y = {0, 1, 0};
  y = glm::normalize(y);
  x = usable(x) ? x - glm::dot(x, y) * y : glm::vec3(0);
  if (!usable(x)) x = usable(z) ? glm::cross(y, z) : glm::vec3(0);
  if (!usable(x)) x = std::fabs(y.x) < 0.9f ? glm::vec3(1, 0, 0) - y.x * y : glm::vec3(0, 0, 1) - y.z * y;
  x = glm::normalize(x);
  return glm::mat3(x, y, glm::cross(x, y));
}

}  // namespace

glm::mat3 orthonormalize(const glm::mat3& in) {
  // Orthonormal and right-handed (Z' on the side of X' x Y'): nothing to do.
  if (orthonormality_error(in) <= 1e-5f && glm::dot(glm::cross(in[0], in[1]), in[2]) > 0) return in;
  glm::mat3 m = in;
  const float det = glm::determinant(m);
  if (!std::isfinite(det) || std::fabs(det) < 1e-6f) return gram_schmidt(m);
  if (det < 0) m[2] = -m[2];      // a reflection: keep X', Y', flip Z'
  for (int i = 0; i < 20; ++i) {  // Higham: M <- (M + M^-T) / 2, converges quadratically
    const glm::mat3 next = 0.5f * (m + glm::transpose(glm::inverse(m)));
    m = next;
    if (orthonormality_error(m) < 1e-7f) break;
  }
  if (orthonormality_error(m) > 1e-4f || glm::determinant(m) <= 0) return gram_schmidt(in);
  return m;
}

glm::quat canonical(glm::quat q) {
  bool flip = q.w < 0;
  if (q.w == 0) flip = q.x < 0 || (q.x == 0 && (q.y < 0 || (q.y == 0 && q.z < 0)));
  return flip ? glm::quat(-q.w, -q.x, -q.y, -q.z) : q;
}

glm::quat quat_from_matrix(const glm::mat3& in) {
  const glm::mat3 m = orthonormalize(in);
  // m[c][r]: column c, row r. Shepperd 1978: choose the largest of 4w^2, 4x^2, 4y^2, 4z^2.
  const float t = m[0][0] + m[1][1] + m[2][2];
  glm::quat q;
  if (t >= m[0][0] && t >= m[1][1] && t >= m[2][2]) {
    const float s = std::sqrt(1.0f + t) * 2.0f;  // s = 4w
    q = glm::quat(0.25f * s, (m[1][2] - m[2][1]) / s, (m[2][0] - m[0][2]) / s, (m[0][1] - m[1][0]) / s);
  } else if (m[0][0] >= m[1][1] && m[0][0] >= m[2][2]) {
    const float s = std::sqrt(1.0f + m[0][0] - m[1][1] - m[2][2]) * 2.0f;  // s = 4x
    q = glm::quat((m[1][2] - m[2][1]) / s, 0.25f * s, (m[1][0] + m[0][1]) / s, (m[2][0] + m[0][2]) / s);
  } else if (m[1][1] >= m[2][2]) {
    const float s = std::sqrt(1.0f + m[1][1] - m[0][0] - m[2][2]) * 2.0f;  // s = 4y
    q = glm::quat((m[2][0] - m[0][2]) / s, (m[1][0] + m[0][1]) / s, 0.25f * s, (m[2][1] + m[1][2]) / s);
  } else {
    const float s = std::sqrt(1.0f + m[2][2] - m[0][0] - m[1][1]) * 2.0f;  // s = 4z
    q = glm::quat((m[0][1] - m[1][0]) / s, (m[2][0] + m[0][2]) / s, (m[2][1] + m[1][2]) / s, 0.25f * s);
  }
  return canonical(glm::normalize(q));
}

glm::mat3 matrix_from_quat(glm::quat q) {
  const float n = glm::dot(q, q);
  if (!(n > 1e-20f) || !std::isfinite(n)) return glm::mat3(1.0f);
  return glm::mat3_cast(q * (1.0f / std::sqrt(n)));
}

double angle_between_deg(const glm::quat& a, const glm::quat& b) {
  // In double, and by atan2 of the difference and the sum of the aligned unit
  // quaternions, so identical rotations give exactly 0 and small angles keep
  // their precision (acos of a dot product loses it near 1).
  const double qa[4] = {a.w, a.x, a.y, a.z}, qb[4] = {b.w, b.x, b.y, b.z};
  double na = 0, nb = 0, dot = 0;
  for (int i = 0; i < 4; ++i) {
    na += qa[i] * qa[i];
    nb += qb[i] * qb[i];
    dot += qa[i] * qb[i];
  }
  if (na == 0 || nb == 0) return 180.0;
  na = std::sqrt(na);
  nb = std::sqrt(nb);
  const double sign = dot < 0 ? -1.0 : 1.0;
  double diff = 0, sum = 0;
  for (int i = 0; i < 4; ++i) {
    const double x = qa[i] / na, y = sign * qb[i] / nb;
    diff += (x - y) * (x - y);
    sum += (x + y) * (x + y);
  }
  return 4.0 * std::atan2(std::sqrt(diff), std::sqrt(sum)) * 180.0 / 3.14159265358979323846;
}

}  // namespace signts::codec
