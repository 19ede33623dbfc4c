// SPDX-License-Identifier: MIT
#pragma once
// The presentation time of each motion unit a TS demuxer yields, for demux and
// render alike (docs/tools/demux.md, "pts_outliers and pts_jumps"):
//
// - A unit whose PES carries a PTS takes it, and anchors the timeline there.
// - A unit without one (an FFmpeg remux drops them, or one a split PES left
//   unfinished) is timed from the last anchor and the stream's own frame
//   counter at the stream's frame rate (0 before any PTS).
// - A PTS more than 10 s from where the frames before put it is held, with the
//   units after it, until the next PES with a PTS says which is right: one that
//   follows the old timeline makes it corrupt (one flipped bit of the 33, which
//   no CRC protects, moved a frame 49 minutes), and it is rebuilt from that
//   timeline; one that follows the new PTS makes it a real jump (recordings
//   joined, a long gap), taken. A jump no later PES confirms is taken as corrupt.
//
// Memory: at most 64 units are held, then the jump is taken.
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "signts/codec/codec.hpp"
#include "signts/codec/stream_decoder.hpp"
#include "signts/core/result.hpp"
#include "signts/ts/demux.hpp"

namespace signts::tools {

class UnitTimer {
 public:
  /// `decoder` is the one the units go to (whether it drops held units,
  /// StreamDecoder::drop_held, decides how the frames are counted).
  explicit UnitTimer(const codec::StreamDecoder& decoder) : decoder_(decoder) {}

  static constexpr std::int64_t kPtsJump = 10 * 90000;

  /// Gives `u` (or, once judged, the units held before it, then `u`) to
  /// `process(unit, pts)`, in order.
  template <typename Process>
  core::Result<void> take(ts::DemuxedUnit&& u, Process&& process) {
    if (!pending_.empty()) {
      if (!u.has_pts && pending_.size() < 64) {  // judged by the next PTS
        pending_.push_back(std::move(u));
        return {};
      }
      std::size_t ahead = 0;
      for (const auto& x : pending_) ahead += frames_in(x.payload);
      if (auto r = resolve(!u.has_pts || far(off_timeline(u, ahead)), process); !r) return r;
    }
    if (u.has_pts && anchored_ && decoder_.header() != nullptr && far(off_timeline(u, 0))) {
      pending_.push_back(std::move(u));
      return {};
    }
    const std::int64_t pts = time_of(u);
    return process(std::move(u), pts);
  }
  /// At the input's end: the units still held, their jump taken as corrupt.
  template <typename Process>
  core::Result<void> finish(Process&& process) {
    return pending_.empty() ? core::Result<void>{} : resolve(false, process);
  }

  /// One line each for the PES without PTS, the corrupt PTS and the jumps (without "IN: ").
  std::vector<std::string> warnings() const {
    std::vector<std::string> w;
    if (const codec::StreamHeader* h = decoder_.header(); pts_rebuilt > 0 && h != nullptr)
      w.push_back(
          std::to_string(pts_rebuilt) +
          " PES had no PTS (a remux dropped them): frame times rebuilt from the stream's frame rate (" +
          std::to_string(h->rate.num) + "/" + std::to_string(h->rate.den) + " fps) and frame counter" +
          (from_programme_clock()
               ? ", from the programme clock at the first PES's arrival (within about a second of "
                 "the video: a PES arrives before its time)"
               : ""));
    if (losses_untimed > 0)
      w.push_back(
          std::to_string(losses_untimed) + " loss" + (losses_untimed > 1 ? "es" : "") +
          " in the motion PID before a PES without PTS, the first before packet " +
          std::to_string(*first_untimed_loss_packet) +
          ": the frames lost there cannot be counted, so the frame times rebuilt after it are early by "
          "as many frames, until a PES with a PTS");
    if (pts_outliers > 0)
      w.push_back(
          std::to_string(pts_outliers) +
          " PES had a PTS that the PES around them contradict (more than 10 s off: a corrupt PTS), the "
          "first in the PES from packet " +
          std::to_string(*first_outlier_packet) + ": their frames are timed from the PES before");
    if (pts_jumps > 0)
      w.push_back("the motion's PTS jump by more than 10 s at " + std::to_string(pts_jumps) +
                  " PES (recordings joined, or a long gap), the first from packet " +
                  std::to_string(*first_jump_packet) + ", and the PES after confirm it: frame times follow");
    return w;
  }

  std::uint64_t pts_rebuilt = 0;   ///< units whose PES had no PTS
  std::uint64_t pts_outliers = 0;  ///< PTS rebuilt as corrupt
  std::optional<std::uint64_t> first_outlier_packet;
  std::uint64_t pts_jumps = 0;  ///< jumps confirmed by the PES after them
  std::optional<std::uint64_t> first_jump_packet;
  /// Losses before a PES without PTS: the frames lost there are not counted,
  /// so the times rebuilt after them are early by as many frames.
  std::uint64_t losses_untimed = 0;
  std::optional<std::uint64_t> first_untimed_loss_packet;
  /// The rebuilt times start at the programme clock (no PES had a PTS before).
  bool from_programme_clock() const { return clock_anchored_ && !anchored_; }

 private:
  // The stream's own frame counter: frames of the access units seen so far.
  std::size_t frames_seen() const {
    const codec::StreamDecoderStats& d = decoder_.stats();
    const std::size_t per_au = decoder_.header() ? decoder_.header()->frames_per_au : 1;
    return d.frames +
           (d.damaged_units + d.skipped_before_header + (decoder_.drops_held() ? d.held_units : 0)) * per_au;
  }
  double ticks_per_frame() const {
    const codec::StreamHeader* h = decoder_.header();
    return h == nullptr ? 0.0 : 90000.0 * h->rate.den / h->rate.num;
  }
  std::int64_t time_of(const ts::DemuxedUnit& u) {
    if (u.has_pts) {
      anchored_ = true;
      anchor_pts_ = u.pts.ticks;
      anchor_frames_ = frames_seen();
      return u.pts.ticks;
    }
    if (!u.continued) ++pts_rebuilt;
    if (u.after_loss && !u.continued && losses_untimed++ == 0)
      first_untimed_loss_packet = u.first_packet_index;
    // No PTS yet: the first time comes from the programme clock at the PES's
    // arrival (a PES arrives at most about a second before its PTS), so that
    // the motion stays near the video instead of starting at 0.
    if (!anchored_ && !clock_anchored_ && u.arrival_90k && !u.continued) {
      clock_anchored_ = true;
      anchor_pts_ = *u.arrival_90k;
      anchor_frames_ = frames_seen();
      return anchor_pts_;
    }
    const double since = static_cast<double>(frames_seen() - anchor_frames_);
    return anchor_pts_ + std::llround(since * ticks_per_frame());
  }
  // Frames of the access units in `payload` (0 before a header).
  std::size_t frames_in(const std::vector<std::uint8_t>& payload) const {
    const codec::StreamHeader* h = decoder_.header();
    auto units = codec::split_units(payload);
    if (h == nullptr || !units) return 0;
    std::size_t n = 0;
    for (const codec::Unit& x : *units)
      if (x.type != codec::UnitType::StreamHeader) n += codec::frames_in_access_unit(*h, x.payload);
    return n;
  }
  // How far u's PTS is from where the old timeline puts it, `ahead` frames on.
  std::int64_t off_timeline(const ts::DemuxedUnit& u, std::size_t ahead) const {
    const double since = static_cast<double>(frames_seen() + ahead - anchor_frames_);
    return u.pts.ticks - (anchor_pts_ + std::llround(since * ticks_per_frame()));
  }
  static bool far(std::int64_t d) { return d > kPtsJump || d < -kPtsJump; }
  // The held units, their first one's PTS taken as a jump or rebuilt.
  template <typename Process>
  core::Result<void> resolve(bool jump, Process& process) {
    auto held = std::move(pending_);
    pending_.clear();
    if (jump) {
      if (pts_jumps++ == 0) first_jump_packet = held.front().first_packet_index;
    } else {
      if (pts_outliers++ == 0) first_outlier_packet = held.front().first_packet_index;
      held.front().pts.ticks -= off_timeline(held.front(), 0);
    }
    for (auto& x : held) {
      const std::int64_t pts = time_of(x);
      if (auto r = process(std::move(x), pts); !r) return r;
    }
    return {};
  }

  const codec::StreamDecoder& decoder_;
  bool anchored_ = false;          // a PTS has been taken
  bool clock_anchored_ = false;    // the rebuilt times start at the programme clock
  std::int64_t anchor_pts_ = 0;    // the last PTS carried ...
  std::size_t anchor_frames_ = 0;  // ... and the frame counter there
  std::vector<ts::DemuxedUnit> pending_;
};

}  // namespace signts::tools
