// SPDX-License-Identifier: MIT
#include "motion_scheduler.hpp"

#include <algorithm>
#include <cstdio>

namespace signts::ts::detail {

using core::Error;
using core::ErrorCode;
using core::Result;

namespace {
constexpr std::int64_t kMaxLead = kPcrHz;  // 1 s: §2.4.2.6 end-to-end delay for non-14496 data
constexpr double kTbSize = 512;            // TB_n bytes
constexpr double kTbLeakBytesPerTick = 2e6 / 8 / kPcrHz;  // our leak rate Rx: 2 Mbit/s

std::string kbps(double bps) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f kbit/s", bps / 1000);
  return b;
}
}  // namespace

MotionScheduler::MotionScheduler(UnitSource source, SchedulerConfig cfg)
    : source_(std::move(source)), cfg_(cfg), packetizer_(cfg.pid) {}

Result<bool> MotionScheduler::load() {
  if (current_) return true;
  if (exhausted_) return false;
  std::optional<MotionUnit> u = source_();
  if (!u) {
    exhausted_ = true;
    return false;
  }
  if (u->pts_offset_90k < last_offset_90k_)
    return Error(ErrorCode::Timing,
                 "motion unit " + std::to_string(unit_index_) + " goes back in time (PTS order)");
  if (u->payload.size() > kMaxPesPayloadWithPts)
    return Error(ErrorCode::InvalidArgument, "motion unit " + std::to_string(unit_index_) + " of " +
                                                 std::to_string(u->payload.size()) +
                                                 " bytes exceeds one PES");
  last_offset_90k_ = u->pts_offset_90k;
  Current c;
  c.pts = cfg_.start_ticks + u->pts_offset_90k * kPcrPerPts;
  c.unit = std::move(*u);
  current_ = std::move(c);
  recent_units_.emplace_back(current_->pts, pes_packet_count(current_->unit.payload.size()));
  while (recent_units_.front().first < current_->pts - kMaxLead) recent_units_.pop_front();
  return true;
}

bool MotionScheduler::done() { return !current_ && exhausted_; }

bool MotionScheduler::tb_allows(std::int64_t t) const {
  const double drained = std::max(0.0, tb_fill_ - static_cast<double>(t - tb_time_) * kTbLeakBytesPerTick);
  return drained + kPacketSize <= kTbSize;
}

bool MotionScheduler::room_is_plenty() const {
  std::size_t need = 0;
  for (const auto& [pts, n] : recent_units_) need += n;
  return free_slots_.size() >= 2 * need;
}

void MotionScheduler::note_free_slot(std::int64_t t) {
  free_slots_.push_back(t);
  while (free_slots_.front() <= t - kMaxLead) free_slots_.pop_front();
}

Result<const Packet*> MotionScheduler::offer(std::int64_t t, std::int64_t offset) {
  SIGNTS_ASSIGN_OR_RETURN(const bool have, load());
  if (!have) return static_cast<const Packet*>(nullptr);
  Current& c = *current_;
  if (t <= c.pts - kMaxLead + cfg_.early_guard) return static_cast<const Packet*>(nullptr);  // too early
  if (c.packets.empty() && t < c.pts - cfg_.target_lead && room_is_plenty())
    return static_cast<const Packet*>(nullptr);  // not yet wanted
  const bool urgent = t >= c.pts - kMaxLead / 2;
  if (!urgent && !tb_allows(t)) return static_cast<const Packet*>(nullptr);
  if (c.packets.empty()) {  // packetise on first use, on the PTS base of this segment
    const Pts90k wire{wrap_mod(c.pts - offset, kPcrWrap) / kPcrPerPts};
    SIGNTS_RETURN_IF_ERROR(packetizer_.packetize(c.unit.payload, wire, c.packets));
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
  std::int64_t last = current_->pts;
  while (!exhausted_ && last < until) {
    std::optional<MotionUnit> u = source_();
    if (!u) break;
    last = cfg_.start_ticks + u->pts_offset_90k * kPcrPerPts;
    if (last < until) need += pes_packet_count(u->payload.size());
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
  return std::string("not enough null packets to carry the motion in time at ") + at + ": needs about " +
         kbps(needed) + ", null packets give " + kbps(available) + " (try --insert or a lower rate)";
}

Result<void> MotionScheduler::check_deadline(std::int64_t t, std::uint64_t index, bool pmt_out) {
  SIGNTS_ASSIGN_OR_RETURN(const bool have, load());  // a unit is due even if no free slot asked for it
  if (!have || t <= current_->pts - cfg_.late_guard) return {};
  const auto where = core::Location::at_packet(index, core::Location::kUnset);
  if (!pmt_out)
    return Error(ErrorCode::Timing,
                 "motion unit " + std::to_string(unit_index_) +
                     " is due before the first PMT of the programme can carry the new stream;"
                     " give a later --start",
                 where);
  return Error(ErrorCode::NoRoom, room_message(t), where);
}

Result<void> MotionScheduler::finish(std::int64_t t_end, bool truncate) {
  SIGNTS_ASSIGN_OR_RETURN(const bool left, load());
  if (!left) return {};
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
                "the input ends (at %.3f s) before motion unit %llu (PTS at %.3f s) was delivered",
                seconds(t_end), static_cast<unsigned long long>(unit_index_), seconds(current_->pts));
  return Error(ErrorCode::NoRoom, std::string(b) + "; the motion is longer than the TS");
}

}  // namespace signts::ts::detail
