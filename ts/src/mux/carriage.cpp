// SPDX-License-Identifier: MIT
#include "signts/ts/carriage.hpp"

#include <cmath>

#include "signts/ts/bitrate.hpp"

namespace signts::ts {

std::int64_t frame_pts_offset(std::size_t frame, std::uint32_t rate_num, std::uint32_t rate_den) {
  return std::llround(static_cast<double>(frame) * 90000.0 * rate_den / rate_num);
}

std::vector<MotionUnit> carry_units(std::span<const std::uint8_t> header_unit,
                                    const std::vector<std::vector<std::uint8_t>>& access_units,
                                    const std::vector<std::size_t>& first_frame, const CarriageRules& rules) {
  std::vector<MotionUnit> out;
  const std::vector<std::uint8_t> header(header_unit.begin(), header_unit.end());
  const std::size_t interval = rules.header_interval_frames;
  std::size_t next_header_frame = 0;
  bool header_sent = false;
  for (std::size_t i = 0; i < access_units.size() && i < first_frame.size(); ++i) {
    const std::int64_t pts = frame_pts_offset(first_frame[i], rules.rate_num, rules.rate_den);
    if (!header_sent || (interval > 0 && first_frame[i] >= next_header_frame)) {
      out.push_back({header, pts, true});
      header_sent = true;
      next_header_frame = interval > 0 ? (first_frame[i] / interval + 1) * interval : SIZE_MAX;
    }
    out.push_back({access_units[i], pts, false});
  }
  pack_units(out, rules.pack_ms);
  return out;
}

void pack_units(std::vector<MotionUnit>& units, double max_delay_ms) {
  if (max_delay_ms <= 0 || units.empty()) return;
  const std::int64_t max_ticks = std::llround(max_delay_ms * 90.0);
  std::vector<MotionUnit> packed;
  for (MotionUnit& u : units) {
    const bool fits = !packed.empty() && u.pts_offset_90k - packed.back().pts_offset_90k <= max_ticks &&
                      packed.back().payload.size() + u.payload.size() <= kMaxPackedPayload;
    if (fits) {
      packed.back().payload.insert(packed.back().payload.end(), u.payload.begin(), u.payload.end());
    } else {
      packed.push_back(std::move(u));
    }
  }
  units = std::move(packed);
}

core::Result<double> announced_bitrate(std::span<const MotionUnit> units) {
  std::vector<UnitCost> costs;
  costs.reserve(units.size());
  for (const MotionUnit& u : units) costs.push_back({u.payload.size(), u.pts_offset_90k});
  SIGNTS_ASSIGN_OR_RETURN(const MotionCost cost, predict_motion_cost(costs));
  return std::ceil(cost.peak_ts_bps / 400) * 400;
}

}  // namespace signts::ts
