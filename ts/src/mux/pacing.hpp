// SPDX-License-Identifier: MIT
#pragma once
// Smooth pacing of the motion PID (docs/format/ts-carriage.md §5), shared by
// the mux scheduler and the cost prediction of `signts bitrate --stream`, so
// that the announced peak and the delivered one come from the same model.
//
// READ ME FIRST
//  - Units that share a PTS form a group (a repeated stream header and the
//    access unit it precedes). Group n is presented at PTS_n.
//  - The group's K packets are spread evenly over a span that ends `lead`
//    before PTS_n: packet j (0-based) is due at
//        PTS_n - lead - span_n + span_n * j / K,
//    span_n = min(PTS_n - PTS_{n-1}, kPaceMaxSpan). The first group uses the
//    distance to the next group (the first second is no denser than the rest).
//  - The times are continuous 27 MHz ticks; only differences matter to the
//    prediction, so it ignores `lead`.
#include <algorithm>
#include <cstdint>
#include <optional>

#include "signts/ts/clock.hpp"

namespace signts::ts::detail {

inline constexpr std::int64_t kPaceMaxSpan = kPcrHz * 7 / 10;  ///< 700 ms
inline constexpr std::int64_t kPaceFirstSpan = kPcrHz / 25;  ///< 40 ms: a lone group

/// Span of the group at `pts` (ticks), given the previous group's PTS, or
/// (for the first group) the next one's.
inline std::int64_t pace_span(std::optional<std::int64_t> prev, std::optional<std::int64_t> next,
                              std::int64_t pts) {
  std::int64_t span = kPaceFirstSpan;
  if (prev)
    span = pts - *prev;
  else if (next)
    span = *next - pts;
  return std::clamp<std::int64_t>(span, 1, kPaceMaxSpan);
}

/// Ideal time of packet `j` of the `k` packets of a group ending at `end` (= PTS - lead).
inline std::int64_t pace_time(std::int64_t end, std::int64_t span, std::size_t j, std::size_t k) {
  return end - span +
         span * static_cast<std::int64_t>(j) / static_cast<std::int64_t>(std::max<std::size_t>(k, 1));
}

}  // namespace signts::ts::detail
