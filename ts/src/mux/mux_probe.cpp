// SPDX-License-Identifier: MIT
// Probe: the look-ahead at the head of the input (see mux_engine.hpp).
#include "mux_engine.hpp"

namespace signts::ts::detail {

// A new input PMT of our programme (a version change), or a PAT that moved it
// to another PID: checked now, applied when the emitter reaches where the new
// section starts (apply_pmt_changes).
Result<void> MuxEngine::on_pmt_change() {
  const PmtTable* pmt = psi_.pmt(program_);
  const std::uint16_t pid = psi_.pmt_pid(program_).value_or(read_pmt_pid_);
  if (pmt == nullptr || (pid == read_pmt_pid_ && *pmt == last_input_pmt_)) return {};
  SIGNTS_RETURN_IF_ERROR(add_motion_stream(*pmt, es_));  // its errors at the packet that brought it
  std::uint64_t at = tail_ - 1;
  for (const Section& sec : psi_.last_sections()) at = std::min(at, sec.first_packet_index);
  if (pid != read_pmt_pid_) {
    stats_.warnings.push_back("packet " + std::to_string(at) + ": the PAT moves programme " +
                              std::to_string(program_) + "'s PMT from PID " + hex_pid(read_pmt_pid_) +
                              " to " + hex_pid(pid) + "; the motion stream's entry goes with it");
    read_pmt_pid_ = pid;
    mark_from(at, pid);
  }
  last_input_pmt_ = *pmt;
  pmt_changes_.push_back({at, pid, *pmt});
  return {};
}

// From `index` on, the emitter's PMT is the one the input has there.
Result<void> MuxEngine::apply_pmt_changes(std::uint64_t index) {
  while (!pmt_changes_.empty() && pmt_changes_.front().at <= index) {
    const PmtChange& c = pmt_changes_.front();
    if (c.pmt_pid != pmt_pid_) {
      pmt_pid_ = c.pmt_pid;
      pmt_->move_to(c.pmt_pid);
    }
    SIGNTS_RETURN_IF_ERROR(pmt_->set_input(c.table, es_));
    stats_.pmt_versions = pmt_->versions();
    pmt_changes_.pop_front();
  }
  return {};
}

// How many records the near look-ahead spans, and how long a stretch without
// a free slot counts: the input's packet rate over the stretch from `index`
// to the last record the clock times.
void MuxEngine::measure_near(std::uint64_t index) {
  near_measured_at_ = index;
  const std::uint64_t last = std::min(clock_.known_end(), tail_);
  if (last <= index + 1) return;
  const auto a = clock_.time_of(index, false), b = clock_.time_of(last - 1, false);
  if (!a || !b || b->ticks - a->ticks < kPcrHz / 10) return;  // too short a stretch to measure
  const double per_s =
      static_cast<double>(last - 1 - index) * kPcrHz / static_cast<double>(b->ticks - a->ticks);
  near_records_ =
      std::max<std::uint64_t>(1, static_cast<std::uint64_t>(per_s * MotionScheduler::kNearHorizonS));
  near_gap_records_ =
      std::max<std::uint64_t>(1, static_cast<std::uint64_t>(per_s * MotionScheduler::kNearGapS));
}

std::int64_t MuxEngine::send_before(std::uint64_t index) {
  if (!near_on_) return INT64_MIN;
  if (near_records_ == 0 || index >= near_measured_at_ + kNearRemeasure) measure_near(index);
  if (near_records_ == 0) return INT64_MIN;
  near_last_free_ = std::max(near_last_free_, index);
  const std::uint64_t end = std::min(index + near_records_, tail_);
  for (; near_mark_ < marks_.size() && marks_[near_mark_] < end; ++near_mark_) {
    const std::uint64_t m = marks_[near_mark_];
    if (m <= near_last_free_ || !free_[slot(m).pid()]) continue;
    if (m - near_last_free_ > near_gap_records_) near_gaps_.emplace_back(near_last_free_, m);
    near_last_free_ = m;
  }
  while (!near_gaps_.empty() && near_gaps_.front().second <= index) near_gaps_.pop_front();
  if (near_gaps_.empty()) return INT64_MIN;
  const auto gap_end = clock_.time_of(near_gaps_.front().second, false);
  if (!gap_end) return INT64_MIN;
  return gap_end->ticks - cfg_lead() + static_cast<std::int64_t>(MotionScheduler::kNearMarginS * kPcrHz);
}

// The emitter looks at `pid`'s slots from `from` on (a PMT PID the PAT moved
// to): the records of it already read get their marks, in order.
void MuxEngine::mark_from(std::uint64_t from, std::uint16_t pid) {
  if (slow_[pid]) return;
  slow_[pid] = true;
  if (all_slow_) return;
  const auto mid = static_cast<std::ptrdiff_t>(marks_.size());
  for (std::uint64_t k = std::max(from, front_); k < tail_; ++k)
    if (slot(k).pid() == pid) marks_.push_back(k);
  std::inplace_merge(marks_.begin() + static_cast<std::ptrdiff_t>(mark_head_), marks_.begin() + mid,
                     marks_.end());
  near_mark_ = mark_head_;  // scanned again: the free slots seen stay seen (near_last_free_)
}

std::optional<std::uint16_t> MuxEngine::choose_program(bool forced) const {
  if (cfg_.program) return psi_.pmt(*cfg_.program) ? cfg_.program : std::nullopt;
  const auto& pat = psi_.pat();
  if (!pat) return std::nullopt;
  bool all = true;
  for (const PatProgram& p : pat->programs)
    all &= p.program_number == 0 || psi_.pmt(p.program_number) != nullptr;
  if (!all && !forced && psi_.stats().pat_sections < kPatRepeatsBeforeChoice) return std::nullopt;
  auto scrambled_video = [&](const PmtTable& pmt) {
    return std::any_of(pmt.streams.begin(), pmt.streams.end(), [&](const PmtStream& es) {
      return classify_stream(es) == StreamKind::Video && scrambled_[es.pid];
    });
  };
  auto has_video = [&](const PmtTable& pmt) {
    return std::any_of(pmt.streams.begin(), pmt.streams.end(),
                       [&](const PmtStream& es) { return classify_stream(es) == StreamKind::Video; });
  };
  // A television programme with its video in the clear first, then one in the
  // clear without video (a radio service: an FFmpeg multi-programme file put
  // one first), then a scrambled one.
  for (const int tier : {0, 1, 2})
    for (const PatProgram& p : pat->programs) {
      const PmtTable* pmt = p.program_number ? psi_.pmt(p.program_number) : nullptr;
      if (pmt == nullptr || pmt->pcr_pid == kNullPid) continue;
      if (tier < 2 && scrambled_video(*pmt)) continue;
      if (tier == 0 && !has_video(*pmt)) continue;
      return p.program_number;
    }
  for (const PatProgram& p : pat->programs)
    if (p.program_number && psi_.pmt(p.program_number)) return p.program_number;
  return std::nullopt;
}

// Frame 0 goes at the first video PTS. Without a readable video PTS (no
// video, or video scrambled at TS level) the first audio PTS, then any.
std::optional<std::int64_t> MuxEngine::first_pts_of(const PmtTable& pmt, bool forced) {
  bool wait_video = false;
  std::optional<std::pair<std::uint64_t, std::int64_t>> kind_best[3];  // video, audio, any
  for (const PmtStream& es : pmt.streams) {
    const StreamKind k = classify_stream(es);
    if (k == StreamKind::Video && !scrambled_[es.pid]) wait_video = true;
    auto it = first_pts_.find(es.pid);
    if (it == first_pts_.end()) continue;
    auto keep_earliest = [&](int slot) {
      if (!kind_best[slot] || it->second.first < kind_best[slot]->first) kind_best[slot] = it->second;
    };
    if (k == StreamKind::Video) keep_earliest(0);
    if (k == StreamKind::Audio) keep_earliest(1);
    keep_earliest(2);
  }
  const char* from[3] = {"video_pts", "audio_pts", "pts"};
  for (int k = 0; k < 3; ++k) {
    if (k == 1 && wait_video && !forced) return std::nullopt;
    if (kind_best[k]) {
      stats_.start_from = from[k];
      return kind_best[k]->second;
    }
  }
  return std::nullopt;
}

// Tries to finish the start-up look-ahead. Returns true when done. With
// `forced` (end of input or a full window) missing pieces become errors.
Result<bool> MuxEngine::try_probe(bool forced) {
  const auto program = choose_program(forced);
  if (!program) {
    if (!forced) return false;
    if (!psi_.pat())
      return Error(ErrorCode::NotFound, "no PAT found: cannot find a programme to carry the motion");
    if (cfg_.program)
      return Error(ErrorCode::NotFound, "programme " + std::to_string(*cfg_.program) + " not found");
    return Error(ErrorCode::NotFound, "no PMT of any programme in the PAT was found");
  }
  PmtTable pmt = *psi_.pmt(*program);
  auto clock = choose_clock(pmt, forced);
  if (!clock && forced && !cfg_.program && psi_.pat())  // another programme may have a clock
    for (const PatProgram& p : psi_.pat()->programs)
      if (const PmtTable* other = p.program_number ? psi_.pmt(p.program_number) : nullptr)
        if (auto c = choose_clock(*other, true)) {
          pmt = *other;
          clock = c;
          break;
        }
  if (!clock) {
    if (!forced) return false;
    return Error(ErrorCode::NoPcr, "programme " + std::to_string(pmt.program_number) +
                                       ": no PID carries a PCR and no PES of the programme has a "
                                       "readable PTS or DTS: no clock to time the motion");
  }
  std::optional<std::int64_t> start = live_ != nullptr ? std::optional<std::int64_t>(0)
                                      : cfg_.start     ? std::optional<std::int64_t>(cfg_.start->wire_value())
                                                       : first_pts_of(pmt, forced);
  if (!start && !forced) return false;
  // Scanning the window is costly: check the clock again only when it has more stamps.
  const std::size_t stamps = clock->from_pts ? pts_log_[clock->pid].size() : pcrs_seen_[clock->pid];
  if (forced || clock_checked_ != std::pair<std::uint16_t, std::size_t>{clock->pid, stamps}) {
    clock_checked_ = {clock->pid, stamps};
    auto usable = check_clock(pmt, *clock);
    clock_ok_ = usable.ok();
    if (!usable && forced) return usable.error();
  }
  if (!clock_ok_) return false;
  clock_src_ = *clock;
  program_ = pmt.program_number;
  start_from_pcr_ = !start.has_value();
  if (start && !cfg_.start && !forced &&
      live_ == nullptr) {  // wait until a frame the motion can reach is in view
    std::size_t logged = 0;
    for (const auto& [pid, log] : pts_log_) logged += log.size();
    if (logged == pts_checked_) return false;
    pts_checked_ = logged;
    if (!reachable_start(window_clock(*clock), *start, false)) return false;
  }
  // MuxMode::Auto while the null packets seen cannot carry the motion (none
  // yet, or fewer than its announced rate): look at a second of the input
  // before calling it variable-rate (a CBR stream can open with a burst).
  // The window is timed again only when the clock has more stamps (building
  // it scans the window); in between, the last answer holds.
  if (cfg_.mode == MuxMode::Auto && live_ == nullptr && !forced &&
      (!seen_[kNullPid] || cfg_.max_bitrate_bps > 0)) {
    if (stamps != nulls_checked_stamps_) {
      nulls_checked_stamps_ = stamps;
      const PcrClock c = window_clock(*clock);
      const auto a = c.time_of(front_, true), b = c.time_of(tail_ - 1, true);
      auto_waits_ =
          too_few_nulls(window_null_bps(c)) &&
          (!a || !b || b->ticks - a->ticks < static_cast<std::int64_t>(kAutoInsertWindowS * kPcrHz));
    }
    if (auto_waits_) return false;
  }
  SIGNTS_RETURN_IF_ERROR(finish_probe(pmt, start));
  return true;
}

// The clock: the PMT's PCR_PID when it carries PCRs; else the PID with most
// PCRs, the programme's own first; without any PCR, the PTS/DTS of the
// programme's ES with most PES starts. nullopt: not decided yet (or, with
// `forced`, no clock at all).
std::optional<ClockChoice> MuxEngine::choose_clock(const PmtTable& pmt, bool forced) const {
  if (auto c = choose_pcr_pid(
          &pmt, pcr_pids_, [&](std::uint16_t pid) { return pcrs_seen_[pid]; }, forced, kPcrsElsewhere))
    return ClockChoice{false, c->pid};
  if (!forced) return std::nullopt;
  std::uint16_t best = kNullPid;
  for (const PmtStream& es : pmt.streams) {
    auto it = pts_log_.find(es.pid);
    if (it != pts_log_.end() && it->second.size() >= 2 &&
        (best == kNullPid || it->second.size() > pts_log_.at(best).size()))
      best = es.pid;
  }
  if (best == kNullPid) return std::nullopt;
  return ClockChoice{true, best};
}

// The chosen clock must give a time to the first packet (two increasing stamps).
Result<void> MuxEngine::check_clock(const PmtTable& pmt, const ClockChoice& c) {
  if (window_clock(c).time_of(front_, true)) return {};
  std::uint64_t at = tail_ - 1, byte = ring_.offset(tail_ - 1);
  for (std::uint64_t k = front_; k < tail_; ++k)
    if (const Slot s = slot(k); s.pid() == c.pid) {
      at = s.index;
      byte = s.byte_offset;
      break;
    }
  return Error(ErrorCode::NoPcr,
               std::string(c.from_pts ? "the PTS/DTS" : "the PCRs") + " of PID " + hex_pid(c.pid) +
                   " (programme " + std::to_string(pmt.program_number) +
                   ") never increase (fewer than two distinct values): no clock to time the motion",
               core::Location::at_packet(at, byte));
}

void MuxEngine::note_clock(const PmtTable& pmt, const ClockChoice& c) {
  const std::string prog = "programme " + std::to_string(pmt.program_number);
  if (c.from_pts) {
    stats_.clock = "pts";
    stats_.warnings.push_back(
        "no PID of the input carries a PCR: the motion is timed on the PTS/DTS of PID " + hex_pid(c.pid) +
        " (clock = DTS - 0.5 s); the output has no PCR either");
    return;
  }
  if (c.pid == pmt.pcr_pid) return;
  stats_.clock = "pcr_other_pid";
  stats_.warnings.push_back(prog + ": " +
                            (pmt.pcr_pid == kNullPid
                                 ? std::string("PCR_PID is 0x1FFF (none)")
                                 : "PCR_PID " + hex_pid(pmt.pcr_pid) + " carries no PCR") +
                            "; the motion is timed on the PCRs of PID " + hex_pid(c.pid) +
                            (pmt.find_stream(c.pid) ? "" : " (not a PID of the programme)"));
}

// Continuous time at which the first new PMT can be out (the PMT after the
// first PAT in the window).
std::optional<std::int64_t> MuxEngine::ready_time(const PcrClock& clock) {
  std::optional<std::uint64_t> pat_at, pmt_at;
  const auto pmt_pid = psi_.pmt_pid(program_);
  for (std::uint64_t k = front_; k < tail_; ++k) {
    const Slot s = slot(k);
    const bool pusi = (s.packet()[1] & 0x40) != 0;
    if (!pat_at && s.pid() == kPatPid && pusi) pat_at = s.index;
    if (pat_at && pmt_pid && s.pid() == *pmt_pid && pusi) {
      pmt_at = s.index;
      break;
    }
  }
  const auto t = clock.time_of(pmt_at.value_or(front_), true);
  if (!t) return std::nullopt;
  return t->ticks;
}

// Frame 0 goes with the first frame of the reference ES (the one that gave
// `first_wire`) presented after the first new PMT can be out: the PMT PUSI
// after the first PAT in the window, plus kReachMargin. Earlier frames could
// not get their motion in time, so starting there would only fail. nullopt:
// no such frame in the window yet (with `forced`: the first frame then).
std::optional<std::int64_t> MuxEngine::reachable_start(const PcrClock& clock, std::int64_t first_wire,
                                                       bool forced) {
  const auto t_ready = ready_time(clock);
  if (!t_ready) return std::nullopt;
  std::optional<std::int64_t> first;
  for (const auto& [pid, log] : pts_log_) {
    if (log.empty() || log.front().second != first_wire) continue;
    for (const auto& [index, wire] : log) {
      const auto t = clock.time_of(index, true);
      if (!t) continue;
      const std::int64_t cont = clock.continuous_pts(wire, t->ticks, t->offset);
      if (!first) first = cont;
      if (cont >= *t_ready + cfg_lead() + kReachExtra) return cont;
    }
  }
  return forced ? first : std::nullopt;
}

PcrClock MuxEngine::window_clock(const ClockChoice& src) {
  PcrClock c;
  std::optional<std::int64_t> last;
  for (std::uint64_t k = front_; k < tail_; ++k) feed_clock(c, slot(k), src, last);
  return c;
}

// The null packets of the window as a rate (bit/s), by the clock: what replacing
// nulls could carry; 0 while the window spans no time.
double MuxEngine::window_null_bps(const PcrClock& c) const {
  const auto a = c.time_of(front_, true), b = c.time_of(tail_ - 1, true);
  if (!a || !b || b->ticks <= a->ticks) return 0;
  return static_cast<double>(nulls_ahead_) * kPacketSize * 8 * kPcrHz /
         static_cast<double>(b->ticks - a->ticks);
}

}  // namespace signts::ts::detail
