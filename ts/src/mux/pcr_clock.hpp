// SPDX-License-Identifier: MIT
#pragma once
// Programme clock rebuilt from the PCRs of one PID, as a continuous timeline
// in 27 MHz ticks: between two PCRs a packet's time is interpolated by its
// index. Which PCR continues the timeline and which starts a new base is
// PcrTimeline's rule (signts/ts/pcr_timeline.hpp, the bitrate analyser's
// too, isolated outliers rejected); a new base is stitched on at the
// previous rate, so time never runs backwards.
#include <cstdint>
#include <deque>
#include <optional>

#include "signts/ts/clock.hpp"
#include "signts/ts/pcr_timeline.hpp"

namespace signts::ts::detail {

struct SlotTime {
  std::int64_t ticks = 0;   ///< continuous 27 MHz time
  std::int64_t offset = 0;  ///< continuous - wire PCR on this segment (for PTS conversion)
};

class PcrClock {
 public:
  explicit PcrClock(PcrTimelineRules rules = {}) : timeline_(rules) {}
  /// A PCR of the reference PID at packet `index`.
  void add(std::uint64_t index, std::int64_t wire, bool discontinuity);
  /// Time of packet `index`: needs an anchor after it, or `final` (end of
  /// input) and two anchors to extrapolate. nullopt when not yet known.
  std::optional<SlotTime> time_of(std::uint64_t index, bool final) const {
    // The emitter times runs of slots between the same two anchors: the
    // interval of the last interior answer is kept (the same arithmetic, so
    // the same result).
    if (memo_.version == version_ && index >= memo_.a_index && index < memo_.b_index)
      return SlotTime{
          memo_.a_ticks + round_half_away(memo_.rate * static_cast<double>(index - memo_.a_index)),
          memo_.offset};
    return time_of_slow(index, final);
  }
  /// The two anchors around packet `index` (a.index <= index < b.index), when both are known.
  struct Interval {
    std::uint64_t a_index = 0, b_index = 0;
    std::int64_t a_ticks = 0, b_ticks = 0;
  };
  std::optional<Interval> interval_of(std::uint64_t index) const;
  /// Drops anchors no longer needed for packets at or after `index`.
  void forget_before(std::uint64_t index);
  std::size_t anchors() const { return anchors_.size(); }
  /// Continuous time of the oldest anchor kept (0 when there is none).
  std::int64_t first_ticks() const { return anchors_.empty() ? 0 : anchors_.front().ticks; }
  /// Continuous time of the newest anchor (0 when there is none).
  std::int64_t last_ticks() const { return anchors_.empty() ? 0 : anchors_.back().ticks; }
  std::uint64_t discontinuities() const { return breaks_; }
  std::uint64_t outliers() const { return timeline_.outliers(); }
  /// Bumped whenever an anchor is added: the packets with a known time may have grown.
  std::uint64_t version() const { return version_; }
  /// Packets with an index below this have a time with final = false.
  std::uint64_t known_end() const { return anchors_.size() >= 2 ? anchors_.back().index : 0; }
  /// The first index in [from, to) whose time (final = false) is above
  /// `ticks`, else `to`; all of [from, to) must have a known time.
  std::uint64_t first_after(std::int64_t ticks, std::uint64_t from, std::uint64_t to) const;
  /// Continuous time for a wire PTS seen near the first anchor (PTS and PCR closer than 2^32 ticks).
  std::int64_t continuous_pts(std::int64_t pts_wire_90k, std::int64_t near_ticks, std::int64_t offset) const;

 private:
  // std::llround, inline: exact for |x| < 2^63 (x minus its truncation is exact).
  static std::int64_t round_half_away(double x) {
    const auto i = static_cast<std::int64_t>(x);
    const double f = x - static_cast<double>(i);
    return i + (f >= 0.5) - (f <= -0.5);
  }
  std::optional<SlotTime> time_of_slow(std::uint64_t index, bool final) const;
  struct Anchor {
    std::uint64_t index;
    std::int64_t ticks;
    std::int64_t offset;
  };
  std::size_t anchor_after(std::uint64_t index) const;  // first anchor with an index above `index`
  double rate_at(std::size_t i) const;  // ticks per packet of the interval starting at anchor i
  void apply(const PcrStep& s);
  PcrTimeline timeline_;
  std::deque<Anchor> anchors_;
  struct Memo {  // time_of's last interval (valid while version_ is unchanged)
    std::uint64_t version = UINT64_MAX;
    std::uint64_t a_index = 0, b_index = 0;
    std::int64_t a_ticks = 0, offset = 0;
    double rate = 0;
  };
  mutable Memo memo_;
  std::uint64_t breaks_ = 0;
  std::uint64_t version_ = 0;
  double last_rate_ = 0;
};

}  // namespace signts::ts::detail
