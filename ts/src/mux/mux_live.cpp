// SPDX-License-Identifier: MIT
// Live mode: units timed at arrival, v4 packing, nothing held (see mux_engine.hpp).
#include "mux_engine.hpp"

namespace signts::ts::detail {

// Queues one PES for the scheduler at `pts`, never before a unit already
// queued (the scheduler refuses a unit that goes back in time): a PES that
// went back to its arrival stamp after running ahead on the frame rate
// (follow_pts) goes no earlier than the last one queued. A split payload
// (`carried`: the PTS of its first starting unit) has `pts` as its deadline.
// Returns the PTS the PES carries.
std::int64_t MuxEngine::queue_live(std::vector<std::uint8_t> payload, std::int64_t pts, bool random_access,
                                   std::optional<std::int64_t> carried) {
  pts = std::max(pts, live_floor_);
  live_floor_ = pts;
  MotionUnit m{std::move(payload), (pts - start_ticks_) / kPcrPerPts, random_access};
  if (!carried) {
    live_q_.push_back(std::move(m));
    return pts;
  }
  const std::int64_t at = std::max(*carried, pts);
  m.aligned = false;
  m.pes_pts_delta_90k = (at - start_ticks_) / kPcrPerPts - m.pts_offset_90k;
  live_q_.push_back(std::move(m));
  return at;
}

// Where a PES whose first unit arrived at `stamp` starts: where the frames of
// the last PES end, unless that is more than kMaxPackSlip after the stamp.
std::int64_t MuxEngine::follow_pts(std::int64_t stamp) const {
  return pack_next_pts_ > stamp && pack_next_pts_ - stamp <= kMaxPackSlip ? pack_next_pts_ : stamp;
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
  pack_.set_max_frames(live_pack_max_frames(ms, num, den));
  stats_.live_pack_ms = ms;
}

// Queues one PES made of the first units of the window, as many as
// live_pack_take() says (the prefix that wastes the fewest bytes of TS payload
// per frame). Called when the window is full or its first unit is due, so no
// unit waits longer than when the PES was cut by time alone; with the whole
// window known this comes within 1 kbit/s of the file path's fewest-packet
// packing on every real clip (docs/format/ts-carriage.md §1.1, where to cut live).
void MuxEngine::cut_pack() {
  if (pack_.empty()) return;
  LivePackWindow::Pes p = pack_.cut();
  stats_.live_packs += p.units > 1;
  const std::int64_t pes_pts = queue_live(std::move(p.payload), follow_pts(p.time), p.random_access);
  pack_next_pts_ = pes_pts + static_cast<std::int64_t>(p.frames) * frame_ticks_;
}

// Split payloads (ts-carriage.md §1.2): the bytes waiting, as many as fill
// whole TS packets, or all of them when they fill none (called when the first
// unit with a byte waiting is due, before a unit due more than pack_ticks_
// after it, when a PES would grow too large, and at the end: the cuts of
// pack_units_split as the units arrive). The PES carries the PTS of its first
// starting unit (it starts where the frames of the last PES end, as above);
// its deadline is the PTS the receiver gives its first byte's unit.
void MuxEngine::cut_split() {
  if (split_.empty()) return;
  LiveSplitWindow::Pes p = split_.cut();
  stats_.live_packs += p.frames + p.continues > 1;
  const std::int64_t start = p.starts ? follow_pts(p.start_time) : cont_pts_;
  const std::int64_t carried =
      queue_live(std::move(p.payload), p.continues ? cont_pts_ : start, p.random_access, start);
  if (p.starts) pack_next_pts_ = carried + static_cast<std::int64_t>(p.frames) * frame_ticks_;
  if (p.unfinished_after) cont_pts_ = carried + static_cast<std::int64_t>(*p.unfinished_after) * frame_ticks_;
}

void MuxEngine::flush_pack() {
  while (!pack_.empty()) cut_pack();
  while (!split_.empty()) cut_split();
}

// One unit for the scheduler. v4 (pack_ticks_ > 0): consecutive units share
// a PES with the PTS of its first (ts-carriage.md §1.1): a stream header
// starts a new PES (a receiver can join there); a PES holds the access units
// due at most pack_ticks_ after its first (k-th access unit: k frames later),
// cut by cut_pack() when the window is full or its first unit is due.
// A PES never starts before the frames of the one before end (units that
// arrived in a burst keep the frame rate instead of sharing a PTS).
void MuxEngine::carry_live(std::vector<std::uint8_t> payload, std::int64_t pts, bool random_access,
                           bool is_header) {
  if (pack_ticks_ <= 0) {
    flush_pack();
    queue_live(std::move(payload), pts, random_access);
    return;
  }
  if (splits()) {  // a header may start anywhere in a split PES
    while (!split_.empty() && pts > split_.front_time() + pack_ticks_) cut_split();
    split_.push({std::move(payload), pts, is_header});
    while (split_.bytes() >= kMaxSplitStreamBytes) cut_split();
    return;
  }
  if (is_header) flush_pack();
  pack_.push({std::move(payload), pts, is_header, random_access});
  while (pack_.full()) cut_pack();
}

// Takes what arrived from the live source and stamps it with `now` (the
// programme time of the packet going out) + the delay; repeats the header.
void MuxEngine::poll_live(std::int64_t now) {
  if (last_poll_ != INT64_MIN && now - last_poll_ < kLivePollTicks) return;
  last_poll_ = now;
  const bool ready = pmt_->first_out();
  const auto delay = static_cast<std::int64_t>(live_cfg_.delay_s * kPcrHz);
  const std::int64_t pts = now + delay;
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
      carry_live(*live_header_, pts, true, true);
      last_header_at_ = pts;
      ++stats_.header_repeats;
    }
    carry_live(std::move(u->payload), pts, u->random_access || u->is_header, u->is_header);
  }
  // Due: pack_ticks_ after its first unit arrived (its stamp less the delay).
  while (!pack_.empty() && now >= pack_.front_time() - delay + pack_ticks_) cut_pack();
  while (!split_.empty() && now >= split_.front_time() - delay + pack_ticks_) cut_split();
  if (live_->ended()) {
    flush_pack();
    sched_->source_ended();
    return;
  }
  if (ready && header_due()) {  // quiet source: keep the header going, in a PES of its own
    flush_pack();
    queue_live(*live_header_, pack_ticks_ > 0 ? follow_pts(pts) : pts, true);
    last_header_at_ = pts;
    ++stats_.header_repeats;
  }
}

}  // namespace signts::ts::detail

namespace signts::ts {

using core::Error;
using core::ErrorCode;
using core::Result;
using detail::MuxEngine;

Result<void> LiveConfig::validate() const {
  if (!(delay_s >= 0.35 && delay_s <= 0.99))
    return Error(ErrorCode::InvalidConfig, "the live delay must be between 350 and 990 ms (0.35 to 0.99 s)");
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

}  // namespace signts::ts
