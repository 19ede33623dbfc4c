// SPDX-License-Identifier: MIT
// Budgets: parsing, the pure check, and the motion-stream cost predictor.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <deque>
#include <string>

#include "../mux/pacing.hpp"
#include "signts/ts/bitrate.hpp"
#include "signts/ts/pes.hpp"

namespace signts::ts {

using core::Error;
using core::ErrorCode;
using core::Result;

namespace {
using core::Error;
using core::ErrorCode;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

Result<std::uint16_t> parse_pid_text(std::string_view t) {
  unsigned v = 0;
  const bool hex = t.size() > 2 && t[0] == '0' && (t[1] == 'x' || t[1] == 'X');
  const char* b = t.data() + (hex ? 2 : 0);
  auto [ptr, ec] = std::from_chars(b, t.data() + t.size(), v, hex ? 16 : 10);
  if (ec != std::errc() || ptr != t.data() + t.size() || v > kMaxPid)
    return Error(ErrorCode::Syntax, "bad PID '" + std::string(t) + "' (0..8191 or 0x0000..0x1FFF)");
  return static_cast<std::uint16_t>(v);
}
}  // namespace

Result<double> parse_rate_text(std::string_view text) {
  std::string t(trim(text));
  double mult = 1;
  if (!t.empty()) {
    const char last = t.back();
    if (last == 'k' || last == 'K') mult = 1e3;
    if (last == 'm' || last == 'M') mult = 1e6;
    if (last == 'g' || last == 'G') mult = 1e9;
    if (mult != 1) t.pop_back();
  }
  char* end = nullptr;
  const double v = t.empty() ? -1 : std::strtod(t.c_str(), &end);
  if (t.empty() || end != t.c_str() + t.size() || !std::isfinite(v) || v < 0)
    return Error(ErrorCode::Syntax, "bad rate '" + std::string(text) + "' (like 64000, 200k, 1.5M, 1G)");
  return v * mult;
}

Result<Budget> parse_budget(std::string_view text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string_view::npos)
    return Error(ErrorCode::Syntax, "budget '" + std::string(text) + "' is not PID=RATE or motion=RATE");
  const std::string_view key = trim(text.substr(0, eq));
  Budget b;
  SIGNTS_ASSIGN_OR_RETURN(b.bps, parse_rate_text(text.substr(eq + 1)));
  if (key == "motion") {
    b.motion = true;
    return b;
  }
  SIGNTS_ASSIGN_OR_RETURN(b.pid, parse_pid_text(key));
  return b;
}

Result<std::vector<Budget>> parse_budget_file(std::string_view text) {
  std::vector<Budget> out;
  std::uint32_t line_no = 0;
  while (!text.empty()) {
    ++line_no;
    const std::size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view{} : text.substr(nl + 1);
    if (const std::size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    line = trim(line);
    if (line.empty()) continue;
    auto b = parse_budget(line);
    if (!b) return Error(ErrorCode::Syntax, b.error().detail, core::Location::at_line(line_no));
    out.push_back(*b);
  }
  return out;
}

std::vector<Violation> check(const BitrateReport& report, const Limits& limits) {
  std::vector<Violation> out;
  for (const Budget& b : limits.budgets) {
    for (const PidStats& p : report.pids) {
      if (b.motion ? p.kind != PidKind::Motion : p.pid != b.pid) continue;
      Violation v;
      v.pid = p.pid;
      v.budget_bps = b.bps;
      if (limits.average_only) {
        if (p.avg_bps <= b.bps) continue;
        v.average = true;
        v.measured_bps = p.avg_bps;
        v.where = WindowRef{0, report.duration_s, 0, p.avg_bps};
      } else {
        if (p.max_bps <= b.bps) continue;
        v.measured_bps = p.max_bps;
        v.where = p.max_window;
        v.windows_over = p.windows_over_budget;
      }
      out.push_back(v);
    }
  }
  return out;
}

Result<MotionCost> predict_motion_cost(std::span<const std::size_t> sizes, double fps) {
  if (!(fps > 0) || sizes.empty())
    return Error(ErrorCode::InvalidArgument, "motion cost needs a positive frame rate and at least one unit");
  std::vector<UnitCost> units;
  units.reserve(sizes.size());
  for (std::size_t i = 0; i < sizes.size(); ++i)
    units.push_back({sizes[i], std::llround(static_cast<double>(i) * kPtsHz / fps)});
  return predict_motion_cost(units);
}

// Catch-up room: a stretch without null packets (a video encoder's I-frame burst in a CBR
// multiplex, 0.2-0.4 s every GOP) leaves the motion behind its pacing, and under a cap of
// the bare peak it never catches up (a 1 Mbit/s FFmpeg CBR file failed a 100 kbit/s v1
// stream with +2 %; +7 % carried it, +10 % keeps a margin).
constexpr double kPeakHeadroom = 1.10;

// The packets' ideal times under the mux's pacing (pacing.hpp), then the most
// packets in any half-open 1 s window of them.
Result<MotionCost> predict_motion_cost(std::span<const UnitCost> units, std::optional<double> duration_s) {
  if (units.empty()) return Error(ErrorCode::InvalidArgument, "the motion has no frames: nothing to carry");
  std::vector<std::int64_t> times;
  std::uint64_t payload = 0;
  std::optional<std::int64_t> prev;
  std::int64_t first_span = 0;
  for (std::size_t i = 0; i < units.size();) {
    const std::int64_t off = units[i].pts_offset_90k;
    std::size_t end = i, packets = 0;
    for (; end < units.size() && units[end].pts_offset_90k == off; ++end) {
      if (units[end].size > kMaxPesPayloadWithPts)
        return Error(ErrorCode::InvalidArgument,
                     "a unit of " + std::to_string(units[end].size) + " bytes exceeds one PES");
      payload += units[end].size;
      packets += pes_packet_count(units[end].size);
    }
    if (end < units.size() && units[end].pts_offset_90k < off)
      return Error(ErrorCode::InvalidArgument, "motion units go back in time (PTS order)");
    const std::int64_t pts = off * kPcrPerPts;
    std::optional<std::int64_t> next;
    if (end < units.size()) next = units[end].pts_offset_90k * kPcrPerPts;
    const std::int64_t span = detail::pace_span(prev, next, pts);
    if (!prev) first_span = span;
    for (std::size_t j = 0; j < packets; ++j) times.push_back(detail::pace_time(pts, span, j, packets));
    prev = pts;
    i = end;
  }
  std::size_t peak = 0;
  for (std::size_t a = 0, b = 0; a < times.size(); ++a) {
    while (b < times.size() && times[b] < times[a] + kPcrHz) ++b;
    peak = std::max(peak, b - a);
  }
  MotionCost c;
  const double seconds =
      duration_s && *duration_s > 0
          ? *duration_s
          : static_cast<double>((units.back().pts_offset_90k - units.front().pts_offset_90k) * kPcrPerPts +
                                first_span) /
                kPcrHz;
  c.units = units.size();
  c.fps = static_cast<double>(units.size()) / seconds;
  c.payload_bps = static_cast<double>(payload) * 8 / seconds;
  c.pes_bps = static_cast<double>(payload + 14 * units.size()) * 8 / seconds;
  c.ts_bps = static_cast<double>(times.size()) * 1504 / seconds;
  c.packets_per_s = static_cast<double>(times.size()) / seconds;
  // With 2 % headroom (what lets the mux, which keeps this as its cap, catch
  // up after a stretch without null packets), in the maximum_bitrate_
  // descriptor's unit of 400 bit/s, rounded up.
  c.peak_ts_bps = std::ceil(static_cast<double>(peak) * 1504 * kPeakHeadroom / 400) * 400;
  return c;
}

}  // namespace signts::ts
