// SPDX-License-Identifier: MIT
// Budgets: parsing, the pure check, and the motion-stream cost predictor.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <deque>
#include <string>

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
    if (mult != 1) t.pop_back();
  }
  char* end = nullptr;
  const double v = t.empty() ? -1 : std::strtod(t.c_str(), &end);
  if (t.empty() || end != t.c_str() + t.size() || !std::isfinite(v) || v < 0)
    return Error(ErrorCode::Syntax, "bad rate '" + std::string(text) + "' (like 64000, 200k, 1.5M)");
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
  MotionCost c;
  c.fps = fps;
  c.units = sizes.size();
  std::uint64_t payload = 0, packets = 0;
  std::deque<std::size_t> window;  // packets of the last ceil(fps) units: a 1 s sliding window
  const auto per_window = static_cast<std::size_t>(std::max(1.0, std::round(fps)));
  std::uint64_t in_window = 0, peak = 0;
  for (const std::size_t n : sizes) {
    if (n > kMaxPesPayloadWithPts)
      return Error(ErrorCode::InvalidArgument, "a unit of " + std::to_string(n) + " bytes exceeds one PES");
    const std::size_t k = pes_packet_count(n);
    payload += n;
    packets += k;
    window.push_back(k);
    in_window += k;
    if (window.size() > per_window) {
      in_window -= window.front();
      window.pop_front();
    }
    peak = std::max(peak, in_window);
  }
  const double seconds = static_cast<double>(sizes.size()) / fps;
  c.payload_bps = static_cast<double>(payload) * 8 / seconds;
  c.pes_bps = static_cast<double>(payload + 14 * sizes.size()) * 8 / seconds;
  c.ts_bps = static_cast<double>(packets) * 1504 / seconds;
  c.packets_per_s = static_cast<double>(packets) / seconds;
  c.peak_ts_bps = sizes.size() >= per_window
                      ? static_cast<double>(peak) * 1504 * fps / static_cast<double>(per_window)
                      : c.ts_bps;
  return c;
}

}  // namespace signts::ts
