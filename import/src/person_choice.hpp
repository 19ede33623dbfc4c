// SPDX-License-Identifier: MIT
#pragma once
// Shared by the keypoint readers (JSON, .pose; docs/format/import.md §6): which
// person of a multi-person frame is the signer, and frames placed by the
// numbers in file or image names.
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>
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
  /// `n` points from `k` (a point with a non-finite value counts as unseen).
  static BodyPoints of(const Keypoint* k, std::size_t n) {
    BodyPoints b;
    for (std::size_t i = 0; i < n; ++i) {
      const bool ok = std::isfinite(k[i].x) && std::isfinite(k[i].y) && std::isfinite(k[i].confidence);
      b.p.push_back({ok ? k[i].x : 0.0, ok ? k[i].y : 0.0, ok ? k[i].confidence : 0.0});
    }
    return b;
  }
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
    const std::size_t f = frames - 1 - back;
    const BodyPoints b = BodyPoints::of(&out.points[f * out.point_count + body.first], body.points.size());
    if (const auto c = b.center(); c && b.score() > 0) return c;
  }
  return std::nullopt;
}

// Frames placed by the number in each name (`take_000000000012_keypoints`,
// `frame_12.jpg`: the last run of digits): frame = number - the smallest, when
// every name has a distinct one and their span stays near the number of names
// (at most twice it plus 250: memory follows the input, and names that number
// something else, a take or a date, keep their order). nullopt: keep the order.
inline std::optional<std::vector<std::size_t>> frames_by_number(const std::vector<std::string>& names) {
  if (names.empty()) return std::nullopt;
  std::vector<long long> number;
  for (const std::string& name : names) {
    const auto last = name.find_last_of("0123456789");
    if (last == std::string::npos) return std::nullopt;
    const auto before = name.find_last_not_of("0123456789", last);
    const std::size_t first = before == std::string::npos ? 0 : before + 1;
    if (last - first >= 15) return std::nullopt;
    number.push_back(std::stoll(name.substr(first, last - first + 1)));
  }
  const auto [lo, hi] = std::minmax_element(number.begin(), number.end());
  const auto n = static_cast<long long>(names.size());
  if (*hi - *lo + 1 > 2 * n + 250) return std::nullopt;
  std::vector<std::size_t> frame(names.size());
  std::vector<bool> used(static_cast<std::size_t>(*hi - *lo + 1), false);
  for (std::size_t i = 0; i < names.size(); ++i) {
    frame[i] = static_cast<std::size_t>(number[i] - *lo);
    if (used[frame[i]]) return std::nullopt;  // two names, one number
    used[frame[i]] = true;
  }
  return frame;
}

}  // namespace signts::import::detail
