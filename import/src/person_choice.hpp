// SPDX-License-Identifier: MIT
#pragma once
// Which person of a multi-person keypoint frame is the signer (docs/format/
// import.md §6), shared by the JSON and .pose readers.
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "signts/import/keypoints.hpp"

namespace signts::import::detail {

// Which person is the signer (docs/format/import.md §6). A keypoint tool does
// not keep people in the same order from frame to frame (OpenPose lists them
// as it finds them): the signer is the person whose body is nearest the one
// taken in the frames before; in the first frame with anyone, the most
// confident. `bodies[i]` holds person i's body points (x, y, score).
struct BodyPoints {
  std::vector<std::array<double, 3>> p;
  std::optional<std::array<double, 2>> center() const {
    for (const double min_score : {0.3, 0.0}) {
      double x = 0, y = 0;
      int n = 0;
      for (const auto& q : p)
        if (q[2] > min_score && std::isfinite(q[0]) && std::isfinite(q[1])) x += q[0], y += q[1], ++n;
      if (n > 0) return std::array<double, 2>{x / n, y / n};
    }
    return std::nullopt;
  }
  double score() const {
    double s = 0;
    for (const auto& q : p) s += std::isfinite(q[2]) ? std::max(0.0, q[2]) : 0.0;
    return s;
  }
};

inline std::size_t choose_person(const std::vector<BodyPoints>& bodies,
                                 const std::optional<std::array<double, 2>>& before) {
  std::size_t best = 0;
  double best_v = -1;
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    double v = bodies[i].score();  // higher is better
    if (before) {
      const auto c = bodies[i].center();
      v = c ? 1.0 / (1.0 + std::hypot((*c)[0] - (*before)[0], (*c)[1] - (*before)[1])) : 0.0;
    }
    if (v > best_v) best = i, best_v = v;
  }
  return best;
}

// The centre of the body component's points in the last frames of `out`
// (up to a second at 25 fps back), for choose_person().
inline std::optional<std::array<double, 2>> last_center(const KeypointData& out, std::size_t frames,
                                                        const KeypointComponent& body) {
  for (std::size_t back = 0; back < 25 && back < frames; ++back) {
    BodyPoints b;
    const std::size_t f = frames - 1 - back;
    for (std::size_t i = 0; i < body.points.size(); ++i) {
      const Keypoint& k = out.points[f * out.point_count + body.first + i];
      b.p.push_back({k.x, k.y, k.confidence});
    }
    if (const auto c = b.center(); c && b.score() > 0) return c;
  }
  return std::nullopt;
}

}  // namespace signts::import::detail
