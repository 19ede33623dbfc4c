// SPDX-License-Identifier: MIT
#pragma once
// Decides, slot by slot, whether a motion packet goes out now. Units are
// sent in order; unit n may start once t > PTS - 1 s + early guard and must
// be complete by PTS - late guard.
//  - Pacing: packets follow pacing.hpp (each group of units that share a PTS
//    spread over the time before it); a packet behind its ideal time goes at
//    the next free slot. A packet goes ahead of its ideal time only when free
//    slots are scarce (in the last second and in the look-ahead of the next,
//    fewer than 1.5 times what the last second of motion needed; never in
//    insert mode, where every packet boundary is a slot), or when its group
//    could not finish on its pacing before the end of the input (known about
//    1 s ahead).
//  - Cap: the announced maximum bitrate (the PMT's maximum_bitrate_descriptor)
//    is kept: no window of length L in [1 s, 1.04 s] holds more motion packets
//    than the rate allows in max(1 s, L), as a packet that a stretch without
//    nulls delayed would otherwise bunch with the ones after it. The cap gives
//    way 151 ms before PTS (150 ms before replace mode's deadline; insert mode
//    too, whose deadline is PTS - 100 ms).
//  - Buffer: a transport-buffer model (512 bytes, leak 2 Mbit/s; 13818-1
//    §2.4.2.3 TB_n) spreads the packets unless the deadline is less than half
//    the window away.
//  - Start: before the first packet, a group that cannot be delivered smoothly
//    (its pacing would start before the first new PMT is out) is skipped, and
//    so is every group up to the next random access unit (a stream header):
//    the motion starts with the first group a receiver can decode that can
//    still be delivered in time (SchedulerConfig::skip_late_start; off: a
//    Timing error).
#include <algorithm>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "signts/ts/mux.hpp"
#include "signts/ts/pes.hpp"

namespace signts::ts::detail {

using core::Error;
using core::ErrorCode;
using core::Result;

struct SchedulerConfig {
  std::uint16_t pid = 0;
  std::int64_t start_ticks = 0;  ///< continuous 27 MHz time of offset 0
  std::int64_t early_guard = 0;  ///< ticks
  std::int64_t late_guard = 0;   ///< ticks
  bool insert = false;           ///< free slots are packet boundaries, not nulls (wording of errors)
  std::int64_t lead = 0;         ///< a group's packets are due by PTS - lead
  bool skip_late_start = true;   ///< skip leading groups that can no longer be delivered in time
  double cap_bps = 0;            ///< the announced maximum bitrate (0: none), kept over every 1 s
  /// Live source: an empty pull means "nothing yet", not the end (see source_ended()).
  bool live = false;
  /// The continuity counter of the first packet (a live re-sign continues the
  /// counter of the motion stream it takes the PID of, so the PID has no gap).
  std::uint8_t first_cc = 0;
  /// A file mux, not --strict: a unit no free slot came in time for is dropped
  /// as live (within a bound: MotionScheduler::check_deadline_slow).
  bool drop_late = false;
};

class MotionScheduler {
 public:
  MotionScheduler(UnitSource source, SchedulerConfig cfg);
  /// A slot at continuous time `t` is free: returns the packet to put there,
  /// or nullptr. `offset` converts continuous time to the wire PTS.
  Result<const Packet*> offer(std::int64_t t, std::int64_t offset) {
    if (offers_nothing(t)) return static_cast<const Packet*>(nullptr);  // what offer_slow() would say
    return offer_slow(t, offset);
  }
  /// Called for every slot: fails when the current unit missed its deadline.
  Result<void> check_deadline(std::int64_t t, std::uint64_t packet_index, bool pmt_out) {
    if (quiet_.valid && pmt_out && t <= quiet_.deadline) return {};
    return check_deadline_slow(t, packet_index, pmt_out);
  }
  /// End of input: fails if units are left, unless `truncate` (then they are counted).
  Result<void> finish(std::int64_t t_end, bool truncate);
  /// At the end of the input in insert mode or live (where the output may grow):
  /// the packets of a PES begun and not finished, to go after the input's last
  /// packet (the output ended in a cut PES: demux called the fresh file damaged).
  /// Empty in replace mode, which begins no PES it cannot finish. Before finish().
  std::vector<Packet> take_unfinished();
  /// A free slot at `t` (for the needed/available figures); `ahead`: free
  /// slots known to follow within about a second (replace mode's look-ahead);
  /// `send_before`: packets due before it go at once, as room allows (a stretch
  /// without free slots ahead would make them late; INT64_MIN: none).
  void note_free_slot(std::int64_t t, std::size_t ahead = 0, std::int64_t send_before = INT64_MIN) {
    free_ahead_ = ahead;
    send_before_ = send_before;
    free_slots_.push_back(t);
    while (free_slots_.front() <= t - kMaxLead) free_slots_.pop_front();
  }
  /// A free null slot at `t` (replace mode, the first PMT out): when
  /// check_deadline() would pass and offer() give nothing, notes the slot as
  /// note_free_slot(t, ahead) does and returns true; else changes nothing.
  bool passes_null(std::int64_t t, std::size_t ahead, std::int64_t send_before) {
    if (!quiet_.valid || t > quiet_.deadline) return false;
    note_free_slot(t, ahead, send_before);
    if (offers_nothing(t)) return true;
    free_slots_.pop_back();  // the caller's emit_slot() notes it (the older ones it drops, it would drop too)
    return false;
  }
  /// Motion packets not yet sent whose ideal time (the pacing) is before `t`:
  /// what the mux expects to insert up to then (insert mode times its slots
  /// by output position, MuxEngine::insert_time). Reads units ahead from a
  /// file source (never from a live one: 0 beyond what is loaded).
  std::size_t expected_before(std::int64_t t);
  /// The input ends at `t` (known about 1 s ahead): packets may go ahead of their pacing.
  void set_end(std::int64_t t) {
    end_ = t;
    quiet_.valid = false;
  }
  bool done();
  /// Live: the source will give no more units (an empty pull is now the end).
  void source_ended() { live_ended_ = true; }
  MuxStats& stats() { return stats_; }

  /// The near look-ahead: a stretch of input without a free slot (a video
  /// encoder's I-frame burst in a CBR multiplex: 0.2-0.4 s without null
  /// packets) longer than kNearGapS, seen within the next kNearHorizonS, makes
  /// the packets due up to its end less the lead (plus kNearMarginS) go before it.
  static constexpr double kNearHorizonS = 1.0, kNearGapS = 0.15, kNearMarginS = 0.05;

 private:
  /// A start without room is skipped for at most this long (check_deadline_slow).
  static constexpr std::int64_t kRoomSkip = 5 * kPcrHz;
  static constexpr std::int64_t kDropStretch = 3 * kPcrHz;  // drop_late: the longest stretch of drops
  static constexpr std::int64_t kMaxLead = kPcrHz;  // 1 s: §2.4.2.6 end-to-end delay for non-14496 data

  static constexpr std::int64_t kCapGivesWay = kPcrHz * 3 / 20;  // 150 ms before a deadline
  void forget_current();  // the current unit goes unsent: out of the last second's count too
  Result<const Packet*> offer_slow(std::int64_t t, std::int64_t offset);
  Result<void> check_deadline_slow(std::int64_t t, std::uint64_t packet_index, bool pmt_out);
  void note_quiet();  // fills quiet_ from the current unit, when the inline tests may stand in
  // From quiet_: offer_slow() would return nullptr at `t` and change nothing.
  bool offers_nothing(std::int64_t t) const {
    return quiet_.valid &&
           (t <= quiet_.early || t < quiet_.capped ||
            (t < quiet_.due && quiet_.due >= send_before_ && !quiet_.past_end && room_is_plenty()));
  }
  struct Current {
    MotionUnit unit;
    std::int64_t pts = 0;  // continuous ticks
    std::vector<Packet> packets;
    std::size_t next = 0;
    std::size_t group_first = 0;  // index of this unit's first packet in its group
    std::int64_t first_arrival = 0;
    std::int64_t due_next = 0;  // due(next), computed for next == due_for
    std::size_t due_for = SIZE_MAX;
    bool late = false;  // live: past its deadline with part of it sent; it finishes late
  };
  struct Group {
    std::int64_t pts = 0;
    std::int64_t span = 0;
    std::size_t packets = 0;
    bool random_access = true;
  };
  Result<std::optional<MotionUnit>> pull();       // next unit (read ahead first), checked
  Result<std::optional<MotionUnit>> fetch();      // next unit from the source, checked
  const MotionUnit* future_unit(std::size_t k);   // k-th unit after the loaded ones (peek_ is 0)
  Result<bool> load_group();                      // the next group into group_units_; false at end
  Result<bool> load();                            // next unit into current_; false at end
  Result<void> skip_group(bool no_room = false);  // no_room: for want of a free slot (units_skipped_no_room)
  std::int64_t due(std::size_t j) const;          // ideal time of packet j of the current group
  // Before this the cap is kept for the current unit (see offer_slow()).
  std::int64_t cap_gives_way(const Current& c) const {
    return c.pts - std::min<std::int64_t>(cfg_.late_guard, kPcrHz / 1000) - kCapGivesWay;
  }
  bool tb_allows(std::int64_t t) const;
  bool cap_allows(std::int64_t t);
  // Whether `n` more packets, sent at `t` or later, keep every window under
  // the cap whenever they go: those sent in the last 1.04 s plus n within a
  // second's worth (conservative; for a PES begun near the input's end).
  bool cap_allows_by_end(std::int64_t t, std::size_t n) const;
  bool room_is_plenty() const {
    if (cfg_.insert) return true;  // every packet boundary is a slot: nothing to send early for
    return 2 * std::max(free_slots_.size(), free_ahead_) >= 3 * recent_packets_;
  }
  std::string room_message(std::int64_t t);  // consumes units: only on the error path
  double seconds(std::int64_t ticks) const { return static_cast<double>(ticks - cfg_.start_ticks) / kPcrHz; }

  UnitSource source_;
  SchedulerConfig cfg_;
  PesPacketizer packetizer_;
  std::optional<Current> current_;
  std::deque<MotionUnit> group_units_;  // the current group's units not yet loaded
  std::optional<MotionUnit> peek_;      // first unit of the next group
  std::deque<MotionUnit> ahead_;        // units read ahead after peek_ (expected_before)
  std::optional<Error> ahead_error_;    // a read-ahead that failed: returned by pull() in turn
  Group group_;
  std::size_t group_next_packet_ = 0;  // packets of the group loaded so far
  std::optional<std::int64_t> prev_group_pts_;
  std::optional<std::int64_t> end_;
  std::optional<std::int64_t> pmt_out_at_;       // when the first new PMT was out
  std::optional<std::int64_t> room_skip_since_;  // the first group skipped for want of a free slot
  // drop_late: the stretch of dropped units going on (no unit carried since its
  // first drop), with what the mux would have said there.
  std::optional<std::int64_t> drop_stretch_since_;
  std::string drop_stretch_message_;
  std::uint64_t drop_stretch_index_ = 0;
  std::size_t free_ahead_ = 0;               // free slots in the next second, as last told
  std::int64_t send_before_ = INT64_MIN;     // packets due before it go at once (note_free_slot)
  std::deque<std::int64_t> sent_;            // times of the motion packets of the last 1.1 s
  std::int64_t cap_wait_until_ = INT64_MIN;  // cap_allows: refused before this (until the next send)
  std::vector<Packet> finished_;             // packets of the unit just completed
  bool exhausted_ = false;
  bool live_ended_ = false;
  std::int64_t last_offset_90k_ = INT64_MIN;
  std::uint64_t unit_index_ = 0;  // index of the current unit
  std::uint64_t pulled_ = 0;
  double tb_fill_ = 0;  // bytes
  std::int64_t tb_time_ = 0;
  std::deque<std::int64_t> free_slots_;                            // times of free slots in the last second
  std::deque<std::pair<std::int64_t, std::size_t>> recent_units_;  // (pts, packets) of the last second
  std::size_t recent_packets_ = 0;                                 // their packets, summed
  MuxStats stats_;
  // The free slots at which offer() and check_deadline() would change nothing
  // (the current unit loaded, something already sent, the first PMT out):
  // offer() returns nullptr for t <= early, or t < due while room is plenty
  // and the group is not past the end, or t < capped (the cap refuses);
  // check_deadline() passes for t <= deadline. Computed by note_quiet(), dropped whenever that state changes.
  struct Quiet {
    bool valid = false;
    bool past_end = false;
    std::int64_t early = 0, due = 0, deadline = 0, capped = INT64_MIN;
  } quiet_;
};

}  // namespace signts::ts::detail
