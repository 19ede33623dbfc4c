// SPDX-License-Identifier: MIT
// BitrateAnalyzer: see the READ ME FIRST block in signts/ts/bitrate.hpp.
#include <algorithm>
#include <array>
#include <cstdio>
#include <deque>

#include "signts/ts/bitrate.hpp"
#include "signts/ts/demux.hpp"
#include "signts/ts/pcr_timeline.hpp"

namespace signts::ts {

using core::Error;
using core::ErrorCode;
using core::Result;

namespace {
constexpr std::size_t kPrerollLimit = std::size_t{1} << 20;
constexpr std::uint64_t kPatSectionsBeforeDecision = 5;  // PSI has repeated a few times by then
constexpr double kBitsPerPacket = 188.0 * 8.0;
constexpr std::int64_t kPcrRepetition = kPcrHz / 10;  // TR 101 290 2.3a: a PCR at least every 100 ms
constexpr std::size_t kMaxIntervalPids = std::size_t{1} << 21;  // 4 MB of PIDs: a 10 s interval at 300 Mbit/s

double rate(std::uint64_t packets, std::int64_t ticks) {
  return ticks <= 0 ? 0.0
                    : static_cast<double>(packets) * kBitsPerPacket * kPcrHz / static_cast<double>(ticks);
}

struct PidAcc {
  std::uint64_t packets = 0, timed = 0, cc_errors = 0, pcr_count = 0, windows = 0;
  double min_bps = 0, max_bps = -1;
  WindowRef max_window;
  std::uint64_t over = 0;     // window positions over a budget (either alignment)
  std::uint64_t over_at = 0;  // the window position (the windows count) last counted in `over`
  std::optional<WindowRef> first_over;
  bool seen = false;
};

struct Interval {
  std::int64_t ticks = 0;
  std::int64_t start_ticks = 0;  // on the concatenated timeline
  std::uint64_t first_packet = 0;
  std::vector<std::pair<std::uint16_t, std::uint32_t>> counts;
};

struct PreRecord {
  std::uint64_t index;
  std::int64_t pcr_wire;
  std::uint16_t pid;
  bool has_pcr;
  bool discontinuity;
};
}  // namespace

struct BitrateAnalyzer::Impl {
  BitrateConfig cfg;
  WindowSink sink;
  ProgramMap psi;
  ContinuityChecker cc;
  // Per-PID state, one row for each PID seen, found through a 16 KB index
  // (a tiny input does not pay for 8192 rows; rows are made only in feed()).
  struct PidRow {
    PidAcc acc;
    std::uint64_t preroll_pcrs = 0;
    std::uint32_t cur = 0;
    std::uint64_t win_counts = 0;
    double front_counts = 0;  // the cut interval's counts, during evaluate_window
    std::uint64_t tumble_counts = 0;
    std::uint32_t sub = 0;  // counts of one piece of a sparse interval (close_interval)
    // Registered as motion in some window: a later PMT without it (a second
    // recording joined on) leaves it motion, so that its budget still applies.
    bool was_motion = false;
    // A motion stream a remux left without its 'SGNT' registration is found, as
    // demux finds it, by a PES that starts with a stream header: the first 64
    // PES of every PID are looked at.
    std::uint8_t content_tries = 0;
  };
  std::array<std::uint16_t, kMaxPid + 1> row_of{};  // 1 + index into rows (0: not seen)
  std::vector<PidRow> rows;
  void make_row(std::uint16_t pid) {
    if (row_of[pid] != 0) return;
    rows.emplace_back();
    row_of[pid] = static_cast<std::uint16_t>(rows.size());
  }
  PidRow& at(std::uint16_t pid) { return rows[row_of[pid] - 1u]; }
  const PidRow& at(std::uint16_t pid) const { return rows[row_of[pid] - 1u]; }
  std::vector<std::uint16_t> seen;
  std::uint64_t packets = 0;

  std::optional<std::uint16_t> ref;
  bool decided = false;
  std::string reason;
  bool program_missing = false;  // --program names no programme of the stream
  std::vector<PreRecord> preroll;

  PcrTimeline pcrs;  // the PCR rules the muxer's clock uses too
  bool have_pcr = false;
  std::vector<std::uint16_t> touched;
  // While the timeline holds a suspect PCR, the counts before it wait here:
  // they join the next interval when it is rejected, and are dropped (the
  // interval across a break has no time) when it is confirmed.
  std::vector<std::pair<std::uint16_t, std::uint32_t>> held_counts;
  std::uint64_t held_total = 0;
  // The PID of each packet of the current interval, in order, so that a long
  // (sparse) interval is timed packet by packet, by index, as the muxer's
  // clock times it, not as if each PID's packets were spread evenly over it.
  // Bounded: past kMaxIntervalPids packets an interval falls back to the even spread.
  std::vector<std::uint16_t> cur_pids, held_pids;
  bool pids_overflow = false;
  std::uint64_t cur_first = 0;
  std::int64_t timeline = 0;  // timed ticks so far
  std::uint64_t pcr_count = 0, breaks = 0, wraps = 0, segments = 0, windows = 0;
  std::uint64_t cur_total = 0;                        // packets since the last reference PCR
  std::uint64_t intervals = 0, sparse_intervals = 0;  // timed; over 100 ms
  std::int64_t max_interval = 0;

  std::deque<Interval> win;
  std::int64_t win_ticks = 0;
  std::int64_t window_ticks = 0;

  Interval tumble;  // counts merged into a dense map on emit
  std::vector<std::uint16_t> tumble_touched;

  void count(std::uint16_t pid, std::uint64_t index);
  void timing(const PreRecord& r);
  void time_in_interval(PidRow& row, std::uint16_t pid);
  void on_reference_pcr(const PreRecord& r);
  void on_step(const PcrStep& s, bool keep_current);
  void hold_current();
  void release_held();
  void close_interval(std::int64_t ticks);
  void segment_break(bool drop_current);
  void push_window(Interval iv);
  void evaluate_window(const Interval& partial, double cut, double start_ticks, bool count_window);
  void add_tumble(const Interval& iv);
  void emit_tumble();
  void maybe_decide(bool force);
  void decide(std::optional<std::uint16_t> pid, std::string why);
  BitrateReport build();
};

BitrateAnalyzer::BitrateAnalyzer(BitrateConfig config, WindowSink sink) : impl_(std::make_unique<Impl>()) {
  impl_->cfg = std::move(config);
  impl_->sink = std::move(sink);
  impl_->window_ticks = static_cast<std::int64_t>(impl_->cfg.window_s * kPcrHz);
  impl_->pcrs = PcrTimeline(PcrTimelineRules{.max_step_s = impl_->cfg.max_pcr_gap_s});
  if (impl_->cfg.pcr_pid) impl_->decide(impl_->cfg.pcr_pid, "given");
}
BitrateAnalyzer::~BitrateAnalyzer() = default;
BitrateAnalyzer::BitrateAnalyzer(BitrateAnalyzer&&) noexcept = default;
BitrateAnalyzer& BitrateAnalyzer::operator=(BitrateAnalyzer&&) noexcept = default;

void BitrateAnalyzer::feed(std::span<const std::uint8_t, kPacketSize> bytes, std::uint64_t index) {
  feed_packet(bytes, index, false);
}
void BitrateAnalyzer::feed_borrowed(std::span<const std::uint8_t, kPacketSize> bytes, std::uint64_t index) {
  feed_packet(bytes, index, true);
}
void BitrateAnalyzer::keep_borrowed() { impl_->cc.keep_borrowed(); }

// What feed_packet() does for most packets of a broadcast, fused into one
// loop (its calls were three quarters of `signts bitrate`'s main thread):
// sync byte, afc 01 (so no PCR and nothing to validate), a PID with a row
// that PSI does not watch, the next CC; then count and time it. Anything
// else, and everything before the reference PID is decided, takes the full path.
void BitrateAnalyzer::feed_block(const RecordBlock& block, PacketFormat format) {
  Impl& m = *impl_;
  const std::uint8_t* p = block.bytes.data() + format.prefix;
  for (std::size_t i = 0; i < block.count; ++i, p += format.record_size) {
    const auto pid = static_cast<std::uint16_t>(((p[1] & 0x1F) << 8) | p[2]);
    const std::uint16_t row = m.row_of[pid];
    if (p[0] != kSyncByte || (p[3] & 0x30) != 0x10 || row == 0 || !m.decided || pid == kPatPid ||
        m.psi.is_pmt_pid(pid) || ((p[1] & 0x40) != 0 && m.rows[row - 1u].content_tries < 64) ||
        (pid != kNullPid && !m.cc.advance_borrowed(pid, p))) {
      feed_packet(std::span<const std::uint8_t, kPacketSize>(p, kPacketSize), block.first_index + i, true);
      continue;
    }
    ++m.packets;
    Impl::PidRow& r = m.rows[row - 1u];
    ++r.acc.packets;  // a row is made by the first packet's count(): seen
    if (m.have_pcr) m.time_in_interval(r, pid);
  }
}

void BitrateAnalyzer::feed_packet(std::span<const std::uint8_t, kPacketSize> bytes, std::uint64_t index,
                                  bool borrowed) {
  Impl& m = *impl_;
  ++m.packets;
  PreRecord r{index, 0, raw_pid(bytes), false, false};
  m.make_row(r.pid);
  auto view = PacketView::parse(bytes);
  if (view) {
    if (m.cc.check(*view, borrowed) == CcStatus::Error) ++m.at(r.pid).acc.cc_errors;
    if (m.psi.feed(*view, index, CcStatus::Ok) && !m.decided) m.maybe_decide(false);
    if (auto& row = m.at(r.pid); view->pusi() && row.content_tries < 64 && !row.was_motion &&
                                 r.pid != kNullPid && r.pid != kPatPid && !m.psi.is_pmt_pid(r.pid)) {
      ++row.content_tries;
      row.was_motion = starts_motion_stream(*view);
    }
    // PCR_flag straight from the bytes: most packets have no adaptation field.
    const bool pcr_flag = view->adaptation_field_length() > 0 && (bytes[5] & 0x10) != 0;
    if (auto pcr = pcr_flag ? view->pcr() : std::nullopt) {
      r.has_pcr = true;
      r.pcr_wire = pcr->ticks;
      r.discontinuity = view->discontinuity_indicator();
      ++m.at(r.pid).acc.pcr_count;
    }
  }
  m.count(r.pid, index);
  if (m.decided) return m.timing(r);
  m.preroll.push_back(r);
  if (r.has_pcr) {  // the choice may wait for PCRs on the PCR_PID (choose_pcr_pid)
    ++m.at(r.pid).preroll_pcrs;
    m.maybe_decide(false);
    if (m.decided) return;
  }
  if (m.preroll.size() >= kPrerollLimit) m.maybe_decide(true);
}

void BitrateAnalyzer::Impl::count(std::uint16_t pid, std::uint64_t) {
  PidAcc& a = at(pid).acc;
  if (!a.seen) {
    a.seen = true;
    seen.push_back(pid);
  }
  ++a.packets;
}

// The reference PID by the rules the muxer's clock uses (choose_pcr_pid):
// the PCR_PID of the chosen (or first) programme when it carries PCRs, else
// the PID that carries them. Waits for the PSI and a few PCRs, or `force`.
void BitrateAnalyzer::Impl::maybe_decide(bool force) {
  std::vector<std::uint16_t> pcr_pids;
  for (std::uint16_t pid : seen)
    if (at(pid).preroll_pcrs > 0) pcr_pids.push_back(pid);
  const auto count = [&](std::uint16_t pid) { return row_of[pid] == 0 ? 0 : at(pid).preroll_pcrs; };
  auto take = [&](const PcrPidChoice& c, const PmtTable* pmt) {
    using From = PcrPidChoice::From;
    if (c.from == From::Declared)
      return decide(c.pid, "PCR_PID of programme " + std::to_string(pmt->program_number));
    if (pmt == nullptr && cfg.program)
      return decide(c.pid, "the PID with most PCRs (programme " + std::to_string(*cfg.program) +
                               " is not in the stream)");
    if (c.from == From::Input || pmt == nullptr)
      return decide(c.pid, "the PID with most PCRs (no programme declares a usable PCR_PID)");
    char b[160];
    std::snprintf(b, sizeof b, "the PID of programme %u with most PCRs (its PCR_PID %s)",
                  static_cast<unsigned>(pmt->program_number),
                  pmt->pcr_pid == kNullPid ? "is 0x1FFF" : "carries no PCR");
    decide(c.pid, b);
  };
  std::vector<const PmtTable*> pmts;
  if (cfg.program) {
    const PmtTable* pmt = psi.pmt(*cfg.program);
    if (pmt == nullptr && !force) return;
    pmts.push_back(pmt);
  } else {
    const auto& pat = psi.pat();
    if (!pat && !force) return;
    bool all_seen = true;
    if (pat)
      for (const PatProgram& p : pat->programs)
        all_seen &= p.program_number == 0 || psi.pmt(p.program_number);
    if (!all_seen && !force && psi.stats().pat_sections < kPatSectionsBeforeDecision) return;
    if (pat)
      for (const PatProgram& p : pat->programs)
        if (const PmtTable* pmt = p.program_number ? psi.pmt(p.program_number) : nullptr) pmts.push_back(pmt);
    if (pmts.empty()) pmts.push_back(nullptr);
  }
  // A programme's declared PCR_PID first, in PAT order: the first programme's,
  // as the muxer chooses its clock, even when a later programme's PCR_PID
  // shows its second PCR first (it took that one); while the first's has not
  // shown two yet, wait (until forced: then the next that has).
  for (const PmtTable* pmt : pmts) {
    if (pmt == nullptr || pmt->pcr_pid == kNullPid) continue;
    if (count(pmt->pcr_pid) >= 2) return take(PcrPidChoice{pmt->pcr_pid, PcrPidChoice::From::Declared}, pmt);
    if (!force) return;
  }
  if (cfg.program && pmts.front() == nullptr && force) program_missing = true;
  for (const PmtTable* pmt : pmts)
    if (auto c = choose_pcr_pid(pmt, pcr_pids, count, force)) return take(*c, pmt);
  if (force) decide(std::nullopt, "no PCR seen");
}

void BitrateAnalyzer::Impl::decide(std::optional<std::uint16_t> pid, std::string why) {
  decided = true;
  ref = pid;
  reason = std::move(why);
  std::vector<PreRecord> replay;
  replay.swap(preroll);
  for (const PreRecord& r : replay) timing(r);
}

// Per packet once the reference is known: a reference PCR closes the
// interval before it, then the packet counts in the interval it opens.
void BitrateAnalyzer::Impl::timing(const PreRecord& r) {
  if (ref && r.pid == *ref && r.has_pcr) on_reference_pcr(r);
  if (!have_pcr) return;  // before the first reference PCR: untimed
  time_in_interval(at(r.pid), r.pid);
}

// The packet counts in the interval the last reference PCR opened.
void BitrateAnalyzer::Impl::time_in_interval(PidRow& row, std::uint16_t pid) {
  ++cur_total;
  if (cur_pids.size() < kMaxIntervalPids)
    cur_pids.push_back(pid);
  else
    pids_overflow = true;
  if (row.cur++ == 0) touched.push_back(pid);
}

void BitrateAnalyzer::Impl::on_reference_pcr(const PreRecord& r) {
  ++pcr_count;
  const bool was_held = pcrs.holding();  // the counts before the suspect wait in held_*
  const PcrSteps steps = pcrs.add(r.index, r.pcr_wire, r.discontinuity);
  if (was_held) {
    if (steps.count == 0) {  // the suspect was replaced by this PCR: all counts so far wait
      hold_current();
      return;
    }
    if (steps.count == 1) {  // rejected: its packets belong to the interval that goes on
      release_held();
    } else {  // confirmed: the counts before it cross the break and have no time
      held_counts.clear();
      held_pids.clear();
      held_total = 0;
    }
    for (const PcrStep& s : steps) on_step(s, steps.count == 2);
    return;
  }
  for (const PcrStep& s : steps) on_step(s, false);
  if (pcrs.holding()) hold_current();
}

void BitrateAnalyzer::Impl::hold_current() {
  held_pids.insert(held_pids.end(), cur_pids.begin(), cur_pids.end());
  cur_pids.clear();
  for (std::uint16_t pid : touched) {
    held_counts.emplace_back(pid, at(pid).cur);
    at(pid).cur = 0;
  }
  touched.clear();
  held_total += cur_total;
  cur_total = 0;
}

void BitrateAnalyzer::Impl::release_held() {
  held_pids.insert(held_pids.end(), cur_pids.begin(), cur_pids.end());
  cur_pids.swap(held_pids);
  held_pids.clear();
  for (const auto& [pid, n] : held_counts) {
    if (at(pid).cur == 0) touched.push_back(pid);
    at(pid).cur += n;
  }
  cur_total += held_total;
  held_counts.clear();
  held_total = 0;
}

// `keep_current`: the packets counted so far are already the next
// interval's (a confirmed break, known one PCR late).
void BitrateAnalyzer::Impl::on_step(const PcrStep& s, bool keep_current) {
  switch (s.kind) {
    case PcrStep::Kind::First:
      have_pcr = true;
      ++segments;
      cur_total = 0;
      break;
    case PcrStep::Kind::Break:  // a new segment starts at this PCR
      segment_break(!keep_current);
      if (!keep_current) cur_total = 0;
      break;
    case PcrStep::Kind::Continue:
      wraps += s.wrapped;  // small forward step across 2^33 x 300
      ++intervals;
      sparse_intervals += s.delta > kPcrRepetition;
      max_interval = std::max(max_interval, s.delta);
      close_interval(s.delta);
      cur_total = 0;
      break;
  }
  cur_first = s.index;
}

void BitrateAnalyzer::Impl::close_interval(std::int64_t ticks) {
  const bool by_packet =
      ticks > kPcrRepetition && !pids_overflow && cur_pids.size() == cur_total && cur_pids.size() >= 2;
  if (by_packet) {  // sparse PCRs: pieces of at most 100 ms, each packet at its index's time
    const auto pieces = static_cast<std::size_t>((ticks + kPcrRepetition - 1) / kPcrRepetition);
    const std::size_t n = cur_pids.size();
    std::int64_t done_ticks = 0;
    for (std::size_t k = 0; k < pieces; ++k) {
      const std::size_t a = n * k / pieces, b = n * (k + 1) / pieces;
      const std::int64_t end_ticks =
          k + 1 == pieces ? ticks
                          : static_cast<std::int64_t>(static_cast<double>(ticks) * static_cast<double>(b) /
                                                      static_cast<double>(n));
      Interval piece;
      piece.ticks = end_ticks - done_ticks;
      piece.start_ticks = timeline + done_ticks;
      piece.first_packet = cur_first + a;
      std::vector<std::uint16_t> pids;
      for (std::size_t i = a; i < b; ++i)
        if (at(cur_pids[i]).sub++ == 0) pids.push_back(cur_pids[i]);
      piece.counts.reserve(pids.size());
      for (std::uint16_t pid : pids) {
        piece.counts.emplace_back(pid, at(pid).sub);
        at(pid).sub = 0;
      }
      done_ticks = end_ticks;
      if (piece.ticks <= 0) continue;
      add_tumble(piece);
      push_window(std::move(piece));
    }
    for (std::uint16_t pid : touched) {
      at(pid).acc.timed += at(pid).cur;
      at(pid).cur = 0;
    }
    touched.clear();
    timeline += ticks;
    cur_pids.clear();
    return;
  }
  cur_pids.clear();
  pids_overflow = false;
  Interval iv;
  iv.ticks = ticks;
  iv.start_ticks = timeline;
  iv.first_packet = cur_first;
  iv.counts.reserve(touched.size());
  for (std::uint16_t pid : touched) {
    iv.counts.emplace_back(pid, at(pid).cur);
    at(pid).acc.timed += at(pid).cur;
    at(pid).cur = 0;
  }
  touched.clear();
  timeline += ticks;
  add_tumble(iv);
  push_window(std::move(iv));
}

void BitrateAnalyzer::Impl::segment_break(bool drop_current) {
  ++breaks;
  ++segments;
  if (drop_current) {
    for (std::uint16_t pid : touched) at(pid).cur = 0;  // the interval across the break has no time
    touched.clear();
    cur_pids.clear();
    pids_overflow = false;
  }
  win.clear();
  for (PidRow& row : rows) row.win_counts = 0;
  win_ticks = 0;
  emit_tumble();
}

void BitrateAnalyzer::Impl::push_window(Interval iv) {
  win_ticks += iv.ticks;
  for (const auto& [pid, n] : iv.counts) at(pid).win_counts += n;
  win.push_back(std::move(iv));
  while (win.size() > 1 && win_ticks - win.front().ticks >= window_ticks) {
    win_ticks -= win.front().ticks;
    for (const auto& [pid, n] : win.front().counts) at(pid).win_counts -= n;
    win.pop_front();
  }
  if (win_ticks < window_ticks) return;
  // The window ending at this PCR (it starts inside the first interval), and
  // the one starting at the first PCR when it ends inside the last interval:
  // the busiest 1 s of piecewise-even packets lies at one of these positions.
  const Interval& front = win.front();
  const Interval& back = win.back();
  const std::int64_t excess = win_ticks - window_ticks;
  evaluate_window(front,
                  front.ticks > 0 ? static_cast<double>(excess) / static_cast<double>(front.ticks) : 0.0,
                  static_cast<double>(front.start_ticks + excess), true);
  if (win.size() > 1 && excess > 0 && excess < back.ticks)
    evaluate_window(back, static_cast<double>(excess) / static_cast<double>(back.ticks),
                    static_cast<double>(front.start_ticks), false);
}

// The window is exactly window_s long: it ends with the last interval and
// starts inside the first, whose packets count in proportion (they are spread
// evenly between its PCRs, as everywhere else).
void BitrateAnalyzer::Impl::evaluate_window(const Interval& partial, double cut, double start_ticks,
                                            bool count_window) {
  windows += count_window;
  for (const auto& [pid, n] : partial.counts) at(pid).front_counts = n;
  WindowRef w{start_ticks / kPcrHz, (start_ticks + static_cast<double>(window_ticks)) / kPcrHz,
              win.front().first_packet, 0};
  for (std::uint16_t pid : seen) {
    PidAcc& a = at(pid).acc;
    const double in_window =
        std::max(0.0, static_cast<double>(at(pid).win_counts) - cut * at(pid).front_counts);
    w.bps = in_window * kBitsPerPacket * kPcrHz / static_cast<double>(window_ticks);
    a.windows += count_window;
    if (a.max_bps < 0 || w.bps < a.min_bps) a.min_bps = w.bps;
    if (w.bps > a.max_bps) {
      a.max_bps = w.bps;
      a.max_window = w;
    }
    if (psi.kind(pid) == PidKind::Motion) at(pid).was_motion = true;
    for (const Budget& b : cfg.budgets) {
      const bool applies = b.motion ? at(pid).was_motion : b.pid == pid;
      if (!applies || w.bps <= b.bps) continue;
      // Both alignments of one position count once, as `windows` counts it.
      if (a.over_at != windows) {
        ++a.over;
        a.over_at = windows;
      }
      if (!a.first_over) a.first_over = w;
    }
  }
  for (const auto& [pid, n] : partial.counts) at(pid).front_counts = 0;
}

void BitrateAnalyzer::Impl::add_tumble(const Interval& iv) {
  if (tumble.ticks == 0) {
    tumble.start_ticks = iv.start_ticks;
    tumble.first_packet = iv.first_packet;
  }
  tumble.ticks += iv.ticks;
  for (const auto& [pid, n] : iv.counts) {
    if (at(pid).tumble_counts == 0) tumble_touched.push_back(pid);
    at(pid).tumble_counts += n;
  }
  if (tumble.ticks >= window_ticks) emit_tumble();
}

void BitrateAnalyzer::Impl::emit_tumble() {
  if (tumble.ticks > 0 && sink) {
    WindowSample s;
    s.span =
        WindowRef{static_cast<double>(tumble.start_ticks) / kPcrHz,
                  static_cast<double>(tumble.start_ticks + tumble.ticks) / kPcrHz, tumble.first_packet, 0};
    std::sort(tumble_touched.begin(), tumble_touched.end());
    std::uint64_t total = 0;
    for (std::uint16_t pid : tumble_touched) {
      s.pid_bps.emplace_back(pid, rate(at(pid).tumble_counts, tumble.ticks));
      total += at(pid).tumble_counts;
    }
    s.span.bps = rate(total, tumble.ticks);
    sink(s);
  }
  for (std::uint16_t pid : tumble_touched) at(pid).tumble_counts = 0;
  tumble_touched.clear();
  tumble = Interval{};
}

BitrateReport BitrateAnalyzer::Impl::build() {
  BitrateReport rep;
  rep.packets = packets;
  rep.window_s = cfg.window_s;
  rep.pcr_pid = ref.value_or(kNullPid);
  rep.program = ref ? psi.program_of(*ref) : 0;
  rep.pcr_pid_reason = reason;
  if (program_missing)
    rep.warnings.push_back("programme " + std::to_string(*cfg.program) +
                           " is not in the stream (no PMT for it): the time base is not its clock");
  rep.pcr_count = pcr_count;
  rep.pcr_discontinuities = breaks;
  rep.pcr_outliers = pcrs.outliers();
  rep.pcr_wraps = wraps;
  rep.segments = segments;
  rep.windows = windows;
  rep.pcr_intervals = intervals;
  rep.pcr_intervals_over_100ms = sparse_intervals;
  rep.pcr_interval_max_s = static_cast<double>(max_interval) / kPcrHz;
  if (sparse_intervals > 0) {
    char b[240];
    std::snprintf(b, sizeof b,
                  "PCR repetition: %llu of %llu PCR intervals on PID 0x%04X are over 100 ms (longest %.3f s; "
                  "TR 101 290 2.3a); rates are interpolated between the PCRs",
                  static_cast<unsigned long long>(sparse_intervals),
                  static_cast<unsigned long long>(intervals), ref.value_or(kNullPid), rep.pcr_interval_max_s);
    rep.warnings.emplace_back(b);
  }
  if (const std::uint64_t n = psi.stats().repaired_sections; n > 0)
    rep.warnings.push_back(
        std::to_string(n) +
        " PAT/PMT section(s) rebuilt from damaged copies (every copy failed its CRC; byte-wise "
        "majority of the copies, CRC verified): a damaged capture");
  if (rep.pcr_outliers > 0) {
    char b[240];
    std::snprintf(b, sizeof b,
                  "PCR: %llu PCR(s) on PID 0x%04X rejected as isolated outliers (off the timeline that the "
                  "PCRs before and after agree on: damaged packets)",
                  static_cast<unsigned long long>(rep.pcr_outliers), ref.value_or(kNullPid));
    rep.warnings.emplace_back(b);
  }
  std::uint64_t timed_total = 0;
  for (std::uint16_t pid : seen) timed_total += at(pid).acc.timed;
  if (timeline > 0) {
    rep.time_base = TimeBase::Pcr;
    rep.duration_s = static_cast<double>(timeline) / kPcrHz;
    rep.ts_bps = rate(timed_total, timeline);
    rep.untimed_packets = packets - std::min(packets, timed_total);
  } else if (cfg.assumed_ts_bps) {
    rep.time_base = TimeBase::AssumedRate;
    rep.ts_bps = *cfg.assumed_ts_bps;
    rep.duration_s = static_cast<double>(packets) * kBitsPerPacket / *cfg.assumed_ts_bps;
  }
  std::sort(seen.begin(), seen.end());
  for (std::uint16_t pid : seen) {
    const PidAcc& a = at(pid).acc;
    PidStats p;
    p.pid = pid;
    p.kind = psi.kind(pid);
    if (p.kind != PidKind::Motion && at(pid).was_motion) p.kind = PidKind::Motion;
    p.program = psi.program_of(pid);
    p.packets = a.packets;
    p.timed_packets = a.timed;
    p.share = packets ? static_cast<double>(a.packets) / static_cast<double>(packets) : 0;
    p.cc_errors = a.cc_errors;
    p.pcr_count = a.pcr_count;
    if (rep.time_base == TimeBase::Pcr) p.avg_bps = rate(a.timed, timeline);
    if (rep.time_base == TimeBase::AssumedRate) p.avg_bps = p.share * rep.ts_bps;
    const bool windowed = windows > 0 && a.max_bps >= 0;
    p.min_bps = !windowed ? p.avg_bps : a.windows < windows ? 0.0 : a.min_bps;
    p.max_bps = windowed ? a.max_bps : p.avg_bps;
    p.max_window = windowed ? a.max_window : WindowRef{0, rep.duration_s, 0, p.avg_bps};
    p.windows_over_budget = a.over;
    p.first_over_budget = a.first_over;
    rep.pids.push_back(p);
  }
  // A PID whose packets all lie outside the timeline (an M2TS's padding after
  // the last PCR) has a share and no rate: say why it reads 0 kbit/s.
  std::string untimed_pids;
  if (rep.untimed_packets > 0)
    for (const PidStats& p : rep.pids)
      if (p.packets > 0 && p.timed_packets == 0) {
        char b[16];
        std::snprintf(b, sizeof b, "%s0x%04X", untimed_pids.empty() ? "" : ", ", p.pid);
        untimed_pids += b;
      }
  if (!untimed_pids.empty())
    rep.warnings.push_back("PID(s) " + untimed_pids +
                           ": every packet lies outside the PCR timeline (before the first PCR or after the "
                           "last): they count in the shares, and their rate reads 0 kbit/s");
  if (const PidStats* n = rep.find(kNullPid)) {
    rep.null_bps = n->avg_bps;
    rep.null_share = n->share;
  }
  return rep;
}

BitrateReport BitrateAnalyzer::report() {
  if (!impl_->decided) impl_->maybe_decide(true);
  if (impl_->pcrs.finish()) impl_->release_held();  // nothing confirmed the last suspect
  impl_->emit_tumble();
  return impl_->build();
}

const PidStats* BitrateReport::find(std::uint16_t pid) const {
  for (const PidStats& p : pids)
    if (p.pid == pid) return &p;
  return nullptr;
}

Result<void> BitrateConfig::validate() const {
  if (!(window_s >= 0.01 && window_s <= 3600))
    return core::Error(core::ErrorCode::InvalidConfig, "window must be between 0.01 s and 3600 s");
  if (!(max_pcr_gap_s > 0))
    return core::Error(core::ErrorCode::InvalidConfig, "max PCR gap must be positive");
  if (assumed_ts_bps && !(*assumed_ts_bps > 0))
    return core::Error(core::ErrorCode::InvalidConfig, "assumed TS rate must be positive");
  return {};
}

Result<BitrateReport> analyze_bitrate(PacketReader& reader, const BitrateConfig& config, WindowSink sink) {
  SIGNTS_RETURN_IF_ERROR(config.validate());
  BitrateAnalyzer a(config, std::move(sink));
  const PacketFormat f = reader.format();
  for (;;) {            // large blocks straight from the read buffer
    a.keep_borrowed();  // the block before is valid until this call
    SIGNTS_ASSIGN_OR_RETURN(const RecordBlock b, reader.next_block(std::size_t{1} << 14));
    if (b.count == 0) break;
    a.feed_block(b, f);
  }
  BitrateReport r = a.report();
  r.reader = reader.stats();
  return r;
}

std::string_view to_string(TimeBase t) {
  switch (t) {
    case TimeBase::Pcr:
      return "pcr";
    case TimeBase::AssumedRate:
      return "assumed_ts_rate";
    case TimeBase::None:
      return "none";
  }
  return "none";
}

}  // namespace signts::ts
