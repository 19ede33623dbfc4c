// SPDX-License-Identifier: MIT
// Gap filling, One Euro smoothing and resampling on a Clip's local bone values
// (docs/format/import.md §Missing data, §Smoothing, §Resampling).
#include "signts/import/clip_filters.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/gtc/quaternion.hpp>
#include <numeric>

#include "frame_math.hpp"

namespace signts::import {
namespace {

using codec::Bone;

constexpr double kPi = 3.14159265358979323846;

glm::dquat slerp_short(glm::dquat a, glm::dquat b, double t) {
  if (glm::dot(a, b) < 0) b = -b;
  return glm::normalize(glm::slerp(a, b, t));
}

// Bone between a and b (rotation slerp, position lerp); length from a.
Bone blend(const Bone& a, const Bone& b, double t) {
  Bone out = a;
  detail::set_axes(out, glm::dmat3(glm::mat3_cast(slerp_short(detail::quat_of(a), detail::quat_of(b), t))));
  out.position = a.position + static_cast<float>(t) * (b.position - a.position);
  return out;
}

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

// One gap [a, b] of unit `u` (frames a..b missing); prev = a - 1, next = b + 1 when they exist.
void fill_run(codec::Clip& clip, const FitUnit& u, std::size_t a, std::size_t b, const GapPolicy& policy) {
  const double fps = clip.rate.fps();
  const bool has_prev = a > 0, has_next = b + 1 < clip.frames.size();
  const double len = static_cast<double>(b - a + 1);
  const double hold = policy.hold_s * fps, ease = std::max(1.0, policy.ease_s * fps);
  for (std::size_t f = a; f <= b; ++f) {
    const double k = static_cast<double>(f - a);
    for (std::size_t bone : u.bones) {
      const Bone& rest = clip.skeleton.rest[bone];
      Bone& out = clip.frames[f].bones[bone];
      if (has_prev && has_next && len <= policy.bridge_s * fps) {
        out = blend(clip.frames[a - 1].bones[bone], clip.frames[b + 1].bones[bone], (k + 1) / (len + 1));
        continue;
      }
      Bone v = rest;
      if (has_prev) v = blend(rest, clip.frames[a - 1].bones[bone], 1.0 - smoothstep((k - hold) / ease));
      if (has_next)
        v = blend(v, clip.frames[b + 1].bones[bone], 1.0 - smoothstep((static_cast<double>(b - f)) / ease));
      v.length = rest.length;
      out = v;
    }
  }
}

}  // namespace

void fill_gaps(codec::Clip& clip, const std::vector<FitUnit>& units, const GapPolicy& policy) {
  const std::size_t n = clip.frames.size();
  for (const FitUnit& u : units) {
    std::size_t f = 0;
    while (f < n) {
      if (f < u.present.size() && u.present[f]) {
        ++f;
        continue;
      }
      std::size_t e = f;
      while (e + 1 < n && !(e + 1 < u.present.size() && u.present[e + 1])) ++e;
      fill_run(clip, u, f, e, policy);
      f = e + 1;
    }
  }
}

std::string SmoothingOptions::describe() const {
  if (!enabled) return "none";
  char buf[128];
  std::snprintf(buf, sizeof buf, "one-euro mincutoff=%g beta=%g dcutoff=%g (bone rotations and positions)",
                min_cutoff_hz, beta, d_cutoff_hz);
  return buf;
}

core::Result<SmoothingOptions> parse_smoothing(const std::string& text) {
  SmoothingOptions o;
  if (text == "none" || text.empty()) return o;
  if (!text.starts_with("one-euro"))
    return core::Error(core::ErrorCode::InvalidArgument,
                       "smoothing '" + text + "' (want none or one-euro[:MINCUTOFF,BETA])");
  o.enabled = true;
  if (text.size() == 8) return o;
  double mc = 0, beta = 0;
  char tail = 0;
  if (text[8] != ':' || std::sscanf(text.c_str() + 9, "%lf,%lf%c", &mc, &beta, &tail) != 2 ||
      !(mc > 0 && mc < 1000) || !(beta >= 0 && beta < 100))
    return core::Error(
        core::ErrorCode::InvalidArgument,
        "smoothing '" + text +
            "' (want one-euro:MINCUTOFF,BETA with MINCUTOFF in (0, 1000) Hz, BETA in [0, 100))");
  o.min_cutoff_hz = mc;
  o.beta = beta;
  return o;
}

namespace {

double alpha(double cutoff_hz, double dt) {
  const double tau = 1.0 / (2 * kPi * cutoff_hz);
  return 1.0 / (1.0 + tau / dt);
}

// One Euro over one bone: x_hat = lerp(x_hat, x, alpha(mincutoff + beta·|dx|)).
void smooth_bone(codec::Clip& clip, std::size_t bone, const SmoothingOptions& o, double dt) {
  glm::dquat q_hat = detail::quat_of(clip.frames[0].bones[bone]);
  glm::dvec3 p_hat(clip.frames[0].bones[bone].position);
  double speed_hat = 0;
  for (std::size_t f = 1; f < clip.frames.size(); ++f) {
    Bone& b = clip.frames[f].bones[bone];
    glm::dquat q = detail::quat_of(b);
    if (glm::dot(q, q_hat) < 0) q = -q;
    const glm::dvec3 p(b.position);
    const double ang = 2 * std::acos(std::min(1.0, std::fabs(glm::dot(q, q_hat))));
    const double speed = ang / dt * 100.0 + glm::length(p - p_hat) / dt;  // 1 rad/s counts as 100 mm/s
    speed_hat += alpha(o.d_cutoff_hz, dt) * (speed - speed_hat);
    const double a = alpha(o.min_cutoff_hz + o.beta * speed_hat, dt);
    q_hat = glm::normalize(q_hat + a * (q - q_hat));
    p_hat += a * (p - p_hat);
    detail::set_axes(b, glm::dmat3(glm::mat3_cast(q_hat)));
    b.position = glm::vec3(p_hat);
  }
}

}  // namespace

void smooth_one_euro(codec::Clip& clip, const SmoothingOptions& o) {
  if (!o.enabled || clip.frames.size() < 2 || !clip.rate.valid()) return;
  const double dt = 1.0 / clip.rate.fps();
  for (std::size_t b = 0; b < clip.skeleton.size(); ++b) smooth_bone(clip, b, o, dt);
}

ContinuityCounts limit_rotation_steps(codec::Clip& clip, double max_deg) {
  const auto step_deg = [](const glm::dquat& a, const glm::dquat& b) {
    return 2 * std::acos(std::min(1.0, std::fabs(glm::dot(a, b)))) * 180 / kPi;
  };
  const auto is_finger = [&clip](std::size_t b) {
    const codec::Group g = clip.skeleton.bones[b].group;
    return (g == codec::Group::LeftHand || g == codec::Group::RightHand) && b != codec::wrist_bone(g);
  };
  ContinuityCounts counts;
  std::vector<bool> mended(clip.frames.size(), false);
  // The first frame has no frame before it: a finger segment far from the next two,
  // which agree, is the glitch, and takes the next frame's rotation.
  for (std::size_t b = 0; clip.frames.size() >= 3 && b < clip.skeleton.size(); ++b) {
    if (!is_finger(b)) continue;
    const glm::dquat q0 = detail::quat_of(clip.frames[0].bones[b]);
    const glm::dquat q1 = detail::quat_of(clip.frames[1].bones[b]);
    const glm::dquat q2 = detail::quat_of(clip.frames[2].bones[b]);
    if (step_deg(q0, q1) <= max_deg || step_deg(q0, q2) <= max_deg || step_deg(q1, q2) > max_deg) continue;
    detail::set_axes(clip.frames[0].bones[b], detail::axes_of(clip.frames[1].bones[b]));
    mended[0] = true;
  }
  // A finger segment that leaves for one frame and comes back (a keypoint
  // tracker that puts one point of a curled finger on the wrong side) is put
  // half way between its neighbours: the hand stays valid.
  for (std::size_t f = 1; f + 1 < clip.frames.size(); ++f) {
    bool any = false;
    for (std::size_t b = 0; b < clip.skeleton.size(); ++b) {
      if (!is_finger(b)) continue;
      const glm::dquat prev = detail::quat_of(clip.frames[f - 1].bones[b]);
      const glm::dquat cur = detail::quat_of(clip.frames[f].bones[b]);
      const glm::dquat next = detail::quat_of(clip.frames[f + 1].bones[b]);
      if (step_deg(prev, cur) <= max_deg || step_deg(prev, next) > max_deg) continue;
      detail::set_axes(clip.frames[f].bones[b], glm::dmat3(glm::mat3_cast(slerp_short(prev, next, 0.5))));
      any = true;
    }
    mended[f] = any;
  }
  for (std::size_t f = 1; f < clip.frames.size(); ++f) {
    bool any = false;
    for (std::size_t b = 0; b < clip.skeleton.size(); ++b) {
      const glm::dquat prev = detail::quat_of(clip.frames[f - 1].bones[b]);
      glm::dquat cur = detail::quat_of(clip.frames[f].bones[b]);
      const double d = step_deg(prev, cur);
      if (d <= max_deg) continue;
      detail::set_axes(clip.frames[f].bones[b],
                       glm::dmat3(glm::mat3_cast(slerp_short(prev, cur, max_deg * 0.999 / d))));
      if (is_finger(b)) {
        mended[f] = true;
        continue;
      }
      clip.frames[f].valid &=
          static_cast<std::uint8_t>(~(1u << static_cast<unsigned>(clip.skeleton.bones[b].group)));
      any = true;
    }
    counts.flagged += any;
  }
  for (const bool m : mended) counts.fingers += m;
  return counts;
}

codec::FrameRate rate_from_fps(double fps) {
  const double r = std::round(fps);
  if (std::fabs(fps - r) < 1e-3 && r >= 1) return {static_cast<std::uint32_t>(r), 1};
  const double ntsc = std::round(fps * 1001.0 / 1000.0);
  if (ntsc >= 1 && std::fabs(fps - ntsc * 1000.0 / 1001.0) < 2e-3)
    return {static_cast<std::uint32_t>(ntsc * 1000), 1001};
  // The simplest fraction within 2 millionths of the rate (continued fractions,
  // denominators up to 100000): 1/3 fps is 1/3, not 333333/1000000.
  {
    std::uint64_t h0 = 0, h1 = 1, k0 = 1, k1 = 0;
    double x = fps;
    for (int i = 0; i < 40 && x < 1e9; ++i) {
      const double a = std::floor(x);
      const std::uint64_t h2 = static_cast<std::uint64_t>(a) * h1 + h0,
                          k2 = static_cast<std::uint64_t>(a) * k1 + k0;
      if (k2 > 100000 || h2 > 0xFFFFFFFFu) break;
      h0 = h1, h1 = h2, k0 = k1, k1 = k2;
      if (std::fabs(static_cast<double>(h1) / static_cast<double>(k1) - fps) <= 1e-9 * fps || x - a < 1e-12)
        break;
      x = 1 / (x - a);
    }
    if (h1 >= 1 && k1 >= 1 &&
        std::fabs(static_cast<double>(h1) / static_cast<double>(k1) - fps) <= 2e-6 * fps)
      return {static_cast<std::uint32_t>(h1), static_cast<std::uint32_t>(k1)};
  }
  // Under 1 fps (a frame time of seconds): millionths, so that the rate is never 0.
  // Reduced, as signts generate writes it (12.5 fps is 25/2, not 12500/1000).
  const std::uint32_t den = fps < 1 ? 1000000u : 1000u;
  const auto num = static_cast<std::uint32_t>(std::max(1.0, std::round(fps * den)));
  const std::uint32_t g = std::gcd(num, den);
  return {num / g, den / g};
}

std::size_t resampled_frames(const codec::Clip& clip, double fps) {
  const std::size_t n = clip.frames.size();
  if (n == 0 || !(fps > 0)) return 0;
  const double last = static_cast<double>(n - 1) / clip.rate.fps();
  const double out_fps = rate_from_fps(fps).fps();
  const double k = std::floor((last + 1e-9) * out_fps);
  return k >= 1e15 ? SIZE_MAX : static_cast<std::size_t>(k) + 1;
}

std::string resample(codec::Clip& clip, double fps) {
  const codec::FrameRate out_rate = rate_from_fps(fps);
  const double in_fps = clip.rate.fps(), out_fps = out_rate.fps();
  std::vector<codec::Frame> out;
  const std::size_t n = clip.frames.size();
  const double last = n ? static_cast<double>(n - 1) / in_fps : 0;
  for (std::size_t k = 0; n > 0; ++k) {
    const double t = static_cast<double>(k) / out_fps;
    if (t > last + 1e-9) break;
    const double u = t * in_fps;
    const auto i = std::min(static_cast<std::size_t>(std::floor(u + 1e-9)), n - 1);
    const std::size_t j = std::min(i + 1, n - 1);
    const double w = std::clamp(u - static_cast<double>(i), 0.0, 1.0);
    codec::Frame f = clip.frames[i];
    if (w > 1e-9 && j != i) {
      for (std::size_t b = 0; b < f.bones.size(); ++b)
        f.bones[b] = blend(clip.frames[i].bones[b], clip.frames[j].bones[b], w);
      f.valid = clip.frames[i].valid & clip.frames[j].valid;
    }
    out.push_back(std::move(f));
  }
  char buf[160];
  std::snprintf(buf, sizeof buf,
                "%g fps -> %g fps: slerp of bone rotations, lerp of positions, frame k at t = k/%g s", in_fps,
                out_fps, out_fps);
  clip.frames = std::move(out);
  clip.rate = out_rate;
  return buf;
}

}  // namespace signts::import
