// SPDX-License-Identifier: MIT
// Emit: blocks into the ring, each slot decided, blocks out (see mux_engine.hpp).
#include <cmath>

#include "mux_engine.hpp"

namespace signts::ts::detail {

// Live, before the probe could announce the PID: the records read so far go
// out unchanged at once (a live multiplex gets no start-up burst); the probe
// still sees them in the window. skip_passed() drops them from the window
// once the plan is made.
Result<void> MuxEngine::pass_unprobed() {
  if (done_ >= tail_) return {};
  stats_.live_passed += tail_ - done_;
  SIGNTS_RETURN_IF_ERROR(write_out(tail_));
  return out_.flush();
}

void MuxEngine::skip_passed() {
  if (done_ <= front_) return;
  for (std::uint64_t k = front_; k < done_; ++k) nulls_ahead_ -= free_[slot(k).pid()];
  stats_.packets_out += done_ - front_;
  front_ = done_;
  clock_.forget_before(front_);
}

// Reads the next block of records into the ring, each checked as it comes
// and emitted as soon as its time is known (as one packet at a time would).
Result<bool> MuxEngine::read_block() {
  // Live: at most one datagram's worth at a time, so that a paced output
  // (a file with --realtime) keeps the engine, and the stamping of arriving
  // units, within a few packets of the playout.
  const std::size_t room =
      live_ != nullptr ? std::min(kLiveBlock, kMaxLookahead - window_size()) : kMaxLookahead - window_size();
  if (in_.must_release()) unpin();
  SIGNTS_ASSIGN_OR_RETURN(const RecordBlock b, in_.next_block(room));
  if (b.count == 0) {
    eof_ = true;
    return false;
  }
  const std::uint16_t rs = ring_.record_size();
  // The block's records join the ring where they are (a pinned block: no
  // copy; decision 0016) or copied in contiguous runs; then each record is
  // checked, and emitted as soon as its time is known.
  for (std::size_t i = 0; i < b.count;) {
    SIGNTS_RETURN_IF_ERROR(make_room());
    const std::size_t free = ring_.capacity() - static_cast<std::size_t>(tail_ - std::min(done_, front_));
    std::size_t n = std::min(b.count - i, free);
    // A pinned block is the engine's until released: its records may be rewritten in place.
    auto* from = const_cast<std::uint8_t*>(b.bytes.data()) + i * rs;
    if (!b.pinned) {
      n = ring_.contiguous(tail_, n);
      std::memcpy(ring_.own(tail_), from, n * rs);
      from = ring_.own(tail_);
    }
    for (std::size_t j = 0; j < n; ++j) {
      ring_.set(tail_ + j, from + j * rs);
      ring_.offset(tail_ + j) = b.first_byte_offset + (i + j) * rs;
    }
    i += n;
    for (const std::uint64_t end = tail_ + n; tail_ < end;) {
      // The records that teach nothing, up to where the window asks for an emit.
      if (probed_ && live_ == nullptr) {
        skim(std::min(end, front_ + kMaxLookahead / 2 - 1));
        if (tail_ == end) break;
      }
      SIGNTS_RETURN_IF_ERROR(add_record());
      if (!probed_) {
        SIGNTS_RETURN_IF_ERROR(try_probe(false));
        if (!probed_) continue;
      }
      if (live_ != nullptr) continue;  // emitted once per block, below
      if (clock_.version() != clock_version_ || window_size() >= kMaxLookahead / 2)
        SIGNTS_RETURN_IF_ERROR(emit_ready());
    }
  }
  // Live: the block (a datagram, or what a pipe had) goes out at once, whole:
  // unchanged while the probe goes on, else emitted and flushed.
  if (live_ != nullptr) SIGNTS_RETURN_IF_ERROR(probed_ ? emit_ready() : pass_unprobed());
  // A live input with a file's motion (MuxConfig::hold_s under 1 s): what
  // has its time goes out after every block read, not in write blocks.
  if (live_ == nullptr && probed_ && cfg_.hold_s < 1.0) {
    SIGNTS_RETURN_IF_ERROR(emit_ready());
    SIGNTS_RETURN_IF_ERROR(write_out(front_));
    SIGNTS_RETURN_IF_ERROR(out_.flush());
  }
  return true;
}

// Room in the ring for one more record: a live run before the probe (done_
// > front_: records passed on but still in the window) writes out or grows.
Result<void> MuxEngine::make_room() {
  if (tail_ - std::min(done_, front_) < ring_.capacity()) return {};
  SIGNTS_RETURN_IF_ERROR(write_out(front_));
  const std::uint64_t keep = std::min(done_, front_);
  if (tail_ - keep >= ring_.capacity()) ring_.grow(keep, tail_);
  return {};
}

// The record at tail_, already in the ring, joins the window. Before the
// probe every record is looked at; after it most teach nothing, and on_read
// sees only the PSI PIDs, the motion PID (an error) and, on the clock PID,
// the packets with a PCR (adaptation field, PCR_flag); the slots the emitter
// may change are marked.
Result<void> MuxEngine::add_record() {
  const std::uint8_t* p = ring_.at(tail_) + stats_.format.prefix;
  const auto pid = static_cast<std::uint16_t>(((p[1] & 0x1F) << 8) | p[2]);
  ++stats_.packets_in;
  seen_[pid] = true;
  nulls_ahead_ += free_[pid];
  bool look = true;
  if (probed_) {
    if (slow_[pid] && !all_slow_) marks_.push_back(tail_);
    look = watched(p, pid);
  }
  ++tail_;
  return look ? on_read(slot(tail_ - 1)) : Result<void>{};
}

// add_record() after the probe for the records on_read would not look at, in
// one tight loop: from tail_ up to `stop` or the first record it would look at.
// The clock learns only in on_read, so nothing in between asks for an emit.
void MuxEngine::skim(std::uint64_t stop) {
  const std::uint8_t prefix = stats_.format.prefix;
  const bool mark = !all_slow_;
  std::uint64_t k = tail_;
  for (; k < stop; ++k) {
    const std::uint8_t* p = ring_.at(k) + prefix;
    const auto pid = static_cast<std::uint16_t>(((p[1] & 0x1F) << 8) | p[2]);
    if (watched(p, pid)) break;
    seen_[pid] = true;
    nulls_ahead_ += free_[pid];
    if (mark && slow_[pid]) marks_.push_back(k);
  }
  stats_.packets_in += k - tail_;
  tail_ = k;
}

// Hands records [done_, until) to the sink: one write per stretch of records
// back to back in memory (the ring's end, or a pinned block's, ends one), or
// with the copy path the untouched stretches as input ranges. Then gives the
// source back the pinned blocks nothing refers to any more.
Result<void> MuxEngine::write_out(std::uint64_t until) {
  const bool ranges = out_.copies_input();
  while (done_ < until) {
    const auto left = static_cast<std::size_t>(until - done_);
    const std::size_t n = ranges ? ring_.contiguous(done_, left) : ring_.adjacent(done_, left);
    if (ranges)
      SIGNTS_RETURN_IF_ERROR(write_ranges(done_, n));
    else
      SIGNTS_RETURN_IF_ERROR(
          out_.write(std::span<const std::uint8_t>(ring_.at(done_), n * ring_.record_size())));
    done_ += n;
  }
  release_pins();
  return {};
}

// Pinned blocks: what lies before the oldest record still held goes back.
void MuxEngine::release_pins() {
  if (!in_.pinned()) return;
  const std::uint64_t keep = std::min(done_, front_);
  if (keep < tail_)
    in_.release(ring_.offset(keep) - stats_.format.prefix);
  else if (tail_ > 0)
    in_.release(ring_.offset(tail_ - 1) - stats_.format.prefix + ring_.record_size());
}

// The source holds so many blocks for the window that it could not read on:
// the window's records still in pinned blocks are copied into the ring's own
// storage and every block but the last goes back (never with the default
// ring, which holds more than the largest window: a safety net).
void MuxEngine::unpin() {
  const std::uint16_t rs = ring_.record_size();
  for (std::uint64_t k = std::min(done_, front_); k < tail_; ++k)
    if (!ring_.is_own(k)) {
      std::memcpy(ring_.own(k), ring_.at(k), rs);
      ring_.set(k, ring_.own(k));
    }
  in_.release(UINT64_MAX);
  ++stats_.unpinned;
}

// Records [k, k + n), contiguous in the ring: runs of untouched records that
// are consecutive in the input go as PacketSink::copy(), the records
// rewritten in place as write().
Result<void> MuxEngine::write_ranges(std::uint64_t k, std::size_t n) {
  const std::uint16_t rs = ring_.record_size();
  const std::uint64_t end = k + n;
  while (dirty_head_ < dirty_.size() && dirty_[dirty_head_] < k) ++dirty_head_;
  while (k < end) {
    const std::uint64_t dirty = dirty_head_ < dirty_.size() ? std::min(dirty_[dirty_head_], end) : end;
    if (k == dirty) {  // a rewritten record
      SIGNTS_RETURN_IF_ERROR(out_.write(std::span<const std::uint8_t>(ring_.at(k), rs)));
      ++dirty_head_;
      ++k;
      continue;
    }
    // Untouched up to `dirty`; split where the input offsets jump (a resync).
    std::uint64_t j = k + 1;
    const std::uint64_t base = ring_.offset(k);
    while (j < dirty && ring_.offset(j) == base + (j - k) * rs && ring_.at(j) == ring_.at(k) + (j - k) * rs)
      ++j;
    SIGNTS_RETURN_IF_ERROR(
        out_.copy(std::span<const std::uint8_t>(ring_.at(k), (j - k) * rs), base - stats_.format.prefix));
    k = j;
  }
  if (dirty_head_ == dirty_.size() || dirty_head_ > 4096) {  // keep the list short
    dirty_.erase(dirty_.begin(), dirty_.begin() + static_cast<std::ptrdiff_t>(dirty_head_));
    dirty_head_ = 0;
  }
  return {};
}

void MuxEngine::put(const Slot& s, const Packet& p) {
  std::memcpy(s.rec + s.prefix, p.bytes.data(), kPacketSize);  // in place: prefix/trailer stay
  // Only the copy path reads the list (a block-path or live run would grow it for ever).
  if (out_.copies_input() && (dirty_.empty() || dirty_.back() != s.index)) dirty_.push_back(s.index);
}

// A packet that goes in before `s` (insert mode): the records before `s`
// go to the sink first, then this one (with the slot's prefix or trailer).
Result<void> MuxEngine::insert(const Slot& s, const Packet& p) {
  SIGNTS_RETURN_IF_ERROR(write_out(s.index));
  std::array<std::uint8_t, 204> rec{};
  std::memcpy(rec.data(), s.rec, s.size);
  std::memcpy(rec.data() + s.prefix, p.bytes.data(), kPacketSize);
  ++stats_.packets_out;
  ++inserted_;
  return out_.write(std::span<const std::uint8_t>(rec.data(), s.size));
}

// Insert mode: the time of a slot by its position in the output. Between two
// PCRs an analyser of the output (`signts bitrate`, the checkers of the tests)
// times each packet by its output index, so N input packets and the M
// inserted ones share the interval: timing the slots by input index would put
// the motion earlier than planned, and over a long (sparse) PCR interval
// spread it thinner than the announced peak (issue 10 item 6). M is not known
// until the interval is emitted: each position takes its share of the time
// left to the next PCR, counting the input packets still before it and the
// motion packets the pacing has due by then (re-counted after every insert),
// so an estimate that was off corrects itself and time never runs backwards.
std::int64_t MuxEngine::insert_time(std::uint64_t index, std::int64_t input_time) {
  const auto iv = clock_.interval_of(index);
  if (!iv || index == iv->a_index) {  // inserts at a PCR packet go before it
    ins_interval_ = UINT64_MAX;
    return input_time;
  }
  if (iv->a_index != ins_interval_) {  // the PCR packet `a` went out just before
    ins_interval_ = iv->a_index;
    ins_last_pos_ = iv->a_index + inserted_;
    ins_last_ticks_ = iv->a_ticks;
    ins_estimated_at_ = UINT64_MAX;
  }
  if (ins_estimated_at_ != inserted_) {  // what is still to come in this interval
    ins_expected_ = sched_->expected_before(iv->b_ticks);
    ins_estimated_at_ = inserted_;
  }
  const std::uint64_t pos = index + inserted_;
  if (pos <= ins_last_pos_) return ins_last_ticks_;
  // The positions from the last one timed to the next PCR packet share the
  // time left: this one is `steps` of them, then the input packets before the
  // PCR and the inserts expected.
  const auto steps = static_cast<double>(pos - ins_last_pos_);
  const double left = steps + static_cast<double>(iv->b_index - index + ins_expected_);
  ins_last_ticks_ += static_cast<std::int64_t>(
      std::llround(static_cast<double>(iv->b_ticks - ins_last_ticks_) * steps / left));
  ins_last_pos_ = pos;
  return ins_last_ticks_;
}

// One slot the emitter looks at: a null packet (free for motion or PMT
// extras; so is a packet of a motion stream taken out, made a null packet
// here), a PMT or PAT packet, or in insert mode any packet boundary.
Result<void> MuxEngine::emit_slot(const Slot& s, SlotTime t) {
  check_next_ = false;
  if (!pmt_changes_.empty()) SIGNTS_RETURN_IF_ERROR(apply_pmt_changes(s.index));
  const std::uint16_t pid = s.pid();
  if (dropped(pid)) {  // a packet of a motion stream taken out: a null packet from now on
    put(s, null_packet());
    ++stats_.replaced_packets;
  }
  const bool free = free_[pid];
  nulls_ahead_ -= free;
  last_time_ = t.ticks;
  if (live_ != nullptr) poll_live(t.ticks);
  SIGNTS_RETURN_IF_ERROR(sched_->check_deadline(t.ticks, s.index, pmt_->first_out()));
  const bool insert_mode = cfg_.mode == MuxMode::Insert;
  if (pid == kPatPid && (s.packet()[1] & 0x40)) pmt_->pat_sent();
  if (pid == pmt_pid_) {
    put(s, pmt_->replace(s.packet()));
    ++stats_.pmt_packets;
    check_next_ = true;  // the scheduler notes when the new PMT is out at the next slot
    return {};
  }
  if (insert_mode) {  // new packets go in before this one
    while (pmt_->has_extra()) {
      ++stats_.pmt_packets;
      SIGNTS_RETURN_IF_ERROR(insert(s, pmt_->take_extra()));
    }
    // Several packets may go in at one boundary (a low-rate input has few);
    // the transport-buffer model in offer() still spreads them out.
    for (int k = 0; pmt_->first_out() && k < kMaxInsertsPerSlot; ++k) {
      const std::int64_t at = live_ == nullptr ? insert_time(s.index, t.ticks) : t.ticks;
      sched_->note_free_slot(at);
      SIGNTS_ASSIGN_OR_RETURN(const Packet* m, sched_->offer(at, t.offset));
      if (m == nullptr) break;
      SIGNTS_RETURN_IF_ERROR(insert(s, *m));
    }
    return {};
  }
  if (!free) return {};
  sched_->note_free_slot(t.ticks, nulls_ahead_, send_before(s.index));
  if (pmt_->has_extra()) {
    put(s, pmt_->take_extra());
    ++stats_.pmt_packets;
    ++stats_.nulls_replaced;
    return {};
  }
  if (!pmt_->first_out()) return {};
  SIGNTS_ASSIGN_OR_RETURN(const Packet* m, sched_->offer(t.ticks, t.offset));
  if (m != nullptr) {
    put(s, *m);
    ++stats_.nulls_replaced;
  }
  return {};
}

// Emits the window up to `limit` (exclusive). Untouched packets are not
// looked at: with the marks (replace mode) only the slots it may change are
// visited; they stay in the ring and go out in large blocks.
Result<void> MuxEngine::emit_through(std::uint64_t limit, bool final) {
  const std::uint64_t first = front_;
  while (front_ < limit) {
    if (!all_slow_ && !check_next_) {  // skip to the next mark
      while (mark_head_ < marks_.size() && marks_[mark_head_] < front_) ++mark_head_;
      const std::uint64_t next = mark_head_ < marks_.size() ? std::min(marks_[mark_head_], limit) : limit;
      while (next - done_ >= kWriteBlock) SIGNTS_RETURN_IF_ERROR(write_out(done_ + kWriteBlock));
      front_ = next;
      if (front_ == limit) break;
    }
    // A null slot the scheduler passes over (replace mode, a file input): what
    // look_at_front() and emit_slot() would do, without their calls.
    if (quick_nulls_ && !check_next_ && slot(front_).pid() == kNullPid && pmt_->first_out() &&
        !pmt_->has_extra()) {
      if (const auto t = clock_.time_of(front_, final);
          t && sched_->passes_null(t->ticks, nulls_ahead_ - 1, send_before(front_))) {
        --nulls_ahead_;
        last_time_ = t->ticks;
        if (++front_ - done_ >= kWriteBlock) SIGNTS_RETURN_IF_ERROR(write_out(front_));
        continue;
      }
    }
    SIGNTS_ASSIGN_OR_RETURN(const bool go_on, look_at_front(final));
    if (!go_on) {  // written up to front_; the rest of the window is not
      stats_.packets_out += front_ - first;
      done_ = front_ = tail_;
      return {};
    }
    ++front_;
    if (front_ - done_ >= kWriteBlock) SIGNTS_RETURN_IF_ERROR(write_out(front_));
  }
  if (mark_head_ > 4096 && mark_head_ * 2 > marks_.size()) {  // keep the list short
    marks_.erase(marks_.begin(), marks_.begin() + static_cast<std::ptrdiff_t>(mark_head_));
    near_mark_ = near_mark_ > mark_head_ ? near_mark_ - mark_head_ : 0;
    mark_head_ = 0;
  }
  stats_.packets_out += front_ - first;
  if (front_ > first)
    if (const auto t = clock_.time_of(front_ - 1, final)) last_time_ = std::max(last_time_, t->ticks);
  clock_.forget_before(front_ < tail_ || live_ != nullptr ? front_ : 0);
  return {};
}

// The slot at front_, one the emitter looks at: timed and decided. False:
// the run ends here (live --duration reached; the rest is not written).
Result<bool> MuxEngine::look_at_front(bool final) {
  auto t = clock_.time_of(front_, final);
  if (!t)
    return Error(ErrorCode::NoPcr, "no PCR after packet " + std::to_string(front_) + " to time the motion");
  if (live_ != nullptr) {  // extrapolated times: never back (the next PCR may say slower)
    t->ticks = std::max(t->ticks, live_last_ticks_);
    live_last_ticks_ = t->ticks;
  }
  if (live_ != nullptr && live_cfg_.duration_s &&
      t->ticks - start_ticks_ >= static_cast<std::int64_t>(*live_cfg_.duration_s * kPcrHz)) {
    SIGNTS_RETURN_IF_ERROR(write_out(front_));
    eof_ = true;
    stats_.ended_by = "duration";
    return false;
  }
  if (cfg_.mode == MuxMode::Insert && live_ == nullptr) t->ticks = insert_time(front_, t->ticks);
  SIGNTS_RETURN_IF_ERROR(emit_slot(slot(front_), *t));
  return true;
}

// Emits whatever has a known time, holding back the last second so that the
// end of the input is known a second before it is written (unless the window
// is half full). Live: no hold-back and no wait for the next PCR: every
// packet read goes out at once, timed by extrapolation from the last PCRs
// (kept non-decreasing), and straight to the sink; nothing is held when the
// input goes quiet.
Result<void> MuxEngine::emit_ready() {
  clock_version_ = clock_.version();
  if (live_ != nullptr) {
    if (tail_ > front_) SIGNTS_RETURN_IF_ERROR(emit_through(tail_, true));
    SIGNTS_RETURN_IF_ERROR(write_out(front_));
    return out_.flush();
  }
  std::uint64_t limit = std::min(clock_.known_end(), tail_);
  if (limit > front_ && live_ == nullptr) {
    const std::size_t size = window_size();
    const std::uint64_t forced =
        size >= kMaxLookahead / 2 ? front_ + (size - (kMaxLookahead / 2 - 1)) : front_;
    const auto hold = static_cast<std::int64_t>(std::clamp(cfg_.hold_s, 0.05, 1.0) * kPcrHz);
    const std::uint64_t held = clock_.first_after(clock_.last_ticks() - hold, front_, limit);
    limit = std::min(limit, std::max(forced, held));
  }
  if (limit > front_) SIGNTS_RETURN_IF_ERROR(emit_through(limit, false));
  return {};
}

}  // namespace signts::ts::detail
