// SPDX-License-Identifier: MIT
#include "motion_scheduler.hpp"

#include <algorithm>
#include <cstdio>

#include "pacing.hpp"

namespace signts::ts::detail {

using core::Error;
using core::ErrorCode;
using core::Result;

namespace {
constexpr double kTbSize = 512;                           // TB_n bytes
constexpr double kTbLeakBytesPerTick = 2e6 / 8 / kPcrHz;  // our leak rate Rx: 2 Mbit/s
constexpr std::int64_t kCapSpan = kPcrHz * 104 / 100;     // the cap holds over windows up to 1.04 s

std::string kbps(double bps) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f kbit/s", bps / 1000);
  return b;
}
}  // namespace

MotionScheduler::MotionScheduler(UnitSource source, SchedulerConfig cfg)
    : source_(std::move(source)), cfg_(cfg), packetizer_(cfg.pid, cfg.first_cc) {}

Result<std::optional<MotionUnit>> MotionScheduler::pull() {
  if (!ahead_.empty()) {
    std::optional<MotionUnit> u = std::move(ahead_.front());
    ahead_.pop_front();
    return u;
  }
  if (ahead_error_) {
    Error e = *ahead_error_;
    ahead_error_.reset();
    return e;
  }
  return fetch();
}

Result<std::optional<MotionUnit>> MotionScheduler::fetch() {
  if (exhausted_) return std::optional<MotionUnit>();
  std::optional<MotionUnit> u = source_();
  if (!u) {
    exhausted_ = !cfg_.live || live_ended_;
    return u;
  }
  const std::uint64_t n = pulled_++;
  if (u->pts_offset_90k < last_offset_90k_)
    return Error(ErrorCode::Timing, "motion unit " + std::to_string(n) + " goes back in time (PTS order)");
  if (u->payload.size() > kMaxPesPayloadWithPts)
    return Error(ErrorCode::InvalidArgument, "motion unit " + std::to_string(n) + " of " +
                                                 std::to_string(u->payload.size()) +
                                                 " bytes exceeds one PES");
  last_offset_90k_ = u->pts_offset_90k;
  return u;
}

// The units sharing the next PTS, and the first unit after them (peek_).
Result<bool> MotionScheduler::load_group() {
  std::optional<MotionUnit> first = std::move(peek_);
  peek_.reset();
  if (!first) {
    SIGNTS_ASSIGN_OR_RETURN(first, pull());
  }
  if (!first) return false;
  group_ = Group{};
  group_.pts = cfg_.start_ticks + first->pts_offset_90k * kPcrPerPts;
  group_.random_access = first->random_access;
  group_.packets = pes_packet_count(first->payload.size());
  const std::int64_t offset = first->pts_offset_90k;
  group_units_.push_back(std::move(*first));
  for (;;) {
    SIGNTS_ASSIGN_OR_RETURN(std::optional<MotionUnit> u, pull());
    if (!u) break;
    if (u->pts_offset_90k != offset) {
      peek_ = std::move(u);
      break;
    }
    group_.packets += pes_packet_count(u->payload.size());
    group_units_.push_back(std::move(*u));
  }
  std::optional<std::int64_t> next;
  if (peek_) next = cfg_.start_ticks + peek_->pts_offset_90k * kPcrPerPts;
  group_.span = pace_span(prev_group_pts_, next, group_.pts);
  prev_group_pts_ = group_.pts;
  group_next_packet_ = 0;
  return true;
}

Result<bool> MotionScheduler::load() {
  if (current_) return true;
  quiet_.valid = false;
  if (group_units_.empty()) {
    SIGNTS_ASSIGN_OR_RETURN(const bool got, load_group());
    if (!got) return false;
  }
  Current c;
  c.unit = std::move(group_units_.front());
  group_units_.pop_front();
  c.pts = group_.pts;
  c.group_first = group_next_packet_;
  group_next_packet_ += pes_packet_count(c.unit.payload.size());
  current_ = std::move(c);
  recent_units_.emplace_back(current_->pts, pes_packet_count(current_->unit.payload.size()));
  recent_packets_ += recent_units_.back().second;
  while (recent_units_.front().first < current_->pts - kMaxLead) {
    recent_packets_ -= recent_units_.front().second;
    recent_units_.pop_front();
  }
  return true;
}

void MotionScheduler::forget_current() {
  current_.reset();
  if (!recent_units_.empty()) {
    recent_packets_ -= recent_units_.back().second;
    recent_units_.pop_back();
  }
}

// Drops the current group before anything of it was sent.
Result<void> MotionScheduler::skip_group(bool no_room) {
  quiet_.valid = false;
  const std::size_t n = 1 + group_units_.size();
  forget_current();
  group_units_.clear();
  stats_.units_skipped += n;
  if (no_room) stats_.units_skipped_no_room += n;
  unit_index_ += n;
  return {};
}

bool MotionScheduler::done() {
  return !current_ && group_units_.empty() && !peek_ && ahead_.empty() && !ahead_error_ && exhausted_;
}

const MotionUnit* MotionScheduler::future_unit(std::size_t k) {
  if (!peek_) return nullptr;  // no unit after the current group
  if (k == 0) return &*peek_;
  while (ahead_.size() < k && !ahead_error_ && !cfg_.live) {
    Result<std::optional<MotionUnit>> u = fetch();
    if (!u) {
      ahead_error_ = u.error();
      break;
    }
    if (!*u) break;
    ahead_.push_back(std::move(**u));
  }
  return k <= ahead_.size() ? &ahead_[k - 1] : nullptr;
}

std::size_t MotionScheduler::expected_before(std::int64_t t) {
  std::size_t n = 0;
  std::optional<std::int64_t> prev = prev_group_pts_;
  if (current_ || !group_units_.empty()) {  // the rest of the current group
    const std::size_t from = current_ ? current_->group_first + current_->next : group_next_packet_;
    for (std::size_t j = from; j < group_.packets; ++j)
      n += pace_time(group_.pts - cfg_.lead, group_.span, j, group_.packets) < t;
  }
  // The groups after it, as load_group() will pace them.
  for (std::size_t k = 0;;) {
    const MotionUnit* u = future_unit(k);
    if (u == nullptr) break;
    const std::int64_t offset = u->pts_offset_90k;
    const std::int64_t pts = cfg_.start_ticks + offset * kPcrPerPts;
    if (pts - cfg_.lead - kPaceMaxSpan >= t) break;  // this group and the later ones start after t
    std::size_t packets = 0;
    for (; u != nullptr && u->pts_offset_90k == offset; u = future_unit(++k))
      packets += pes_packet_count(u->payload.size());
    std::optional<std::int64_t> next;
    if (u != nullptr) next = cfg_.start_ticks + u->pts_offset_90k * kPcrPerPts;
    const std::int64_t span = pace_span(prev, next, pts);
    for (std::size_t j = 0; j < packets; ++j) n += pace_time(pts - cfg_.lead, span, j, packets) < t;
    prev = pts;
  }
  return n;
}

std::int64_t MotionScheduler::due(std::size_t j) const {
  return pace_time(group_.pts - cfg_.lead, group_.span, current_->group_first + j, group_.packets);
}

bool MotionScheduler::tb_allows(std::int64_t t) const {
  const double drained = std::max(0.0, tb_fill_ - static_cast<double>(t - tb_time_) * kTbLeakBytesPerTick);
  return drained + kPacketSize <= kTbSize;
}

// No window of length L in [1 s, 1.04 s] (a bitrate analyser's 1 s window runs
// to the end of a PCR interval) may hold more than cap / 1504 bit x L
// packets: for each packet sent in the last 1.04 s, the packets from it to the
// candidate at `t` must fit into max(1 s, their span) at the capped rate.
bool MotionScheduler::cap_allows(std::int64_t t) {
  if (cfg_.cap_bps <= 0) return true;
  while (!sent_.empty() && sent_.front() <= t - kCapSpan) sent_.pop_front();
  // For a packet sent s before t, the k packets from it to the candidate must
  // fit into max(1 s, s) at the capped rate. Within the last second the oldest
  // binds (all of them in 1 s); the few sent 1 to 1.04 s ago each in its own s.
  const double per_tick = cfg_.cap_bps / 1504 / kPcrHz;
  if (t < cap_wait_until_) return false;  // nothing sent since: still refused (see below)
  const auto recent = std::lower_bound(sent_.begin(), sent_.end(), t - kPcrHz);
  std::size_t k = static_cast<std::size_t>(sent_.end() - recent) + 1;
  bool ok = static_cast<double>(k) <= per_tick * kPcrHz;
  for (auto it = recent; ok && it != sent_.begin();) {
    --it;
    ++k;
    if (static_cast<double>(k) > per_tick * static_cast<double>(t - *it)) ok = false;
  }
  if (ok) return true;
  // Refused: until another packet is sent, each free slot would ask again.
  // Packet i (sent at s_i, k_i counting it, those after it and the
  // candidate) refuses while k_i > cap x max(1 s, t - s_i) and t < s_i + span:
  // for k_i above a second's worth, until min(s_i + k_i / cap, s_i + span).
  // Until the latest of these (less a margin for rounding) the answer stays no.
  std::int64_t until = INT64_MIN;
  std::size_t ki = sent_.size() + 1;
  for (const std::int64_t si : sent_) {
    if (static_cast<double>(ki) > per_tick * kPcrHz + 1)
      until = std::max(
          until, std::min(si + static_cast<std::int64_t>(static_cast<double>(ki) / per_tick), si + kCapSpan));
    --ki;
  }
  cap_wait_until_ = until == INT64_MIN ? INT64_MIN : until - 2;
  return false;
}

bool MotionScheduler::cap_allows_by_end(std::int64_t t, std::size_t n) const {
  if (cfg_.cap_bps <= 0) return true;
  const auto from = std::upper_bound(sent_.begin(), sent_.end(), t - kCapSpan);
  const auto k = static_cast<double>(sent_.end() - from) + static_cast<double>(n);
  return k <= cfg_.cap_bps / 1504;
}

// The inline offer() and check_deadline() answer from quiet_ what these would
// answer, as long as nothing they look at changed: the current unit (and its
// next packet), the end of the input, the first PMT, the skipping of a late
// start (only before the first packet is sent).
void MotionScheduler::note_quiet() {
  quiet_.valid = false;
  if (!current_ || stats_.motion_packets == 0 || !pmt_out_at_) return;
  Current& c = *current_;
  if (c.due_for != c.next) {
    c.due_next = due(c.next);
    c.due_for = c.next;
  }
  quiet_.early = c.pts + c.unit.pes_pts_delta_90k * kPcrPerPts - kMaxLead + cfg_.early_guard;
  quiet_.due = c.due_next;
  quiet_.past_end = end_ && due(group_.packets - 1 - c.group_first) > *end_ - cfg_.late_guard;
  quiet_.deadline = c.late ? INT64_MAX : c.pts - cfg_.late_guard;
  // cap_allows() says no before cap_wait_until_ while nothing is sent: so
  // does offer(), up to where the cap gives way.
  quiet_.capped = cfg_.cap_bps > 0 && cap_wait_until_ != INT64_MIN
                      ? std::min(cap_wait_until_, cap_gives_way(c))
                      : INT64_MIN;
  quiet_.valid = true;
}

Result<const Packet*> MotionScheduler::offer_slow(std::int64_t t, std::int64_t offset) {
  quiet_.valid = false;
  SIGNTS_ASSIGN_OR_RETURN(const bool have, load());
  if (!have) return static_cast<const Packet*>(nullptr);
  Current& c = *current_;
  // Too early: 1 s before the PTS the PES carries (a split PES: of its first
  // starting unit, pes_pts_delta_90k after the deadline c.pts).
  if (t <= c.pts + c.unit.pes_pts_delta_90k * kPcrPerPts - kMaxLead + cfg_.early_guard) {
    note_quiet();
    return static_cast<const Packet*>(nullptr);
  }
  // Not yet due: wait, unless room is scarce or the group could not finish on
  // its pacing before the end of the input (then it goes as early as allowed).
  if (c.due_for != c.next) {  // asked at every free slot: the division once per packet
    c.due_next = due(c.next);
    c.due_for = c.next;
  }
  const bool past_end = end_ && due(group_.packets - 1 - c.group_first) > *end_ - cfg_.late_guard;
  if (t < c.due_next && c.due_next >= send_before_ && room_is_plenty() && !past_end) {
    note_quiet();
    return static_cast<const Packet*>(nullptr);
  }
  // The end of the input is known (its last second is in the window, and so
  // are all the free slots left): a PES that could not be finished there is
  // not begun, so that the output ends with whole PES (units_left counts it).
  // The announced peak (the cap) must let it through before the end, too,
  // where the cap would give way only after it: an input cut short left a
  // PES begun 16 packets before its end, held by the cap with free slots passing.
  if (const std::size_t packets = pes_packet_count(c.unit.payload.size());
      end_ && c.next == 0 && !cfg_.insert &&
      (free_ahead_ + 1 < packets || (cap_gives_way(c) >= *end_ && !cap_allows_by_end(t, packets)))) {
    note_quiet();
    return static_cast<const Packet*>(nullptr);
  }
  const bool urgent = t >= c.pts - kMaxLead / 2;
  if (!urgent && !tb_allows(t)) {
    note_quiet();
    return static_cast<const Packet*>(nullptr);
  }
  // The cap gives way kCapGivesWay before the deadline of replace mode (1 ms
  // before PTS), in insert mode too: its late guard of 100 ms would otherwise
  // leave a late packet (a sparse PCR interval has few slots) uncapped from
  // PTS - 250 ms on, the time it is due, and the catch-up would bunch.
  if (t < cap_gives_way(c) && !cap_allows(t)) {
    note_quiet();
    return static_cast<const Packet*>(nullptr);
  }
  sent_.push_back(t);
  cap_wait_until_ = INT64_MIN;
  if (c.packets.empty()) {  // packetise on first use, on the PTS base of this segment
    const Pts90k wire{wrap_mod(c.pts + c.unit.pes_pts_delta_90k * kPcrPerPts - offset, kPcrWrap) /
                      kPcrPerPts};
    SIGNTS_RETURN_IF_ERROR(packetizer_.packetize(c.unit.payload, wire, c.packets, c.unit.aligned));
    c.first_arrival = t;
    if (!stats_.first_pts) stats_.first_pts = wire;
    stats_.last_pts = wire;
  }
  tb_fill_ = std::max(0.0, tb_fill_ - static_cast<double>(t - tb_time_) * kTbLeakBytesPerTick) + kPacketSize;
  tb_time_ = t;
  const Packet* p = &c.packets[c.next++];
  ++stats_.motion_packets;
  if (c.next == c.packets.size()) {
    const double margin = static_cast<double>(c.pts - t) / kPcrHz;
    const double lead = static_cast<double>(c.pts - c.first_arrival) / kPcrHz;
    if (stats_.pes_count == 0 || margin < stats_.min_margin_s) stats_.min_margin_s = margin;
    stats_.max_lead_s = std::max(stats_.max_lead_s, lead);
    ++stats_.pes_count;
    drop_stretch_since_.reset();  // room came back
    ++unit_index_;
    finished_ = std::move(c.packets);  // keep the packet alive until the caller has written it
    current_.reset();
    return &finished_[finished_.size() - 1];
  }
  return p;
}

std::string MotionScheduler::room_message(std::int64_t t) {
  // We are failing anyway: look one second of units ahead for the figure.
  std::size_t need = 0;
  const std::int64_t until = current_->pts + kMaxLead;
  for (const MotionUnit& u : group_units_) need += pes_packet_count(u.payload.size());
  std::optional<MotionUnit> u = std::move(peek_);
  peek_.reset();
  while (u && cfg_.start_ticks + u->pts_offset_90k * kPcrPerPts < until) {
    need += pes_packet_count(u->payload.size());
    auto next = pull();
    u = next ? std::move(*next) : std::nullopt;
  }
  for (const auto& [pts, n] : recent_units_)
    if (pts >= current_->pts) need += n;
  const double needed = static_cast<double>(need) * 1504;
  const double available = static_cast<double>(free_slots_.size()) * 1504;
  char at[64];
  std::snprintf(at, sizeof at, "%.3f s", seconds(t));
  if (cfg_.insert)
    return std::string("cannot insert the motion in time at ") + at + ": needs about " + kbps(needed) +
           " within the 1 s window of each unit, more than the transport buffer model lets through";
  if (needed <= available)  // enough nulls in the second, but not before the unit's deadline
    return std::string("not enough null packets to carry the motion in time at ") + at + ": it needs about " +
           kbps(needed) + "; the null packets of the second before gave " + kbps(available) +
           ", but too few came since to carry the unit due now in time (they come in bursts, or stopped; try "
           "--insert, which adds packets: the TS rate rises, a constant-rate multiplex is no longer "
           "constant)";
  return std::string("not enough null packets to carry the motion in time at ") + at + ": needs about " +
         kbps(needed) + ", null packets give " + kbps(available) +
         " (try --insert, which adds packets: the TS rate rises; or a lower rate)";
}

Result<void> MotionScheduler::check_deadline_slow(std::int64_t t, std::uint64_t index, bool pmt_out) {
  quiet_.valid = false;
  SIGNTS_ASSIGN_OR_RETURN(bool have, load());  // a unit is due even if no free slot asked for it
  if (pmt_out && !pmt_out_at_) pmt_out_at_ = t;
  // Nothing sent yet: skip the groups whose pacing would have to start before
  // the first new PMT is out, up to a random access unit (a receiver decodes
  // from a stream header on).
  for (;;) {
    while (have && cfg_.skip_late_start && stats_.motion_packets == 0 && current_->next == 0 &&
           (!group_.random_access || (!pmt_out && t >= due(0)) || (pmt_out_at_ && due(0) < *pmt_out_at_))) {
      SIGNTS_RETURN_IF_ERROR(skip_group());
      SIGNTS_ASSIGN_OR_RETURN(have, load());
    }
    if (!have) return {};
    if (t <= current_->pts - cfg_.late_guard || current_->late) {
      note_quiet();
      return {};
    }
    // Nothing sent yet, and not one free slot in the last second: the input
    // opens without null packets (a file cut where a video burst begins, an
    // early --start). The group is skipped as a late start would be, up to the
    // next random access unit, for at most kRoomSkip after the first one;
    // an input that gives some room but too little fails as before.
    if (cfg_.live || !cfg_.skip_late_start || !pmt_out || stats_.motion_packets != 0 || current_->next != 0 ||
        !free_slots_.empty())
      break;
    if (!room_skip_since_) room_skip_since_ = t;
    if (t > *room_skip_since_ + kRoomSkip) break;
    SIGNTS_RETURN_IF_ERROR(skip_group(true));
    SIGNTS_ASSIGN_OR_RETURN(have, load());
  }
  // Live: the multiplex goes on. A unit no free slot came in time for is
  // dropped (the receiver holds the last pose); one begun finishes late. A
  // file mux (not --strict) does the same over a stretch short of null
  // packets (an FFmpeg -muxrate file: 2.3 s without one), while the stretch
  // lasts at most kDropStretch, the room comes back before the input ends,
  // and a fifth of the units at most are dropped: else the input cannot carry
  // the motion, and the mux fails with what it says at the stretch's start.
  if ((cfg_.live || cfg_.drop_late) && pmt_out) {
    while (have && t > current_->pts - cfg_.late_guard) {
      if (current_->next > 0) {
        current_->late = true;
        break;
      }
      if (!cfg_.live) {
        if (!drop_stretch_since_) {
          drop_stretch_since_ = t;
          drop_stretch_message_ = room_message(t);
          drop_stretch_index_ = index;
        }
        if (t - *drop_stretch_since_ > kDropStretch ||
            stats_.units_late >= 25 + (stats_.pes_count + stats_.units_late) / 5)
          return Error(ErrorCode::NoRoom, drop_stretch_message_,
                       core::Location::at_packet(drop_stretch_index_, core::Location::kUnset));
      }
      forget_current();
      ++stats_.units_late;
      ++unit_index_;
      SIGNTS_ASSIGN_OR_RETURN(have, load());
    }
    if (have) note_quiet();
    return {};
  }
  const auto where = core::Location::at_packet(index, core::Location::kUnset);
  if (!pmt_out)
    return Error(ErrorCode::Timing,
                 "motion unit " + std::to_string(unit_index_) +
                     " is due before the first PMT of the programme can carry the new stream;"
                     " give a later --start",
                 where);
  return Error(ErrorCode::NoRoom, room_message(t), where);
}

std::vector<Packet> MotionScheduler::take_unfinished() {
  std::vector<Packet> rest;
  if (!current_ || current_->next == 0 || !(cfg_.insert || cfg_.live)) return rest;  // none begun
  Current& c = *current_;
  rest.assign(c.packets.begin() + static_cast<std::ptrdiff_t>(c.next), c.packets.end());
  stats_.motion_packets += rest.size();
  ++stats_.pes_count;
  ++unit_index_;
  current_.reset();
  return rest;
}

Result<void> MotionScheduler::finish(std::int64_t t_end, bool truncate) {
  quiet_.valid = false;
  // Dropping until the input's end: the null packets stopped, no stretch.
  if (drop_stretch_since_)
    return Error(ErrorCode::NoRoom, drop_stretch_message_,
                 core::Location::at_packet(drop_stretch_index_, core::Location::kUnset));
  SIGNTS_ASSIGN_OR_RETURN(const bool left, load());
  if (!left) {
    if (!cfg_.live && stats_.pes_count == 0 && stats_.units_skipped_no_room > 0)
      return Error(ErrorCode::NoRoom,
                   "not enough null packets to carry the motion: null packets give 0.0 kbit/s in the second "
                   "before each stream header was due, from " +
                       std::to_string(seconds(*room_skip_since_)).substr(0, 6) + " s to the input's end at " +
                       std::to_string(seconds(t_end)).substr(0, 6) + " s (try --insert)");
    if (!cfg_.live && stats_.pes_count == 0 && stats_.units_skipped > 0)
      return Error(ErrorCode::Timing, "no motion unit can be delivered in time: the input ends (at " +
                                          std::to_string(seconds(t_end)).substr(0, 6) +
                                          " s) before the first PMT that could announce the stream");
    return {};
  }
  if (truncate) {
    for (;;) {
      ++stats_.units_left;
      current_.reset();
      SIGNTS_ASSIGN_OR_RETURN(const bool more, load());
      if (!more) return {};
    }
  }
  char b[160];
  std::snprintf(b, sizeof b,
                "the input ends %.3f s after frame 0 before motion unit %llu (due %.3f s after frame 0) was "
                "delivered",
                seconds(t_end), static_cast<unsigned long long>(unit_index_), seconds(current_->pts));
  return Error(ErrorCode::NoRoom, std::string(b) + "; the motion is longer than the TS");
}

}  // namespace signts::ts::detail
