// SPDX-License-Identifier: MIT
#pragma once
// The mux engine, private to signts::ts: one class whose work is split by
// stage into files (issue 13, "probe -> plan -> emit"):
//   mux_probe.cpp  the look-ahead at the head of the input: programme, clock
//                  (choose_pcr_pid, PcrTimeline), first PTS, reachable start;
//   mux_plan.cpp   the decisions: the PID, the PMT rewrite, the schedule and
//                  the time base (the fallbacks for imperfect streams);
//   mux_emit.cpp   reading blocks into the ring, the slots, writing blocks out;
//   mux_live.cpp   live mode: units timed at arrival, v4 packing, no hold;
//   mux_engine.cpp the loop (run) and the public entry points.
// See the READ ME FIRST block in signts/ts/mux.hpp.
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

namespace signts::ts::detail {

using core::Error;
using core::ErrorCode;
using core::Result;

// Packets held ahead at most: the ring less the room for a write block.
// Records handed to the sink at once (about 1.5 MB: larger writes cost the kernel less).
constexpr std::size_t kWriteBlock = 8192;
constexpr std::size_t kMaxLookahead = (std::size_t{1} << 16) - kWriteBlock;
constexpr std::uint64_t kPatRepeatsBeforeChoice = 5;
constexpr int kMaxInsertsPerSlot = 16;
constexpr std::size_t kPtsLogSize = 512;  // PES starts remembered per PID during start-up
// Between the new PMT and frame 0's PTS: the pacing lead plus half the
// largest pacing span, so that the first group can go out smoothly.
constexpr std::int64_t kReachExtra = kPcrHz / 8;
constexpr std::int64_t kPtsClockDelay = kPcrHz / 2;  // PTS timeline: clock = DTS (else PTS) - 0.5 s
constexpr std::int64_t kNoPtsStartDelay = kPcrHz;    // no readable PTS: frame 0 at first PCR + 1 s
constexpr std::uint32_t kPcrsElsewhere = 16;         // PCRs seen on another PID before we trust it
// (MuxConfig::hold_s: how long packets are held back to see the end of the input coming)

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
// the sink in large blocks; [front, tail) is the window. Each record is a
// pointer: into the ring's own storage (a copy), or, from a source that pins
// its blocks (PacketReader::pinned), straight into the block it was read into
// (no copy: the block stays until the engine releases it). The own storage is
// allocated at the first copy. The ring starts small (tiny inputs cost little)
// and doubles up to kRingMax records.
class RecordRing {
 public:
  void init(std::uint16_t record_size) {
    rs_ = record_size;
    grow_to(kRingStart, 0, 0);
  }
  std::uint8_t* at(std::uint64_t k) const { return ptr_[static_cast<std::size_t>(k & mask_)]; }
  void set(std::uint64_t k, std::uint8_t* rec) { ptr_[static_cast<std::size_t>(k & mask_)] = rec; }
  // Record k's place in the own storage (allocated on first use).
  std::uint8_t* own(std::uint64_t k) {
    if (!buf_) buf_ = detail::big_buffer(capacity() * rs_);  // huge pages from 512 KiB on
    return buf_.get() + static_cast<std::size_t>(k & mask_) * rs_;
  }
  bool is_own(std::uint64_t k) const {
    const std::uint8_t* p = at(k);
    return buf_ && p >= buf_.get() && p < buf_.get() + capacity() * rs_;
  }
  std::uint64_t& offset(std::uint64_t k) { return offs_[static_cast<std::size_t>(k & mask_)]; }
  std::size_t capacity() const { return mask_ + 1; }
  bool can_grow() const { return capacity() < kRingMax; }
  // Doubles the ring, keeping records [from, to).
  void grow(std::uint64_t from, std::uint64_t to) { grow_to(capacity() * 2, from, to); }
  // Of records [k, k + n) (n >= 1), how many from k on lie back to back in memory.
  std::size_t adjacent(std::uint64_t k, std::size_t n) const {
    const std::uint8_t* p = at(k);
    std::size_t i = 1;
    while (i < n && at(k + i) == p + i * rs_) ++i;
    return i;
  }
  // Contiguous slots of records [k, k + n) that do not cross the ring's end: how many.
  std::size_t contiguous(std::uint64_t k, std::size_t n) const {
    return std::min<std::size_t>(n, capacity() - static_cast<std::size_t>(k & mask_));
  }
  std::uint16_t record_size() const { return rs_; }

  static constexpr std::size_t kRingStart = std::size_t{1} << 9;  // 96 KB: a tiny input costs little
  static constexpr std::size_t kRingMax = std::size_t{1} << 16;

 private:
  void grow_to(std::size_t cap, std::uint64_t from, std::uint64_t to) {
    std::unique_ptr<std::uint8_t*[]> np(new std::uint8_t*[cap]);
    std::unique_ptr<std::uint64_t[]> no(new std::uint64_t[cap]);
    detail::BigBuffer nb;
    for (std::uint64_t k = from; k < to; ++k) {
      const auto j = static_cast<std::size_t>(k & (cap - 1));
      np[j] = at(k);
      if (is_own(k)) {  // copies move to the new storage
        if (!nb) nb = detail::big_buffer(cap * rs_);
        np[j] = nb.get() + j * rs_;
        std::memcpy(np[j], at(k), rs_);
      }
      no[j] = offset(k);
    }
    ptr_ = std::move(np);
    offs_ = std::move(no);
    buf_ = std::move(nb);
    mask_ = cap - 1;
  }
  std::unique_ptr<std::uint8_t*[]> ptr_;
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
inline void feed_clock(PcrClock& c, const Slot& s, const ClockChoice& src,
                       std::optional<std::int64_t>& last) {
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
  Result<void> make_room();
  Result<void> add_record();
  void skim(std::uint64_t stop);
  // After the probe: on_read must see this packet (PSI, the motion PID, a PCR of the clock PID).
  bool watched(const std::uint8_t* p, std::uint16_t pid) const {
    const std::uint8_t w = watch_[pid];
    return w == kWatchAll || (w == kWatchPcr && (p[3] & 0x20) && p[4] != 0 && (p[5] & 0x10)) ||
           psi_.is_pmt_pid(pid);
  }
  Result<void> emit_ready();
  Result<void> emit_through(std::uint64_t limit, bool final);
  Result<bool> look_at_front(bool final);
  Result<void> write_out(std::uint64_t until);
  Result<void> write_ranges(std::uint64_t k, std::size_t n);
  void release_pins();
  void unpin();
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
  double window_null_bps(const PcrClock& c) const;
  // MuxMode::Auto's rule: the window's null packets (as `null_bps`) cannot carry
  // the motion: none at all, or fewer than its announced rate.
  bool too_few_nulls(double null_bps) const { return !free_seen() || null_bps < cfg_.max_bitrate_bps; }
  // A null packet, or one of a motion stream taken out (MuxConfig::replace_motion), was seen.
  bool free_seen() const {
    return seen_[kNullPid] || std::any_of(stats_.replaced_pids.begin(), stats_.replaced_pids.end(),
                                          [&](std::uint16_t p) { return seen_[p]; });
  }
  void choose_replaced(const PmtTable& pmt);
  // A PID of a motion stream taken out (MuxConfig::replace_motion).
  bool dropped(std::uint16_t pid) const { return pid != kNullPid && free_[pid]; }
  Result<std::uint16_t> choose_pid(const PmtTable& pmt) const;
  bool pid_used(std::uint16_t pid) const;
  Result<void> emit_slot(const Slot& s, SlotTime t);
  void put(const Slot& s, const Packet& p);
  Result<void> insert(const Slot& s, const Packet& p);
  std::int64_t insert_time(std::uint64_t index, std::int64_t input_time);
  Result<void> on_pmt_change();
  Result<void> apply_pmt_changes(std::uint64_t index);
  void mark_from(std::uint64_t from, std::uint16_t pid);
  void poll_live(std::int64_t now);
  std::int64_t queue_live(std::vector<std::uint8_t> payload, std::int64_t pts, bool random_access,
                          std::optional<std::int64_t> carried = std::nullopt);
  std::int64_t follow_pts(std::int64_t stamp) const;
  void carry_live(std::vector<std::uint8_t> payload, std::int64_t pts, bool random_access, bool is_header);
  void flush_pack();
  void cut_pack();
  void cut_split();
  bool splits() const { return pack_ticks_ > 0 && live_cfg_.pack_mode == PackMode::Split; }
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
  bool all_slow_ = false;                 // insert mode and live: every slot is looked at
  bool quick_nulls_ = false;              // replace mode, file input: emit_through's null fast path
  std::vector<std::uint64_t> marks_;      // else: the records of slow_ PIDs, from mark_head_ on
  std::size_t mark_head_ = 0;
  std::array<std::uint8_t, kMaxPid + 1> watch_{};  // after the probe: PIDs on_read looks at (and PMT PIDs)
  static constexpr std::uint8_t kWatchAll = 1, kWatchPcr = 2;
  std::uint64_t clock_version_ = 0;  // clock_.version() at the last emit pass
  bool check_next_ = false;          // the slot after a PMT packet is looked at too
  // Copy path (PacketSink::copies_input): records rewritten in place, in
  // increasing order, from dirty_head_ on; the others are the input's bytes.
  std::vector<std::uint64_t> dirty_;
  std::size_t dirty_head_ = 0;
  bool eof_ = false;
  ProgramMap psi_;
  ContinuityChecker cc_;
  PcrClock clock_;
  std::array<bool, kMaxPid + 1> seen_{};
  // Slots free for the motion: null packets, and after the probe the packets
  // of the motion streams taken out (dropped(), MuxConfig::replace_motion),
  // which the emitter makes null packets first.
  std::array<bool, kMaxPid + 1> free_ = [] {
    std::array<bool, kMaxPid + 1> a{};
    a[kNullPid] = true;
    return a;
  }();
  std::size_t nulls_checked_stamps_ = SIZE_MAX;  // MuxMode::Auto: clock stamps when the window was last timed
  bool auto_waits_ = true;                       // MuxMode::Auto: the answer then (wait for more input)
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
  std::size_t nulls_ahead_ = 0;  // free slots (free_) in the window (about the next second)
  // The near look-ahead (MotionScheduler::kNearHorizonS; replace mode, a file
  // input): the marks of the records up to near_records_ ahead of the front
  // (the horizon at the input's packet rate, measured from the clock every
  // kNearRemeasure records; 0: not measured yet) are scanned once each
  // (near_mark_: the first not yet), and each stretch between two free slots
  // longer than near_gap_records_ is queued (record before, record after).
  static constexpr std::uint64_t kNearRemeasure = 16384;
  bool near_on_ = false;
  std::uint64_t near_records_ = 0, near_gap_records_ = 0, near_measured_at_ = 0;
  std::uint64_t near_last_free_ = 0;  // the last free slot scanned (or the front, if later)
  std::size_t near_mark_ = 0;
  std::deque<std::pair<std::uint64_t, std::uint64_t>> near_gaps_;
  void measure_near(std::uint64_t index);
  // For the free slot at `index`: the time before which the motion's packets
  // must go, for a stretch without free slots ahead (INT64_MIN: none).
  std::int64_t send_before(std::uint64_t index);
  std::unique_ptr<PmtRewriter> pmt_;
  std::unique_ptr<MotionScheduler> sched_;
  detail::MotionEs es_;
  PmtTable last_input_pmt_;
  // The programme's PMT as read after the probe (a new version, or a PAT that
  // moved it to another PID): applied when the emitter reaches the packet where
  // the input's new section starts, so that the output's PMT changes where the
  // input's does, not a look-ahead earlier.
  struct PmtChange {
    std::uint64_t at = 0;
    std::uint16_t pmt_pid = 0;
    PmtTable table;
  };
  std::deque<PmtChange> pmt_changes_;
  std::uint16_t read_pmt_pid_ = 0;  // the programme's PMT PID as the input read so far has it
  MuxStats stats_;
  std::int64_t last_time_ = 0;
  // Insert mode (file input): slots timed by their output position
  // (insert_time): packets inserted so far, the PCR interval being emitted
  // (its first anchor's index), the last output position timed and its time,
  // the inserts still expected in the interval and when they were estimated.
  std::uint64_t inserted_ = 0;
  std::uint64_t ins_interval_ = UINT64_MAX;
  std::uint64_t ins_last_pos_ = 0;
  std::int64_t ins_last_ticks_ = 0;
  std::uint64_t ins_expected_ = 0;
  std::uint64_t ins_estimated_at_ = UINT64_MAX;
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
  // v4 packing (LiveConfig::pack_ms): the units waiting for their PES, each
  // with its PTS stamp (arrival + delay, continuous 27 MHz), the limit and one frame.
  LivePackWindow pack_;
  // Split payloads (LiveConfig::pack_mode, ts-carriage.md §1.2): the unit
  // stream waiting for its PES, and the PTS the receiver will give the unit
  // the last PES left unfinished.
  LiveSplitWindow split_;
  std::int64_t cont_pts_ = 0;
  std::int64_t live_floor_ = INT64_MIN;  // the PTS (27 MHz) of the last unit queued
  std::int64_t pack_next_pts_ =
      INT64_MIN;                 // where the last PES's frames end: the next PES starts there at the earliest
  std::int64_t pack_ticks_ = 0;  // 0: no packing (not v4, or pack_ms 0)
  std::int64_t frame_ticks_ = 0;  // one frame of the stream header's rate (27 MHz)
};

// Live mode (mux_live.cpp; kLiveBlock also in mux_emit.cpp).
constexpr std::int64_t kLivePollTicks = kPcrHz / 1000;  // poll the live source at most every 1 ms
constexpr std::size_t kLiveBlock = 7;                   // records emitted and flushed together in live mode
// v4 packing: a PES starts where the frames of the one before end, unless
// that is more than this after its arrival stamp (a transmitter clock faster
// than the programme's would otherwise make the PTS creep away from the
// arrival for ever): then it goes back to the arrival stamp.
constexpr std::int64_t kMaxPackSlip = kPcrHz / 2;
constexpr double kLivePackRoomS = 0.35;  // of the live delay, kept for the delivery (the least delay allowed)

}  // namespace signts::ts::detail
