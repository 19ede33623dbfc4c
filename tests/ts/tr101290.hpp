// SPDX-License-Identifier: MIT
#pragma once
// A small ETSI TR 101 290 checker (priority 1 and 2) for the tests, written
// apart from the library on purpose: packet headers, PSI sections and PES
// headers are parsed here by hand, so that a bug in the library is not
// mirrored by its own check.
//
// Time is the PCR clock of the first PCR PID of the first programme (or any
// PID carrying PCRs): each packet gets the time interpolated between the two
// PCRs around it (extrapolated at the nearest segment's rate at the ends).
// Without PCRs the time-based checks are not made (`timed` is false).
//
// Counts, one per indicator:
//   1.1 ts_sync_loss        two or more consecutive bad sync bytes (counted once per run)
//   1.2 sync_byte_error     a packet whose first byte is not 0x47
//   1.3 pat_error           PID 0 absent for more than 0.5 s, a PID 0 section with table_id != 0,
//                           or a scrambled PID 0 packet
//   1.4 cc_error            a continuity counter out of order (one duplicate allowed)
//   1.5 pmt_error           a PMT PID of the PAT absent for more than 0.5 s, or scrambled
//   1.6 pid_error           an elementary PID listed in a PMT that does not occur for more than
//                           `pid_timeout_s` while it is listed (from its first listing on)
//   2.1 transport_error     transport_error_indicator set
//   2.2 crc_error           a PAT or PMT section whose CRC_32 is wrong
//   2.3 pcr_repetition      consecutive PCRs of a PID more than 100 ms apart (arrival time)
//       pcr_discontinuity   a PCR step outside 0..100 ms without discontinuity_indicator
//   2.4 pcr_accuracy        a PCR off the constant-rate line by more than 500 ns (only when
//                           the stream is constant rate: 90 % of its PCRs on one line, `cbr`)
//   2.5 pts_error           PES with PTS on a PID more than 700 ms apart (arrival time)
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "signts/core/crc32.hpp"
#include "signts/ts/clock.hpp"
#include "signts/ts/pcr_timeline.hpp"

namespace signts::ts::test {

struct Tr101290Counts {
  std::uint64_t ts_sync_loss = 0, sync_byte_error = 0, pat_error = 0, cc_error = 0, pmt_error = 0,
                pid_error = 0;
  std::uint64_t transport_error = 0, crc_error = 0, pcr_repetition = 0, pcr_discontinuity = 0,
                pcr_accuracy = 0, pts_error = 0;
  bool timed = false;  ///< a PCR clock was found: time-based indicators were checked
  bool cbr = false;    ///< PCRs lie on one constant-rate line: accuracy checked
  std::uint64_t packets = 0;

  /// "name=count" for every indicator, for messages.
  std::string describe() const {
    std::string s;
    for (const auto& [name, v] : fields()) s += std::string(name) + "=" + std::to_string(v) + " ";
    return s + (timed ? "timed" : "untimed") + (cbr ? " cbr" : "");
  }
  std::vector<std::pair<const char*, std::uint64_t>> fields() const {
    return {{"ts_sync_loss", ts_sync_loss},
            {"sync_byte_error", sync_byte_error},
            {"pat_error", pat_error},
            {"cc_error", cc_error},
            {"pmt_error", pmt_error},
            {"pid_error", pid_error},
            {"transport_error", transport_error},
            {"crc_error", crc_error},
            {"pcr_repetition", pcr_repetition},
            {"pcr_discontinuity", pcr_discontinuity},
            {"pcr_accuracy", pcr_accuracy},
            {"pts_error", pts_error}};
  }
};

namespace tr101290_detail {

struct Pkt {
  std::span<const std::uint8_t> b;  // 188 bytes
  bool sync() const { return b[0] == 0x47; }
  bool tei() const { return (b[1] & 0x80) != 0; }
  bool pusi() const { return (b[1] & 0x40) != 0; }
  std::uint16_t pid() const { return static_cast<std::uint16_t>(((b[1] & 0x1F) << 8) | b[2]); }
  unsigned scrambling() const { return b[3] >> 6; }
  unsigned afc() const { return (b[3] >> 4) & 3; }
  unsigned cc() const { return b[3] & 15; }
  bool has_payload() const { return afc() & 1; }
  std::size_t af_len() const { return (afc() & 2) ? std::min<std::size_t>(b[4], 183) : 0; }
  bool discontinuity() const { return (afc() & 2) && b[4] > 0 && (b[5] & 0x80); }
  std::optional<std::int64_t> pcr() const {
    if (!(afc() & 2) || b[4] < 7 || !(b[5] & 0x10)) return std::nullopt;
    const std::int64_t base = (std::int64_t{b[6]} << 25) | (std::int64_t{b[7]} << 17) |
                              (std::int64_t{b[8]} << 9) | (std::int64_t{b[9]} << 1) | (b[10] >> 7);
    const std::int64_t ext = ((b[10] & 1) << 8) | b[11];
    return base * 300 + ext;
  }
  std::span<const std::uint8_t> payload() const {
    const std::size_t start = 4 + ((afc() & 2) ? 1 + af_len() : 0);
    if (!has_payload() || start >= 188) return {};
    return b.subspan(start);
  }
};

inline constexpr std::int64_t kPcrWrap = (std::int64_t{1} << 33) * 300;

/// One section collector per PID (sections may span packets).
struct SectionCollector {
  std::vector<std::uint8_t> buf;
  bool active = false;
  template <class F>
  void feed(const Pkt& p, F&& on_section) {
    auto pl = p.payload();
    if (pl.empty()) return;
    if (p.pusi()) {
      const std::size_t ptr = pl[0];
      if (active && ptr > 0) append(pl.subspan(1, std::min(ptr, pl.size() - 1)), on_section);
      buf.clear();
      active = 1 + ptr < pl.size();
      if (active) append(pl.subspan(1 + ptr), on_section);
    } else if (active) {
      append(pl, on_section);
    }
  }
  template <class F>
  void append(std::span<const std::uint8_t> d, F&& on_section) {
    buf.insert(buf.end(), d.begin(), d.end());
    while (active && buf.size() >= 3) {
      if (buf[0] == 0xFF) return void(active = false);  // stuffing
      const std::size_t len = 3 + (((buf[1] & 0x0F) << 8) | buf[2]);
      if (buf.size() < len) return;
      on_section(std::span<const std::uint8_t>(buf.data(), len));
      buf.erase(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(len));
    }
  }
};

}  // namespace tr101290_detail

/// Checks `bytes` (188-byte packets, or `record` bytes each with the packet at
/// `prefix`). `pid_timeout_s` is the user-specified period of indicator 1.6.
inline Tr101290Counts check_tr101290(std::span<const std::uint8_t> bytes, std::size_t record = 188,
                                     std::size_t prefix = 0, double pid_timeout_s = 5.0) {
  using namespace tr101290_detail;
  Tr101290Counts c;
  std::vector<Pkt> pk;
  for (std::size_t i = 0; i + record <= bytes.size(); i += record)
    pk.push_back(Pkt{bytes.subspan(i + prefix, 188)});
  c.packets = pk.size();

  // The clock: PCRs of the first PID that carries any (PMT's PCR_PID is preferred below).
  std::map<std::uint16_t, std::vector<std::pair<std::size_t, std::int64_t>>>
      pcrs;  // pid -> (index, pcr unwrapped)
  for (std::size_t i = 0; i < pk.size(); ++i) {
    if (!pk[i].sync()) continue;
    if (auto v = pk[i].pcr()) {
      auto& list = pcrs[pk[i].pid()];
      std::int64_t t = *v;
      if (!list.empty()) {
        const std::int64_t prev = list.back().second;
        while (t < prev - kPcrWrap / 2) t += kPcrWrap;
      }
      list.emplace_back(i, t);
    }
  }

  // PSI pass: PAT/PMT presence, CRCs, table ids, PCR PIDs and ES listings.
  std::map<std::uint16_t, SectionCollector> coll;
  std::set<std::uint16_t> pmt_pids;
  std::map<std::uint16_t, std::size_t> es_listed_at;  // ES pid -> first packet index where listed
  std::optional<std::uint16_t> clock_pid;
  std::vector<std::pair<std::uint16_t, std::size_t>> psi_seen;  // (pid, index) of section starts
  for (std::size_t i = 0; i < pk.size(); ++i) {
    const Pkt& p = pk[i];
    if (!p.sync()) continue;
    const std::uint16_t pid = p.pid();
    if (pid != 0 && !pmt_pids.count(pid)) continue;
    if (p.scrambling() != 0) {
      pid == 0 ? ++c.pat_error : ++c.pmt_error;
      continue;
    }
    if (p.tei()) continue;
    coll[pid].feed(p, [&](std::span<const std::uint8_t> s) {
      if (core::crc32_mpeg2(s) != 0) return void(++c.crc_error);
      if (pid == 0) {
        if (s[0] != 0x00) return void(++c.pat_error);
        psi_seen.emplace_back(0, i);
        for (std::size_t k = 8; k + 4 <= s.size() - 4; k += 4) {
          const std::uint16_t prog = static_cast<std::uint16_t>((s[k] << 8) | s[k + 1]);
          const std::uint16_t ppid = static_cast<std::uint16_t>(((s[k + 2] & 0x1F) << 8) | s[k + 3]);
          if (prog != 0) pmt_pids.insert(ppid);
        }
      } else if (s[0] == 0x02 && s.size() >= 16) {
        psi_seen.emplace_back(pid, i);
        const std::uint16_t pcr_pid = static_cast<std::uint16_t>(((s[8] & 0x1F) << 8) | s[9]);
        if (!clock_pid && pcrs.count(pcr_pid)) clock_pid = pcr_pid;
        std::size_t k = 12 + (((s[10] & 0x0F) << 8) | s[11]);
        while (k + 5 <= s.size() - 4) {
          const std::uint16_t es = static_cast<std::uint16_t>(((s[k + 1] & 0x1F) << 8) | s[k + 2]);
          es_listed_at.emplace(es, i);
          k += 5 + (((s[k + 3] & 0x0F) << 8) | s[k + 4]);
        }
      }
    });
  }
  if (!clock_pid && !pcrs.empty()) {
    clock_pid = std::max_element(pcrs.begin(), pcrs.end(), [](const auto& a, const auto& b) {
                  return a.second.size() < b.second.size();
                })->first;
  }

  // Packet times (seconds) from the clock PID, piecewise linear. A PCR that
  // the PCRs before and after it contradict (a damaged packet) is no time
  // (signts/ts/pcr_timeline.hpp); the PCR indicators below still see it.
  std::vector<double> t(pk.size(), 0.0);
  std::vector<std::pair<std::size_t, std::int64_t>> ref;
  if (clock_pid) {
    PcrTimeline timeline;
    std::int64_t unwrapped = 0;
    for (const auto& [i, p] : pcrs[*clock_pid])
      for (const PcrStep& s : timeline.add(i, wrap_mod(p, kPcrWrap), pk[i].discontinuity())) {
        unwrapped =
            s.kind == PcrStep::Kind::First ? s.wire : unwrapped + wrap_delta(unwrapped, s.wire, kPcrWrap);
        ref.emplace_back(static_cast<std::size_t>(s.index), unwrapped);
      }
  }
  if (ref.size() >= 2) {
    c.timed = true;
    std::size_t seg = 0;
    for (std::size_t i = 0; i < pk.size(); ++i) {
      while (seg + 2 < ref.size() && ref[seg + 1].first <= i) ++seg;
      const auto [i0, p0] = ref[seg];
      const auto [i1, p1] = ref[seg + 1];
      const double rate = i1 > i0 ? static_cast<double>(p1 - p0) / static_cast<double>(i1 - i0) : 0.0;
      t[i] = (static_cast<double>(p0) + rate * (static_cast<double>(i) - static_cast<double>(i0))) / 27e6;
    }
    // Constant rate: nearly every PCR (90 %) within 500 ns of the line through
    // the first and the last; then each PCR off that line is an accuracy error.
    const auto [ia, pa] = ref.front();
    const auto [ib, pb] = ref.back();
    const double slope = static_cast<double>(pb - pa) / static_cast<double>(ib - ia);
    auto off_line = [&](std::size_t i, std::int64_t p) {
      const double expect =
          static_cast<double>(pa) + slope * (static_cast<double>(i) - static_cast<double>(ia));
      return std::abs(static_cast<double>(p) - expect) > 13.5;  // 500 ns at 27 MHz
    };
    std::size_t off = 0;
    for (const auto& [i, p] : ref) off += off_line(i, p);
    c.cbr = ref.size() >= 3 && off * 10 <= ref.size();
    if (c.cbr)
      for (const auto& [pid, list] : pcrs)
        for (const auto& [i, p] : list) c.pcr_accuracy += off_line(i, p);
  }

  // Per-packet indicators.
  std::map<std::uint16_t, int> last_cc, dup;
  std::map<std::uint16_t, double> last_pts_arrival;
  std::map<std::uint16_t, std::optional<std::int64_t>> last_pcr;
  std::map<std::uint16_t, double> last_pcr_arrival;
  int bad_run = 0;
  for (std::size_t i = 0; i < pk.size(); ++i) {
    const Pkt& p = pk[i];
    if (!p.sync()) {
      ++c.sync_byte_error;
      if (++bad_run == 2) ++c.ts_sync_loss;
      continue;
    }
    bad_run = 0;
    if (p.tei()) {
      ++c.transport_error;
      continue;
    }
    const std::uint16_t pid = p.pid();
    if (pid == 0x1FFF) continue;
    if (p.has_payload()) {  // 1.4 continuity
      if (auto it = last_cc.find(pid); it != last_cc.end() && !p.discontinuity()) {
        const int want = (it->second + 1) & 15;
        if (static_cast<int>(p.cc()) == it->second) {
          if (++dup[pid] > 1) ++c.cc_error;
        } else {
          if (static_cast<int>(p.cc()) != want) ++c.cc_error;
          dup[pid] = 0;
        }
      }
      last_cc[pid] = static_cast<int>(p.cc());
    }
    if (auto v = p.pcr(); v && c.timed) {  // 2.3
      if (auto lp = last_pcr[pid]) {
        std::int64_t d = *v - *lp;
        if (d < -kPcrWrap / 2) d += kPcrWrap;
        if (t[i] - last_pcr_arrival[pid] > 0.1) ++c.pcr_repetition;
        if (!p.discontinuity() && (d < 0 || d > 27'000'000 / 10)) ++c.pcr_discontinuity;
      }
      last_pcr[pid] = *v;
      last_pcr_arrival[pid] = t[i];
    }
    if (c.timed && p.pusi() && p.scrambling() == 0 && !pmt_pids.count(pid) && pid != 0) {  // 2.5
      auto pl = p.payload();
      if (pl.size() >= 9 && pl[0] == 0 && pl[1] == 0 && pl[2] == 1 && (pl[7] & 0x80)) {
        if (auto it = last_pts_arrival.find(pid); it != last_pts_arrival.end() && t[i] - it->second > 0.7)
          ++c.pts_error;
        last_pts_arrival[pid] = t[i];
      }
    }
  }
  if (c.timed) {
    // 1.3 / 1.5: gaps between PAT / PMT sections, 1.6: gaps of listed ES PIDs.
    std::map<std::uint16_t, double> prev;
    for (const auto& [pid, i] : psi_seen) {
      if (auto it = prev.find(pid); it != prev.end() && t[i] - it->second > 0.5)
        pid == 0 ? ++c.pat_error : ++c.pmt_error;
      prev[pid] = t[i];
    }
    std::map<std::uint16_t, double> seen_at;
    for (const auto& [pid, listed] : es_listed_at) seen_at[pid] = t[listed];
    for (std::size_t i = 0; i < pk.size(); ++i) {
      if (!pk[i].sync()) continue;
      auto it = seen_at.find(pk[i].pid());
      if (it == seen_at.end() || i < es_listed_at[pk[i].pid()]) continue;
      if (t[i] - it->second > pid_timeout_s) ++c.pid_error;
      it->second = t[i];
    }
    const double end = pk.empty() ? 0 : t.back();
    for (const auto& [pid, when] : seen_at)
      if (end - when > pid_timeout_s) ++c.pid_error;
  }
  return c;
}

}  // namespace signts::ts::test
