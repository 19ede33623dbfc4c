// SPDX-License-Identifier: MIT
// Live mode: units timed at arrival, v4 packing, nothing held (see mux_engine.hpp).
#include "mux_engine.hpp"

namespace signts::ts::detail {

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

// Frames one PES may hold: the k-th access unit is presented k frames after
// the first, at most pack_ticks_ later (4 at 25 fps and 120 ms).
std::size_t MuxEngine::pack_max_frames() const {
  return static_cast<std::size_t>(pack_ticks_ / std::max<std::int64_t>(frame_ticks_, 1)) + 1;
}

// Queues one PES made of the first units of the window, as many as
// live_pack_take() says (the prefix that wastes the fewest bytes of TS payload
// per frame). Called when the window is full or its first unit is due, so no
// unit waits longer than when the PES was cut by time alone; with the whole
// window known this comes within 1 kbit/s of the file path's fewest-packet
// packing on every real clip (docs/format/ts-carriage.md §1.1, where to cut live).
void MuxEngine::cut_pack() {
  if (pend_.empty()) return;
  pack_items_.clear();
  for (const PackUnit& p : pend_) pack_items_.push_back({p.payload.size(), p.header});
  const std::size_t best = live_pack_take(pack_items_, pack_max_frames());
  const std::int64_t pts = pend_.front().pts;
  const std::int64_t pes_pts =
      pack_next_pts_ > pts && pack_next_pts_ - pts <= kMaxPackSlip ? pack_next_pts_ : pts;
  MotionUnit u{std::move(pend_.front().payload), (pes_pts - start_ticks_) / kPcrPerPts,
               pend_.front().random_access};
  std::size_t pes_frames = 0;
  for (std::size_t k = 0; k < best; ++k) {
    if (k > 0) u.payload.insert(u.payload.end(), pend_[k].payload.begin(), pend_[k].payload.end());
    pes_frames += !pend_[k].header;
    pend_bytes_ -= pend_[k].payload.size();
  }
  pend_frames_ -= pes_frames;
  pend_.erase(pend_.begin(), pend_.begin() + static_cast<std::ptrdiff_t>(best));
  stats_.live_packs += best > 1;
  pack_next_pts_ = pes_pts + static_cast<std::int64_t>(pes_frames) * frame_ticks_;
  live_q_.push_back(std::move(u));
}

void MuxEngine::flush_pack() {
  while (!pend_.empty()) cut_pack();
}

// One unit for the scheduler. v4 (pack_ticks_ > 0): consecutive units share
// a PES with the PTS of its first (ts-carriage.md §1.1): a stream header
// starts a new PES (a receiver can join there); a PES holds the access units
// due at most pack_ticks_ after its first (k-th access unit: k frames later),
// cut by cut_pack() when the window is full or its first unit is due.
// A PES never starts before the frames of the one before end (units that
// arrived in a burst keep the frame rate instead of sharing a PTS).
void MuxEngine::carry_live(std::vector<std::uint8_t> payload, std::int64_t now, std::int64_t pts,
                           bool random_access, bool is_header) {
  if (pack_ticks_ <= 0) {
    flush_pack();
    queue_live(std::move(payload), pts, random_access);
    return;
  }
  if (is_header) flush_pack();
  pend_bytes_ += payload.size();
  pend_frames_ += !is_header;
  pend_.push_back(PackUnit{std::move(payload), pts, now + pack_ticks_, random_access, is_header});
  while (pend_frames_ >= pack_max_frames() || pend_bytes_ > kMaxPackedPayload) cut_pack();  // full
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
  while (!pend_.empty() && now >= pend_.front().due) cut_pack();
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

}  // namespace signts::ts::detail

namespace signts::ts {

using core::Error;
using core::ErrorCode;
using core::Result;
using detail::MuxEngine;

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

}  // namespace signts::ts
