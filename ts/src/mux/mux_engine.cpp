// SPDX-License-Identifier: MIT
// The mux loop: a read side that looks ahead (PSI, PCRs, first PTS, PID
// clashes) and an emit side that decides what goes into each slot. See the
// READ ME FIRST block in signts/ts/mux.hpp.
#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <deque>
#include <map>
#include <memory>

#include "../common/big_buffer.hpp"
#include "motion_scheduler.hpp"
#include "pacing.hpp"
#include "pcr_clock.hpp"
#include "pmt_rewriter.hpp"
#include "signts/ts/carriage.hpp"
#include "signts/ts/mux.hpp"
#include "signts/ts/program_map.hpp"

namespace signts::ts {

using core::Error;
using core::ErrorCode;
using core::Result;

namespace {
using detail::MotionScheduler;
using detail::PcrClock;
using detail::PmtRewriter;
using detail::SlotTime;

// Packets held ahead at most: the ring less the room for a write block.
constexpr std::size_t kWriteBlock = 2048;  // records handed to the sink at once (about 385 KB)
constexpr std::size_t kMaxLookahead = (std::size_t{1} << 16) - kWriteBlock;
constexpr std::uint64_t kPatRepeatsBeforeChoice = 5;
constexpr int kMaxInsertsPerSlot = 16;
constexpr std::size_t kPtsLogSize = 512;  // PES starts remembered per PID during start-up
// Between the new PMT and frame 0's PTS: the pacing lead plus half the
// largest pacing span, so that the first group can go out smoothly.
constexpr std::int64_t kReachExtra = kPcrHz / 8;
constexpr std::int64_t kPtsClockDelay = kPcrHz / 2;  // PTS timeline: clock = DTS (else PTS) - 0.5 s
constexpr std::int64_t kNoPtsStartDelay = kPcrHz;    // no readable PTS: frame 0 at first PCR + 1 s
constexpr std::uint32_t kPcrsElsewhere = 16;
constexpr std::int64_t kEndLookahead = kPcrHz;  // packets held back to see the end of the input coming //
                                                // PCRs seen on another PID before we trust it

std::string hex_pid(std::uint16_t pid) {
  char b[8];
  std::snprintf(b, sizeof b, "0x%04X", pid);
  return b;
}

// One record of the window, as a view into the ring.
struct Slot {
  std::uint8_t* rec = nullptr;
  std::uint16_t size = 0;
  std::uint8_t prefix = 0;
  std::uint64_t index = 0;
  std::uint64_t byte_offset = 0;
  std::span<const std::uint8_t, kPacketSize> packet() const {
    return std::span<const std::uint8_t, kPacketSize>(rec + prefix, kPacketSize);
  }
  std::uint16_t pid() const {
    return static_cast<std::uint16_t>(((rec[prefix + 1] & 0x1F) << 8) | rec[prefix + 2]);
  }
};

// The look-ahead window and the records written but not yet handed to the
// sink, in one ring of whole records indexed by packet index: records
// [out, front) are done (rewritten in place where they changed) and go to
// the sink in large blocks; [front, tail) is the window. It starts small
// (tiny inputs cost little) and doubles up to kRingMax records.
class RecordRing {
 public:
  void init(std::uint16_t record_size) {
    rs_ = record_size;
    grow_to(kRingStart, 0, 0);
  }
  std::uint8_t* at(std::uint64_t k) { return buf_.get() + static_cast<std::size_t>(k & mask_) * rs_; }
  std::uint64_t& offset(std::uint64_t k) { return offs_[static_cast<std::size_t>(k & mask_)]; }
  std::size_t capacity() const { return mask_ + 1; }
  bool can_grow() const { return capacity() < kRingMax; }
  // Doubles the ring, keeping records [from, to).
  void grow(std::uint64_t from, std::uint64_t to) { grow_to(capacity() * 2, from, to); }
  // Contiguous bytes of records [k, k + n) that do not cross the ring's end: how many.
  std::size_t contiguous(std::uint64_t k, std::size_t n) const {
    return std::min<std::size_t>(n, capacity() - static_cast<std::size_t>(k & mask_));
  }
  std::uint16_t record_size() const { return rs_; }

  static constexpr std::size_t kRingStart = std::size_t{1} << 9;  // 96 KB: a tiny input costs little
  static constexpr std::size_t kRingMax = std::size_t{1} << 16;

 private:
  void grow_to(std::size_t cap, std::uint64_t from, std::uint64_t to) {
    detail::BigBuffer nb = detail::big_buffer(cap * rs_);  // huge pages from 512 KiB on
    std::unique_ptr<std::uint64_t[]> no(new std::uint64_t[cap]);
    for (std::uint64_t k = from; k < to; ++k) {
      std::memcpy(nb.get() + static_cast<std::size_t>(k & (cap - 1)) * rs_, at(k), rs_);
      no[static_cast<std::size_t>(k & (cap - 1))] = offset(k);
    }
    buf_ = std::move(nb);
    offs_ = std::move(no);
    mask_ = cap - 1;
  }
  detail::BigBuffer buf_;
  std::unique_ptr<std::uint64_t[]> offs_;
  std::size_t mask_ = 0;
  std::uint16_t rs_ = 188;
};

struct PmtSeen {
  std::uint64_t first_index;
  std::uint16_t pid;
  std::uint16_t program;
};

struct ClockChoice {
  bool from_pts = false;  // a timeline from PTS/DTS instead of PCRs
  std::uint16_t pid = kNullPid;
};

// Feeds the clock with what `s` carries for `src`: its PCR, or (PTS timeline)
// the DTS (else PTS) of a PES start, kept increasing (B-frame PTS go back).
void feed_clock(PcrClock& c, const Slot& s, const ClockChoice& src, std::optional<std::int64_t>& last) {
  if (s.pid() != src.pid) return;
  auto v = PacketView::parse(s.packet());
  if (!v) return;
  if (!src.from_pts) {
    if (auto pcr = v->pcr()) c.add(s.index, pcr->ticks, v->discontinuity_indicator());
    return;
  }
  if (!v->pusi() || v->transport_error() || v->scrambling() != 0) return;
  auto h = parse_pes_header(v->payload());
  if (!h || !(h->dts || h->pts)) return;
  const std::int64_t stamp = (h->dts ? h->dts : h->pts)->ticks;
  if (last && wrap_delta(*last, stamp, kPtsWrap) <= 0) return;
  last = stamp;
  c.add(s.index, wrap_mod(stamp * kPcrPerPts - kPtsClockDelay, kPcrWrap), false);
}

class MuxEngine {
 public:
  MuxEngine(PacketReader& in, UnitSource units, PacketSink& out, const MuxConfig& cfg)
      : in_(in), out_(out), cfg_(cfg), units_(std::move(units)) {}
  MuxEngine(PacketReader& in, LiveUnitSource& live, PacketSink& out, const MuxConfig& cfg,
            const LiveConfig& live_cfg)
      : in_(in), out_(out), cfg_(cfg), live_(&live), live_cfg_(live_cfg) {
    units_ = [this]() -> std::optional<MotionUnit> {
      if (live_q_.empty()) return std::nullopt;
      MotionUnit u = std::move(live_q_.front());
      live_q_.pop_front();
      return u;
    };
  }
  Result<MuxStats> run();

 private:
  Result<bool> read_block();
  Result<void> add_record(const std::uint8_t* rec, std::uint64_t byte_offset);
  Result<void> emit_ready();
  Result<void> emit_through(std::uint64_t limit, bool final);
  Result<void> write_out(std::uint64_t until);
  Result<void> write_ranges(std::uint64_t k, std::size_t n);
  Slot slot(std::uint64_t k) {
    return Slot{ring_.at(k), ring_.record_size(), stats_.format.prefix, k, ring_.offset(k)};
  }
  std::size_t window_size() const { return static_cast<std::size_t>(tail_ - front_); }
  Result<void> on_read(const Slot& s);
  Result<bool> try_probe(bool forced);
  Result<void> finish_probe(const PmtTable& pmt, std::optional<std::int64_t> start_wire);
  std::optional<std::uint16_t> choose_program(bool forced) const;
  std::optional<ClockChoice> choose_clock(const PmtTable& pmt, bool forced) const;
  Result<void> check_clock(const PmtTable& pmt, const ClockChoice& c);
  void note_clock(const PmtTable& pmt, const ClockChoice& c);
  std::optional<std::int64_t> first_pts_of(const PmtTable& pmt, bool forced);
  std::optional<std::int64_t> reachable_start(const PcrClock& clock, std::int64_t first_wire, bool forced);
  std::optional<std::int64_t> ready_time(const PcrClock& clock);
  PcrClock window_clock(const ClockChoice& c);
  Result<std::uint16_t> choose_pid(const PmtTable& pmt) const;
  bool pid_used(std::uint16_t pid) const;
  Result<void> emit_slot(const Slot& s, SlotTime t);
  void put(const Slot& s, const Packet& p);
  Result<void> insert(const Slot& s, const Packet& p);
  Result<void> on_pmt_change();
  void poll_live(std::int64_t now);
  void queue_live(std::vector<std::uint8_t> payload, std::int64_t pts, bool random_access);
  void carry_live(std::vector<std::uint8_t> payload, std::int64_t now, std::int64_t pts, bool random_access,
                  bool is_header);
  void flush_pack();
  void note_live_header(const std::vector<std::uint8_t>& header);
  Result<void> pass_unprobed();
  void skip_passed();
  bool stop_requested() const {
    return live_cfg_.stop != nullptr && live_cfg_.stop->load(std::memory_order_relaxed);
  }
  std::int64_t cfg_lead() const { return static_cast<std::int64_t>(cfg_.target_lead_s * kPcrHz); }

  PacketReader& in_;
  PacketSink& out_;
  MuxConfig cfg_;
  UnitSource units_;
  RecordRing ring_;
  std::uint64_t done_ = 0;                // first record not yet handed to the sink
  std::uint64_t front_ = 0;               // first record of the window (not yet emitted)
  std::uint64_t tail_ = 0;                // one past the last record read
  std::array<bool, kMaxPid + 1> slow_{};  // after the probe: PIDs whose slots the emitter looks at
  std::uint64_t clock_version_ = 0;       // clock_.version() at the last emit pass
  bool check_next_ = false;               // the slot after a PMT packet is looked at too
  // Copy path (PacketSink::copies_input): records rewritten in place, in
  // increasing order, from dirty_head_ on; the others are the input's bytes.
  std::vector<std::uint64_t> dirty_;
  std::size_t dirty_head_ = 0;
  bool eof_ = false;
  ProgramMap psi_;
  ContinuityChecker cc_;
  PcrClock clock_;
  std::array<bool, kMaxPid + 1> seen_{};
  std::array<std::uint32_t, kMaxPid + 1> pcrs_seen_{};  // before the probe ends
  std::vector<std::uint16_t> pcr_pids_;                 // PIDs with a PCR, as first seen
  std::array<bool, kMaxPid + 1> scrambled_{};           // a PES start seen scrambled
  std::map<std::uint16_t, std::pair<std::uint64_t, std::int64_t>> first_pts_;  // PID -> (index, wire PTS)
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::int64_t>>>
      pts_log_;                  // first PES PTS per PID
  std::size_t pts_checked_ = 0;  // PES starts looked at for a reachable frame 0
  std::deque<PmtSeen> pmt_seen_;
  bool probed_ = false;
  std::uint16_t program_ = 0, pmt_pid_ = 0, pcr_pid_ = 0, pid_ = 0;
  ClockChoice clock_src_;
  std::optional<std::int64_t> last_stamp_;  // PTS timeline: the last DTS/PTS fed
  bool start_from_pcr_ = false;             // no readable PTS: frame 0 on the PCR timeline
  std::pair<std::uint16_t, std::size_t> clock_checked_{kNullPid, 0};  // (PID, stamps) last checked
  bool clock_ok_ = false;
  bool end_known_ = false;
  std::size_t nulls_ahead_ = 0;  // null packets in the window (about the next second) // and its outcome
  std::unique_ptr<PmtRewriter> pmt_;
  std::unique_ptr<MotionScheduler> sched_;
  detail::MotionEs es_;
  PmtTable last_input_pmt_;
  MuxStats stats_;
  std::int64_t last_time_ = 0;
  // Live mode (mux_live): the polled source, the units stamped but not yet
  // pulled by the scheduler, the latest stream header and when one was last queued.
  LiveUnitSource* live_ = nullptr;
  LiveConfig live_cfg_;
  std::deque<MotionUnit> live_q_;
  std::optional<std::vector<std::uint8_t>> live_header_;
  std::optional<std::int64_t> last_header_at_;
  std::int64_t last_poll_ = INT64_MIN;
  std::int64_t start_ticks_ = 0;
  std::int64_t live_last_ticks_ = INT64_MIN;  // slot times handed out, kept non-decreasing
  // v4 packing (LiveConfig::pack_ms): the PES being filled, when it must be
  // queued at the latest, its units and frames, the limit and one frame.
  std::optional<MotionUnit> pack_;
  std::int64_t pack_due_ = 0;
  std::int64_t pack_pts_ = 0;  // the PES's PTS (continuous 27 MHz)
  std::int64_t pack_next_pts_ =
      INT64_MIN;  // where the last PES's frames end: the next PES starts there at the earliest
  std::size_t pack_units_ = 0, pack_frames_ = 0;
  std::int64_t pack_ticks_ = 0;   // 0: no packing (not v4, or pack_ms 0)
  std::int64_t frame_ticks_ = 0;  // one frame of the stream header's rate (27 MHz)
};

constexpr std::int64_t kLivePollTicks = kPcrHz / 1000;  // poll the live source at most every 1 ms
constexpr std::size_t kLiveBlock = 7;                   // records emitted and flushed together in live mode
// v4 packing: a PES starts where the frames of the one before end, unless
// that is more than this after its arrival stamp (a transmitter clock faster
// than the programme's would otherwise make the PTS creep away from the
// arrival for ever): then it goes back to the arrival stamp.
constexpr std::int64_t kMaxPackSlip = kPcrHz / 2;
constexpr double kLivePackRoomS = 0.35;  // of the live delay, kept for the delivery (the least delay allowed)

void MuxEngine::queue_live(std::vector<std::uint8_t> payload, std::int64_t pts, bool random_access) {
  live_q_.push_back(MotionUnit{std::move(payload), (pts - start_ticks_) / kPcrPerPts, random_access});
}

// The codec and frame rate of the latest stream header (docs/format/stream.md
// §3; `header` is the framed unit): v4 units are packed, others are not.
void MuxEngine::note_live_header(const std::vector<std::uint8_t>& h) {
  pack_ticks_ = 0;
  if (h.size() < 15 || h[0] != 1 || std::memcmp(h.data() + 3, "SGNT", 4) != 0) return;
  const unsigned codec = h[8], num = (h[10] << 8) | h[11], den = (h[12] << 8) | h[13];
  if (codec != 4 || num == 0 || den == 0 || num > 1000 * den) return;
  frame_ticks_ = kPcrHz * den / num;
  const double room_ms = (live_cfg_.delay_s - kLivePackRoomS) * 1000;
  const double ms = std::max(0.0, std::min(live_cfg_.pack_ms, room_ms));
  pack_ticks_ = static_cast<std::int64_t>(ms * kPcrHz / 1000);
  stats_.live_pack_ms = ms;
}

void MuxEngine::flush_pack() {
  if (!pack_) return;
  stats_.live_packs += pack_units_ > 1;
  pack_next_pts_ = pack_pts_ + static_cast<std::int64_t>(pack_frames_) * frame_ticks_;
  live_q_.push_back(std::move(*pack_));
  pack_.reset();
  pack_units_ = pack_frames_ = 0;
}

// One unit for the scheduler. v4 (pack_ticks_ > 0): consecutive units share
// a PES with the PTS of its first (ts-carriage.md §1.1): a stream header
// starts a new PES (a receiver can join there); an access unit joins while
// it is due at most pack_ticks_ after the first (k-th access unit: k frames
// later); the PES is queued when full or pack_ticks_ after its first unit.
// A PES never starts before the frames of the one before end (units that
// arrived in a burst keep the frame rate instead of sharing a PTS).
void MuxEngine::carry_live(std::vector<std::uint8_t> payload, std::int64_t now, std::int64_t pts,
                           bool random_access, bool is_header) {
  if (pack_ticks_ <= 0) {
    flush_pack();
    queue_live(std::move(payload), pts, random_access);
    return;
  }
  if (pack_ && (is_header || pack_->payload.size() + payload.size() > kMaxPackedPayload ||
                static_cast<std::int64_t>(pack_frames_) * frame_ticks_ > pack_ticks_))
    flush_pack();
  if (!pack_) {
    pack_pts_ = pack_next_pts_ > pts && pack_next_pts_ - pts <= kMaxPackSlip ? pack_next_pts_ : pts;
    pack_ = MotionUnit{std::move(payload), (pack_pts_ - start_ticks_) / kPcrPerPts, random_access};
    pack_due_ = now + pack_ticks_;
  } else {
    pack_->payload.insert(pack_->payload.end(), payload.begin(), payload.end());
  }
  ++pack_units_;
  pack_frames_ += !is_header;
  if (static_cast<std::int64_t>(pack_frames_) * frame_ticks_ > pack_ticks_) flush_pack();  // full
}

// Takes what arrived from the live source and stamps it with `now` (the
// programme time of the packet going out) + the delay; repeats the header.
void MuxEngine::poll_live(std::int64_t now) {
  if (last_poll_ != INT64_MIN && now - last_poll_ < kLivePollTicks) return;
  last_poll_ = now;
  const bool ready = pmt_->first_out();
  const std::int64_t pts = now + static_cast<std::int64_t>(live_cfg_.delay_s * kPcrHz);
  const auto repeat = static_cast<std::int64_t>(live_cfg_.header_repeat_s * kPcrHz);
  auto header_due = [&] { return live_header_ && (!last_header_at_ || pts - *last_header_at_ >= repeat); };
  while (auto u = live_->poll()) {
    ++stats_.live_units;
    if (u->is_header) {
      live_header_ = u->payload;
      note_live_header(u->payload);
    }
    if (!ready || u->payload.size() > kMaxPesPayloadWithPts) {
      ++stats_.units_dropped;
      continue;
    }
    if (u->is_header) {
      last_header_at_ = pts;
    } else if (header_due()) {  // the first unit after the PMT, or a header is late
      carry_live(*live_header_, now, pts, true, true);
      last_header_at_ = pts;
      ++stats_.header_repeats;
    }
    carry_live(std::move(u->payload), now, pts, u->random_access || u->is_header, u->is_header);
  }
  if (pack_ && now >= pack_due_) flush_pack();
  if (live_->ended()) {
    flush_pack();
    sched_->source_ended();
    return;
  }
  if (ready && header_due()) {  // quiet source: keep the header going, in a PES of its own
    flush_pack();
    const bool follow = pack_ticks_ > 0 && pack_next_pts_ > pts && pack_next_pts_ - pts <= kMaxPackSlip;
    queue_live(*live_header_, follow ? pack_next_pts_ : pts, true);
    last_header_at_ = pts;
    ++stats_.header_repeats;
  }
}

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
  for (std::uint64_t k = front_; k < done_; ++k) nulls_ahead_ -= slot(k).pid() == kNullPid;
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
  SIGNTS_ASSIGN_OR_RETURN(const RecordBlock b, in_.next_block(room));
  if (b.count == 0) {
    eof_ = true;
    return false;
  }
  const std::uint16_t rs = ring_.record_size();
  for (std::size_t i = 0; i < b.count; ++i) {
    SIGNTS_RETURN_IF_ERROR(add_record(b.bytes.data() + i * rs, b.first_byte_offset + i * rs));
    if (!probed_) {
      SIGNTS_RETURN_IF_ERROR(try_probe(false));
      if (!probed_) continue;
    }
    if (live_ != nullptr) continue;  // emitted once per block, below
    if (clock_.version() != clock_version_ || window_size() >= kMaxLookahead / 2)
      SIGNTS_RETURN_IF_ERROR(emit_ready());
  }
  // Live: the block (a datagram, or what a pipe had) goes out at once, whole:
  // unchanged while the probe goes on, else emitted and flushed.
  if (live_ != nullptr) SIGNTS_RETURN_IF_ERROR(probed_ ? emit_ready() : pass_unprobed());
  return true;
}

Result<void> MuxEngine::add_record(const std::uint8_t* rec, std::uint64_t byte_offset) {
  const std::uint16_t rs = ring_.record_size();
  if (tail_ - std::min(done_, front_) >= ring_.capacity()) {  // live, unprobed: done_ > front_
    SIGNTS_RETURN_IF_ERROR(write_out(front_));
    const std::uint64_t keep = std::min(done_, front_);
    if (tail_ - keep >= ring_.capacity()) ring_.grow(keep, tail_);
  }
  std::memcpy(ring_.at(tail_), rec, rs);
  ring_.offset(tail_) = byte_offset;
  const Slot s = slot(tail_);
  SIGNTS_RETURN_IF_ERROR(on_read(s));
  nulls_ahead_ += s.pid() == kNullPid;
  ++tail_;
  return {};
}

// Hands records [done_, until) to the sink: at most two writes (the ring's
// end), or with the copy path the untouched stretches as input ranges.
Result<void> MuxEngine::write_out(std::uint64_t until) {
  const bool ranges = out_.copies_input();
  while (done_ < until) {
    const std::size_t n = ring_.contiguous(done_, static_cast<std::size_t>(until - done_));
    if (ranges)
      SIGNTS_RETURN_IF_ERROR(write_ranges(done_, n));
    else
      SIGNTS_RETURN_IF_ERROR(
          out_.write(std::span<const std::uint8_t>(ring_.at(done_), n * ring_.record_size())));
    done_ += n;
  }
  return {};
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
    while (j < dirty && ring_.offset(j) == base + (j - k) * rs) ++j;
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

Result<void> MuxEngine::on_read(const Slot& s) {
  ++stats_.packets_in;
  const std::uint16_t pid = s.pid();
  seen_[pid] = true;
  if (probed_ && pid == pid_)
    return Error(ErrorCode::PidInUse, "PID " + hex_pid(pid) + " already carries packets in the input",
                 core::Location::at_packet(s.index, s.byte_offset));
  const bool psi_pid = pid == kPatPid || psi_.is_pmt_pid(pid);
  if (!psi_pid && probed_ && pid != clock_src_.pid) return {};  // nothing to learn from this packet
  if (!psi_pid && probed_ && !clock_src_.from_pts) {            // the clock PID: only a PCR matters
    const std::uint8_t* b = s.rec + s.prefix;
    if ((b[3] & 0x20) == 0 || b[4] == 0 || (b[5] & 0x10) == 0) return {};  // no PCR_flag: no PCR
  }
  auto view = PacketView::parse(s.packet());
  if (!view) return {};
  const bool changed = psi_pid && psi_.feed(*view, s.index, cc_.check(*view));
  for (const Section& sec : psi_.last_sections())
    if (!probed_ && sec.table_id() == 0x02)
      pmt_seen_.push_back({sec.first_packet_index, pid, sec.table_id_extension()});
  if (probed_ && changed) SIGNTS_RETURN_IF_ERROR(on_pmt_change());
  if (probed_) feed_clock(clock_, s, clock_src_, last_stamp_);
  if (!probed_ && view->pcr() && pcrs_seen_[pid]++ == 0) pcr_pids_.push_back(pid);
  if (!probed_ && view->pusi() && view->scrambling() != 0) scrambled_[pid] = true;
  if (!probed_ && view->pusi() && !view->transport_error() && view->scrambling() == 0) {
    const bool want_first = first_pts_.count(pid) == 0;
    auto& log = pts_log_[pid];
    const bool want_log = log.size() < kPtsLogSize;
    if (want_first || want_log) {  // the probe parses each PES header once
      auto h = parse_pes_header(view->payload());
      if (h && h->pts) {
        if (want_first) first_pts_[pid] = {s.index, h->pts->ticks};
        if (want_log) log.emplace_back(s.index, h->pts->ticks);
      }
    }
  }
  return {};
}

// A new input PMT of our programme (a version change): rebuild ours.
Result<void> MuxEngine::on_pmt_change() {
  const PmtTable* pmt = psi_.pmt(program_);
  if (pmt == nullptr || *pmt == last_input_pmt_) return {};
  last_input_pmt_ = *pmt;
  SIGNTS_RETURN_IF_ERROR(pmt_->set_input(*pmt, es_));
  stats_.pmt_versions = pmt_->versions();
  return {};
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
  for (const bool allow_scrambled : {false, true})  // a programme in the clear first
    for (const PatProgram& p : pat->programs) {
      const PmtTable* pmt = p.program_number ? psi_.pmt(p.program_number) : nullptr;
      if (pmt != nullptr && pmt->pcr_pid != kNullPid && (allow_scrambled || !scrambled_video(*pmt)))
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

bool MuxEngine::pid_used(std::uint16_t pid) const {
  if (seen_[pid] || psi_.kind(pid) != PidKind::Unreferenced) return true;
  for (std::uint16_t r : cfg_.reserved_pids)
    if (r == pid) return true;
  for (const auto& [n, pmt] : psi_.pmts())
    if (pmt.find_stream(pid) || pmt.pcr_pid == pid) return true;
  return false;
}

Result<std::uint16_t> MuxEngine::choose_pid(const PmtTable&) const {
  if (cfg_.pid) {
    if (pid_used(*cfg_.pid))
      return Error(ErrorCode::PidInUse, "PID " + hex_pid(*cfg_.pid) + " is already in use in the input");
    return *cfg_.pid;
  }
  for (std::uint16_t pid = 0x0100; pid <= 0x1FFA; ++pid)
    if (!pid_used(pid)) return pid;
  return Error(ErrorCode::PidInUse, "no free PID between 0x0100 and 0x1FFA");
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

Result<void> MuxEngine::finish_probe(const PmtTable& pmt, std::optional<std::int64_t> start_wire) {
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
  es_ = detail::MotionEs{pid_, cfg_.max_bitrate_bps};
  pmt_ = std::make_unique<PmtRewriter>(pmt_pid_);
  last_input_pmt_ = pmt;
  SIGNTS_RETURN_IF_ERROR(pmt_->set_input(pmt, es_));
  for (std::uint64_t k = front_; k < tail_; ++k) feed_clock(clock_, slot(k), clock_src_, last_stamp_);
  const auto t0 = clock_.time_of(front_, true);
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
  sched_ = std::make_unique<MotionScheduler>(
      std::move(units_), detail::SchedulerConfig{pid_, start, static_cast<std::int64_t>(early * kPcrHz),
                                                 static_cast<std::int64_t>(late * kPcrHz), insert, cfg_lead(),
                                                 live_ != nullptr || cfg_.skip_late_start,
                                                 cfg_.max_bitrate_bps, live_ != nullptr});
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
  if (cfg_.mode == MuxMode::Insert || live_ != nullptr) slow_.fill(true);
  clock_version_ = clock_.version() - 1;  // an emit pass is due
  for (std::uint64_t k = front_; k < tail_; ++k)
    if (const Slot s = slot(k); s.pid() == pid_)
      return Error(ErrorCode::PidInUse, "PID " + hex_pid(pid_) + " already carries packets in the input",
                   core::Location::at_packet(s.index, s.byte_offset));
  if (live_ != nullptr) skip_passed();
  return {};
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
  return out_.write(std::span<const std::uint8_t>(rec.data(), s.size));
}

// One slot the emitter looks at: a null packet (free for motion or PMT
// extras), a PMT or PAT packet, or in insert mode any packet boundary.
Result<void> MuxEngine::emit_slot(const Slot& s, SlotTime t) {
  check_next_ = false;
  const std::uint16_t pid = s.pid();
  nulls_ahead_ -= pid == kNullPid;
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
      sched_->note_free_slot(t.ticks);
      SIGNTS_ASSIGN_OR_RETURN(const Packet* m, sched_->offer(t.ticks, t.offset));
      if (m == nullptr) break;
      SIGNTS_RETURN_IF_ERROR(insert(s, *m));
    }
    return {};
  }
  if (pid != kNullPid) return {};
  sched_->note_free_slot(t.ticks, nulls_ahead_);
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

// Emits the window up to `limit` (exclusive). Untouched packets are only
// looked at by PID; they stay in the ring and go out in large blocks.
Result<void> MuxEngine::emit_through(std::uint64_t limit, bool final) {
  const std::uint64_t first = front_;
  const std::uint8_t prefix = stats_.format.prefix;
  for (; front_ < limit; ++front_) {
    const std::uint8_t* p = ring_.at(front_) + prefix;
    const auto pid = static_cast<std::uint16_t>(((p[1] & 0x1F) << 8) | p[2]);
    if (slow_[pid] || check_next_) {
      auto t = clock_.time_of(front_, final);
      if (!t)
        return Error(ErrorCode::NoPcr,
                     "no PCR after packet " + std::to_string(front_) + " to time the motion");
      if (live_ != nullptr) {  // extrapolated times: never back (the next PCR may say slower)
        t->ticks = std::max(t->ticks, live_last_ticks_);
        live_last_ticks_ = t->ticks;
      }
      if (live_ != nullptr && live_cfg_.duration_s &&
          t->ticks - start_ticks_ >= static_cast<std::int64_t>(*live_cfg_.duration_s * kPcrHz)) {
        stats_.packets_out += front_ - first;
        SIGNTS_RETURN_IF_ERROR(write_out(front_));
        eof_ = true;
        stats_.ended_by = "duration";
        done_ = front_ = tail_;  // the rest of the window is not written
        return {};
      }
      SIGNTS_RETURN_IF_ERROR(emit_slot(slot(front_), *t));
    }
    if (front_ + 1 - done_ >= kWriteBlock) SIGNTS_RETURN_IF_ERROR(write_out(front_ + 1));
  }
  stats_.packets_out += front_ - first;
  if (front_ > first)
    if (const auto t = clock_.time_of(front_ - 1, final)) last_time_ = std::max(last_time_, t->ticks);
  clock_.forget_before(front_ < tail_ || live_ != nullptr ? front_ : 0);
  return {};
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
    const std::uint64_t held = clock_.first_after(clock_.last_ticks() - kEndLookahead, front_, limit);
    limit = std::min(limit, std::max(forced, held));
  }
  if (limit > front_) SIGNTS_RETURN_IF_ERROR(emit_through(limit, false));
  return {};
}

Result<MuxStats> MuxEngine::run() {
  SIGNTS_RETURN_IF_ERROR(cfg_.validate());
  stats_.format = in_.format();
  ring_.init(stats_.format.record_size);
  while (!eof_) {
    if (live_ != nullptr && stop_requested()) {
      eof_ = true;
      stats_.ended_by = "stop";
      break;
    }
    if (window_size() >= kMaxLookahead) {  // full: no time for the front yet; extrapolate
      if (!probed_) SIGNTS_RETURN_IF_ERROR(try_probe(true));
      SIGNTS_RETURN_IF_ERROR(emit_through(front_ + 1, true));
      continue;
    }
    SIGNTS_RETURN_IF_ERROR(read_block());
  }
  if (!probed_) {
    if (front_ == tail_) return Error(ErrorCode::NotFound, "the input holds no packets");
    SIGNTS_RETURN_IF_ERROR(try_probe(true));
  }
  if (front_ < tail_) {
    if (live_ == nullptr) {  // the input ends: units due after its end may go early
      end_known_ = true;
      if (const auto end = clock_.time_of(tail_ - 1, true)) sched_->set_end(end->ticks);
    }
    if (!clock_.time_of(front_, true))
      return Error(ErrorCode::NoPcr, "no PCR after packet " + std::to_string(front_) + " to time the motion");
    SIGNTS_RETURN_IF_ERROR(emit_through(tail_, true));
  }
  SIGNTS_RETURN_IF_ERROR(write_out(front_));
  if (live_ != nullptr) {
    flush_pack();
    sched_->source_ended();
  }
  SIGNTS_RETURN_IF_ERROR(sched_->finish(last_time_, cfg_.truncate_at_end || live_ != nullptr));
  SIGNTS_RETURN_IF_ERROR(out_.flush());
  const MuxStats& s = sched_->stats();
  stats_.motion_packets = s.motion_packets;
  stats_.pes_count = s.pes_count;
  stats_.units_left = s.units_left;
  stats_.units_skipped = s.units_skipped;
  stats_.first_pts = s.first_pts;
  stats_.last_pts = s.last_pts;
  stats_.min_margin_s = s.min_margin_s;
  stats_.max_lead_s = s.max_lead_s;
  stats_.pcr_discontinuities = clock_.discontinuities();
  stats_.pcr_outliers = clock_.outliers();
  if (stats_.pcr_outliers > 0)
    stats_.warnings.push_back(
        std::to_string(stats_.pcr_outliers) + " PCR(s) of PID " + hex_pid(clock_src_.pid) +
        " rejected as isolated outliers (off the timeline the PCRs around them agree on)");
  stats_.psi_repaired = psi_.stats().repaired_sections;
  if (stats_.psi_repaired > 0)
    stats_.warnings.push_back(std::to_string(stats_.psi_repaired) +
                              " PAT/PMT section(s) rebuilt from damaged copies (every copy failed its CRC; "
                              "byte-wise majority of the copies, CRC verified): a damaged capture");
  stats_.reader = in_.stats();
  return stats_;
}

}  // namespace

Result<void> MuxConfig::validate() const {
  if (pid && (*pid < 0x0020 || *pid > 0x1FFA))
    return Error(ErrorCode::InvalidConfig, "the motion PID must be in 0x0020-0x1FFA (13818-1 Table 2-3)");
  if (max_bitrate_bps < 0 || max_bitrate_bps > 0x3FFFFF * 400.0)
    return Error(ErrorCode::InvalidConfig, "maximum bitrate out of range");
  if (early_guard_s.value_or(0) < 0 || late_guard_s.value_or(0) < 0 ||
      early_guard_s.value_or(0) + late_guard_s.value_or(0) >= 1.0)
    return Error(ErrorCode::InvalidConfig, "timing guards must be >= 0 and leave room in the 1 s window");
  if (!(target_lead_s >= 0 && target_lead_s <= 1.0))
    return Error(ErrorCode::InvalidConfig, "target lead must be between 0 and 1 s");
  return {};
}

Result<MuxStats> mux_motion(PacketReader& input, UnitSource units, PacketSink& output,
                            const MuxConfig& config) {
  MuxEngine engine(input, std::move(units), output, config);
  return engine.run();
}

Result<void> LiveConfig::validate() const {
  if (!(delay_s >= 0.35 && delay_s <= 0.99))
    return Error(ErrorCode::InvalidConfig, "the live delay must be between 0.35 and 0.99 s");
  if (!(header_repeat_s > 0 && header_repeat_s <= 1.0))
    return Error(ErrorCode::InvalidConfig, "the header repetition must be above 0 and at most 1 s");
  if (duration_s && !(*duration_s > 0))
    return Error(ErrorCode::InvalidConfig, "the duration must be above 0 s");
  return {};
}

Result<MuxStats> mux_live(PacketReader& input, LiveUnitSource& units, PacketSink& output,
                          const MuxConfig& config, const LiveConfig& live) {
  SIGNTS_RETURN_IF_ERROR(live.validate());
  MuxEngine engine(input, units, output, config, live);
  return engine.run();
}

UnitSource units_from(const std::vector<MotionUnit>& units) {
  return [&units, i = std::size_t{0}]() mutable -> std::optional<MotionUnit> {
    if (i >= units.size()) return std::nullopt;
    return units[i++];
  };
}

}  // namespace signts::ts
