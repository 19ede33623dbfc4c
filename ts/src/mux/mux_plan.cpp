// SPDX-License-Identifier: MIT
// Plan: the PID, the PMT rewrite, the schedule and the time base (see mux_engine.hpp).
#include <cstdio>

#include "mux_engine.hpp"

namespace signts::ts::detail {

bool MuxEngine::pid_used(std::uint16_t pid) const {
  if (seen_[pid] || psi_.kind(pid) != PidKind::Unreferenced) return true;
  for (std::uint16_t r : cfg_.reserved_pids)
    if (r == pid) return true;
  for (const auto& [n, pmt] : psi_.pmts())
    if (pmt.find_stream(pid) || pmt.pcr_pid == pid) return true;
  return false;
}

// MuxConfig::replace_motion: the programme's motion streams (registered
// 'SGNT') are taken out; the window read so far counts their packets as free.
// Only a PID an elementary stream may have (0x0020-0x1FFA, MuxConfig::validate)
// that is not a PMT's or the clock's: a hostile PMT cannot make the PAT, a PMT
// or the PCRs null packets.
void MuxEngine::choose_replaced(const PmtTable& pmt) {
  if (!cfg_.replace_motion) return;
  for (const PmtStream& es : pmt.streams)
    if (registration_format(es.descriptors) == kMotionFormatId && es.pid >= 0x0020 && es.pid <= 0x1FFA &&
        es.pid != pmt.pcr_pid && !psi_.is_pmt_pid(es.pid) && !dropped(es.pid)) {
      free_[es.pid] = true;
      stats_.replaced_pids.push_back(es.pid);
    }
  if (stats_.replaced_pids.empty()) {
    stats_.warnings.push_back("--replace-motion: programme " + std::to_string(pmt.program_number) +
                              " carries no motion stream (no PMT entry registered 'SGNT'): the motion is "
                              "added as a new stream");
    return;
  }
  for (std::uint64_t k = front_; k < tail_; ++k) nulls_ahead_ += dropped(slot(k).pid());
}

Result<std::uint16_t> MuxEngine::choose_pid(const PmtTable&) const {
  if (cfg_.pid) {
    if (pid_used(*cfg_.pid) && !dropped(*cfg_.pid))
      return Error(ErrorCode::PidInUse, "PID " + hex_pid(*cfg_.pid) + " is already in use in the input");
    return *cfg_.pid;
  }
  if (!stats_.replaced_pids.empty()) return stats_.replaced_pids.front();  // receivers tuned to it go on
  for (std::uint16_t pid = 0x0100; pid <= 0x1FFA; ++pid)
    if (!pid_used(pid)) return pid;
  return Error(ErrorCode::PidInUse, "no free PID between 0x0100 and 0x1FFA");
}

Result<void> MuxEngine::finish_probe(const PmtTable& pmt, std::optional<std::int64_t> start_wire) {
  // MuxMode::Auto, resolved once, before anything depends on it: insert when
  // the window has no null packet, or too few to carry the motion's announced rate.
  choose_replaced(pmt);
  const bool decide = cfg_.mode == MuxMode::Auto && live_ == nullptr;
  const double null_bps = decide ? window_null_bps(window_clock(clock_src_)) : 0.0;
  const bool auto_insert = decide && too_few_nulls(null_bps);
  if (cfg_.mode == MuxMode::Auto) cfg_.mode = auto_insert ? MuxMode::Insert : MuxMode::ReplaceNulls;
  stats_.mode = cfg_.mode == MuxMode::Insert ? "insert" : "replace_nulls";
  program_ = pmt.program_number;
  pmt_pid_ = *psi_.pmt_pid(program_);
  pcr_pid_ = clock_src_.pid;
  note_clock(pmt, clock_src_);
  for (const PmtSeen& p : pmt_seen_)
    if (p.pid == pmt_pid_ && p.program != program_)
      return Error(ErrorCode::Unsupported,
                   "PMT PID " + hex_pid(pmt_pid_) + " also carries the PMT of programme " +
                       std::to_string(p.program) + "; a shared PMT PID is not supported");
  SIGNTS_ASSIGN_OR_RETURN(pid_, choose_pid(pmt));
  // A TS muxed before: its motion stream stays (unless replaced), and this one goes beside it.
  for (const PmtStream& es : pmt.streams)
    if (registration_format(es.descriptors) == kMotionFormatId && !dropped(es.pid))
      stats_.warnings.push_back(
          "programme " + std::to_string(program_) + " already carries a motion stream (PID " +
          hex_pid(es.pid) + ", registration 'SGNT'): this one is added beside it on PID " + hex_pid(pid_) +
          "; a receiver or `signts demux` takes the first unless told the PID (--replace-motion: "
          "take it out instead)");
  es_ = detail::MotionEs{pid_, cfg_.max_bitrate_bps, stats_.replaced_pids};
  pmt_ = std::make_unique<PmtRewriter>(pmt_pid_);
  last_input_pmt_ = pmt;
  read_pmt_pid_ = pmt_pid_;
  SIGNTS_RETURN_IF_ERROR(pmt_->set_input(pmt, es_));
  for (std::uint64_t k = front_; k < tail_; ++k) feed_clock(clock_, slot(k), clock_src_, last_stamp_);
  const auto t0 = clock_.time_of(front_, true);
  if (auto_insert) {
    const auto t1 = clock_.time_of(tail_ - 1, true);
    char span[48];
    std::snprintf(span, sizeof span, "%.2f s",
                  t0 && t1 ? static_cast<double>(t1->ticks - t0->ticks) / kPcrHz : 0.0);
    if (seen_[kNullPid]) {  // some, but too few
      char rates[96];
      std::snprintf(rates, sizeof rates, "%.1f kbit/s, under the motion's %.1f kbit/s", null_bps / 1000,
                    cfg_.max_bitrate_bps / 1000);
      stats_.warnings.push_back("only " + std::to_string(nulls_ahead_) + " null packets in the first " +
                                std::to_string(tail_ - front_) + " packets (" + span + ") of the input (" +
                                rates +
                                "): the motion's packets are inserted between its packets, as with --insert "
                                "(--replace-nulls: replace nulls only, and fail if they cannot carry it)");
    } else {
      stats_.warnings.push_back("no null packet in the first " + std::to_string(tail_ - front_) +
                                " packets (" + span +
                                ") of the input: a variable-rate TS, so the motion's packets are inserted "
                                "between its packets, as with --insert (--replace-nulls: fail instead)");
    }
  }
  if (!t0)  // check_clock() passed, so this is a bug; still no crash on odd input
    return Error(ErrorCode::NoPcr, "no clock for the first packet",
                 core::Location::at_packet(front_, ring_.offset(front_)));
  std::int64_t start = 0;
  if (live_ != nullptr) {  // offset 0 at the first packet; units are stamped as they arrive
    start = t0->ticks;
    start_wire = wrap_mod(start - t0->offset, kPcrWrap) / kPcrPerPts;
    stats_.start_from = "live";
  } else if (cfg_.start) {
    start = clock_.continuous_pts(*start_wire, t0->ticks, t0->offset);
  } else if (start_from_pcr_) {
    const std::int64_t ready = ready_time(clock_).value_or(t0->ticks) + cfg_lead() + kReachExtra;
    start = std::max(clock_.first_ticks() + kNoPtsStartDelay, ready);
    start_wire = wrap_mod(start - t0->offset, kPcrWrap) / kPcrPerPts;
    stats_.start_from = "pcr";
    stats_.warnings.push_back("programme " + std::to_string(program_) +
                              ": no readable PTS (scrambled or no PES): frame 0 is placed on the PCR "
                              "timeline, 1 s after the first PCR (PTS " +
                              std::to_string(*start_wire) + "); give --start to choose");
  } else {
    const auto reach = reachable_start(clock_, *start_wire, true);
    start = reach ? *reach : clock_.continuous_pts(*start_wire, t0->ticks, t0->offset);
    start_wire = wrap_mod(start - t0->offset, kPcrWrap) / kPcrPerPts;
  }
  const bool insert = cfg_.mode == MuxMode::Insert;
  const double early = cfg_.early_guard_s.value_or(insert ? 0.1 : 0.001);
  const double late = cfg_.late_guard_s.value_or(insert ? 0.1 : 0.001);
  // A live re-sign on the old stream's PID: its packets passed on before the
  // probe ([front_, done_)) go on counting, so ours continue their counter.
  std::uint8_t first_cc = 0;
  if (dropped(pid_))
    for (std::uint64_t k = front_; k < std::min(done_, tail_); ++k)
      if (const Slot s = slot(k); s.pid() == pid_)
        first_cc = static_cast<std::uint8_t>((s.packet()[3] + 1) & 0x0F);
  sched_ = std::make_unique<MotionScheduler>(
      std::move(units_),
      detail::SchedulerConfig{pid_, start, static_cast<std::int64_t>(early * kPcrHz),
                              static_cast<std::int64_t>(late * kPcrHz), insert, cfg_lead(),
                              live_ != nullptr || cfg_.skip_late_start, cfg_.max_bitrate_bps,
                              live_ != nullptr, first_cc, live_ == nullptr && cfg_.skip_late_start});
  start_ticks_ = start;
  stats_.program = program_;
  stats_.pid = pid_;
  stats_.pmt_pid = pmt_pid_;
  stats_.pcr_pid = pcr_pid_;
  stats_.start = Pts90k{*start_wire};
  stats_.pmt_versions = pmt_->versions();
  probed_ = true;
  // From now on the emitter looks only at the slots it may change (nulls,
  // the PMT PID, the PAT); in insert mode and live every slot is a boundary.
  slow_[kNullPid] = slow_[kPatPid] = slow_[pmt_pid_] = true;
  for (std::uint16_t p : stats_.replaced_pids) slow_[p] = true;
  all_slow_ = cfg_.mode == MuxMode::Insert || live_ != nullptr;
  if (all_slow_) slow_.fill(true);
  quick_nulls_ = !all_slow_;
  near_on_ = !all_slow_;
  // What on_read still looks at: the PAT, the clock (its PCRs, or its PES
  // headers), the motion PID (an error) and the PMT PIDs.
  watch_[clock_src_.pid] = clock_src_.from_pts ? kWatchAll : kWatchPcr;
  watch_[kPatPid] = kWatchAll;
  if (!dropped(pid_)) watch_[pid_] = kWatchAll;     // the input must not carry our PID (unless taken out)
  clock_version_ = clock_.version() - 1;            // an emit pass is due
  for (std::uint64_t k = front_; k < tail_; ++k) {  // the window read so far: as add_record() from now on
    const Slot s = slot(k);
    if (s.pid() == pid_ && !dropped(pid_))
      return Error(ErrorCode::PidInUse, "PID " + hex_pid(pid_) + " already carries packets in the input",
                   core::Location::at_packet(s.index, s.byte_offset));
    if (!all_slow_ && slow_[s.pid()]) marks_.push_back(k);
  }
  if (live_ != nullptr) skip_passed();
  return {};
}

}  // namespace signts::ts::detail
