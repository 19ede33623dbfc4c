// SPDX-License-Identifier: MIT
#include "signts/ts/carriage.hpp"

#include <cmath>

#include "signts/ts/bitrate.hpp"
#include "signts/ts/pes.hpp"

namespace signts::ts {

std::optional<PackMode> parse_pack_mode(std::string_view name) {
  if (name == "split") return PackMode::Split;
  if (name == "whole") return PackMode::Whole;
  return std::nullopt;
}

const char* pack_mode_name(PackMode mode) { return mode == PackMode::Split ? "split" : "whole"; }

std::int64_t frame_pts_offset(std::size_t frame, std::uint32_t rate_num, std::uint32_t rate_den) {
  return std::llround(static_cast<double>(frame) * 90000.0 * rate_den / rate_num);
}

std::vector<MotionUnit> carry_units(std::span<const std::uint8_t> header_unit,
                                    std::vector<std::vector<std::uint8_t>> access_units,
                                    const std::vector<std::size_t>& first_frame, const CarriageRules& rules) {
  std::vector<MotionUnit> out;
  out.reserve(access_units.size() + access_units.size() / 8 + 1);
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
    out.push_back({std::move(access_units[i]), pts, false});
  }
  if (rules.pack_mode == PackMode::Split)
    pack_units_split(out, rules.pack_ms);
  else
    pack_units(out, rules.pack_ms);
  return out;
}

// Each PES fills the most whole packets the delay allows, or takes all it
// allows when that fills none (LiveSplitWindow: the window is cut when the
// next unit is due more than max_delay_ms after its first byte's unit, so it
// holds exactly what the delay allows). Greedy is the fewest packets here:
// every PES but those cut by the delay fills its packets, and a PES that holds
// more of the stream can only move the next one's first unit later, which
// never shrinks what that one may take. The live mux cuts the same way.
void pack_units_split(std::vector<MotionUnit>& units, double max_delay_ms) {
  if (max_delay_ms <= 0 || units.empty()) return;
  const std::int64_t max_ticks = std::llround(max_delay_ms * 90.0);
  LiveSplitWindow window;
  std::vector<MotionUnit> out;
  const auto cut = [&] {
    LiveSplitWindow::Pes p = window.cut();
    MotionUnit m{std::move(p.payload), p.first_time, p.random_access};
    m.aligned = false;
    if (p.starts) m.pes_pts_delta_90k = p.start_time - p.first_time;
    out.push_back(std::move(m));
  };
  for (MotionUnit& u : units) {
    while (!window.empty() && u.pts_offset_90k > window.front_time() + max_ticks) cut();  // due
    window.push({std::move(u.payload), u.pts_offset_90k, u.random_access});
    while (window.bytes() >= kMaxSplitStreamBytes) cut();
  }
  while (!window.empty()) cut();
  units = std::move(out);
}

// The fewest TS packets under the delay limit: best[i] is the cheapest packing
// of units i.. (packets, then the fewest PES), cut[i] where its first PES ends
// (on a tie the longest first PES, as cutting by time alone would). A PES
// holds consecutive units whose PTS are at most max_ticks after its first and
// at most kMaxPackedPayload bytes (a larger unit goes alone); a stream header
// starts a PES (as in the live path: every header is a random access point at
// the start of a PES, where a late first PMT lets the mux begin) and never ends
// one when its access unit follows (they share a PTS).
void pack_units(std::vector<MotionUnit>& units, double max_delay_ms) {
  if (max_delay_ms <= 0 || units.empty()) return;
  const std::int64_t max_ticks = std::llround(max_delay_ms * 90.0);
  const std::size_t n = units.size();
  constexpr std::size_t kNone = SIZE_MAX;
  std::vector<std::pair<std::size_t, std::size_t>> best(n + 1, {kNone, kNone});
  best[n] = {0, 0};
  std::vector<std::size_t> cut(n + 1, n);
  for (std::size_t i = n; i-- > 0;) {
    std::size_t bytes = 0;
    for (std::size_t j = i; j < n; ++j) {
      if (j > i && (units[j].random_access || units[j].pts_offset_90k - units[i].pts_offset_90k > max_ticks))
        break;  // a stream header starts a PES: a random access point a receiver and the mux's start can use
      bytes += units[j].payload.size();
      if (j > i && bytes > kMaxPackedPayload) break;
      if (units[j].random_access && j + 1 < n) continue;  // a header stays with its AU
      const std::pair<std::size_t, std::size_t> c{pes_packet_count(bytes) + best[j + 1].first,
                                                  best[j + 1].second + 1};
      if (best[i].first == kNone || c.first < best[i].first ||
          (c.first == best[i].first && c.second <= best[i].second)) {
        best[i] = c;
        cut[i] = j + 1;
      }
    }
    if (best[i].first == kNone) {  // a header whose AU cannot join it (over kMaxPackedPayload)
      best[i] = {pes_packet_count(units[i].payload.size()) + best[i + 1].first, best[i + 1].second + 1};
      cut[i] = i + 1;
    }
  }
  std::vector<MotionUnit> packed;
  packed.reserve(best[0].second);
  for (std::size_t i = 0; i < n; i = cut[i]) {
    packed.push_back(std::move(units[i]));
    for (std::size_t j = i + 1; j < cut[i]; ++j)
      packed.back().payload.insert(packed.back().payload.end(), units[j].payload.begin(),
                                   units[j].payload.end());
  }
  units = std::move(packed);
}

std::size_t live_pack_take(std::span<const PackItem> window, std::size_t max_frames) {
  std::size_t best = 1, bytes = 0, frames = 0;
  double best_waste = -1;
  for (std::size_t k = 0; k < window.size(); ++k) {
    bytes += window[k].bytes;
    frames += !window[k].header;
    if (k > 0 && (frames > max_frames || bytes > kMaxPackedPayload)) break;
    if (window[k].header && k + 1 < window.size()) continue;  // a header stays with its access unit
    const double waste =
        static_cast<double>(pes_packet_count(bytes) * kMaxPayload - bytes - kPesHeaderWithPts) /
        static_cast<double>(std::max<std::size_t>(frames, 1));
    if (best_waste < 0 || waste <= best_waste) {
      best_waste = waste;
      best = k + 1;
    }
  }
  return best;
}

std::size_t live_pack_max_frames(double max_delay_ms, std::uint32_t rate_num, std::uint32_t rate_den) {
  if (!(max_delay_ms > 0) || rate_num == 0 || rate_den == 0) return 1;
  const double spans = max_delay_ms * rate_num / (1000.0 * rate_den);  // frame intervals within the delay
  return static_cast<std::size_t>(std::floor(spans + 1e-9)) + 1;
}

void LivePackWindow::push(Unit u) {
  frames_ += !u.header;
  bytes_ += u.payload.size();
  units_.push_back(std::move(u));
}

LivePackWindow::Pes LivePackWindow::cut() {
  items_.clear();
  for (const Unit& u : units_) items_.push_back({u.payload.size(), u.header});
  const std::size_t take = live_pack_take(items_, max_frames_);
  Pes pes{std::move(units_.front().payload), units_.front().time, units_.front().random_access, take, 0};
  for (std::size_t k = 0; k < take; ++k) {
    if (k > 0) pes.payload.insert(pes.payload.end(), units_[k].payload.begin(), units_[k].payload.end());
    pes.frames += !items_[k].header;
    bytes_ -= items_[k].bytes;
  }
  frames_ -= pes.frames;
  units_.erase(units_.begin(), units_.begin() + static_cast<std::ptrdiff_t>(take));
  return pes;
}

void LiveSplitWindow::push(Unit u) {
  bytes_ += u.payload.size();
  units_.push_back(std::move(u));
}

LiveSplitWindow::Pes LiveSplitWindow::cut() {
  constexpr std::size_t kOverhead = kPesHeaderWithPts + kSplitPrefix;
  const std::size_t avail = std::min(bytes_, kMaxSplitStreamBytes);
  const std::size_t packets = (avail + kOverhead) / kMaxPayload;
  const std::size_t take = packets > 0 ? packets * kMaxPayload - kOverhead : avail;
  Pes pes;
  pes.first_time = units_.front().time;
  pes.continues = sent_ > 0;
  pes.payload.reserve(kSplitPrefix + take);
  pes.payload.resize(kSplitPrefix);
  std::size_t left = take;
  std::size_t offset = kSplitNoUnitStart;
  while (left > 0 && !units_.empty()) {
    Unit& u = units_.front();
    if (sent_ == 0) {  // it starts here
      if (!pes.starts) {
        pes.starts = true;
        pes.start_time = u.time;
        offset = pes.payload.size() - kSplitPrefix;
      }
      pes.random_access |= u.header;
      pes.frames += !u.header;
    }
    const std::size_t n = std::min(left, u.payload.size() - sent_);
    pes.payload.insert(pes.payload.end(), u.payload.begin() + static_cast<std::ptrdiff_t>(sent_),
                       u.payload.begin() + static_cast<std::ptrdiff_t>(sent_ + n));
    left -= n;
    bytes_ -= n;
    if (sent_ + n < u.payload.size()) {  // the PES ends inside it
      if (sent_ == 0) pes.unfinished_after = pes.frames - !u.header;
      sent_ += n;
      break;
    }
    sent_ = 0;
    units_.pop_front();
  }
  pes.payload[0] = static_cast<std::uint8_t>(kSplitMarker | (offset >> 8));
  pes.payload[1] = static_cast<std::uint8_t>(offset & 0xFF);
  return pes;
}

void pack_units_live(std::vector<MotionUnit>& units, double max_delay_ms, std::uint32_t rate_num,
                     std::uint32_t rate_den, PackMode mode) {
  if (mode == PackMode::Split) return pack_units_split(units, max_delay_ms);  // the same cuts
  if (max_delay_ms <= 0 || units.empty()) return;
  const std::int64_t max_ticks = std::llround(max_delay_ms * 90.0);
  LivePackWindow window(live_pack_max_frames(max_delay_ms, rate_num, rate_den));
  std::vector<MotionUnit> out;
  const auto cut = [&] {
    LivePackWindow::Pes p = window.cut();
    out.push_back({std::move(p.payload), p.time, p.random_access});
  };
  for (MotionUnit& u : units) {
    while (!window.empty() && u.pts_offset_90k > window.front_time() + max_ticks) cut();  // due
    if (u.random_access)
      while (!window.empty()) cut();  // a header starts a PES
    window.push({std::move(u.payload), u.pts_offset_90k, u.random_access, u.random_access});
    while (window.full()) cut();
  }
  while (!window.empty()) cut();
  units = std::move(out);
}

core::Result<double> announced_bitrate(std::span<const MotionUnit> units) {
  std::vector<UnitCost> costs;
  costs.reserve(units.size());
  for (const MotionUnit& u : units) costs.push_back({u.payload.size(), u.pts_offset_90k});
  SIGNTS_ASSIGN_OR_RETURN(const MotionCost cost, predict_motion_cost(costs));
  return std::ceil(cost.peak_ts_bps / 400) * 400;
}

}  // namespace signts::ts
