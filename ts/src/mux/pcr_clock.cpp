// SPDX-License-Identifier: MIT
#include "pcr_clock.hpp"

#include <algorithm>
#include <cmath>

namespace signts::ts::detail {

std::size_t PcrClock::anchor_after(std::uint64_t index) const {
  // Mostly the first or second anchor (the emitter times the window's front),
  // else bisect: the window holds a second or more of PCRs.
  if (anchors_.empty() || anchors_[0].index > index) return 0;
  if (anchors_.size() < 2 || anchors_[1].index > index) return 1;
  const auto it = std::upper_bound(anchors_.begin() + 2, anchors_.end(), index,
                                   [](std::uint64_t i, const Anchor& a) { return i < a.index; });
  return static_cast<std::size_t>(it - anchors_.begin());
}

double PcrClock::rate_at(std::size_t i) const {
  const Anchor& a = anchors_[i];
  const Anchor& b = anchors_[i + 1];
  return static_cast<double>(b.ticks - a.ticks) / static_cast<double>(b.index - a.index);
}

void PcrClock::add(std::uint64_t index, std::int64_t wire, bool discontinuity) {
  ++version_;
  for (const PcrStep& s : timeline_.add(index, wire, discontinuity)) apply(s);
}

void PcrClock::apply(const PcrStep& s) {
  if (s.kind == PcrStep::Kind::First) {
    anchors_.push_back({s.index, s.wire, 0});
    return;
  }
  const Anchor last = anchors_.back();
  if (s.kind == PcrStep::Kind::Break) {  // §2.4.3.5 discontinuity (or a jump): time runs on at the last rate
    ++breaks_;
    if (last_rate_ <= 0) {  // no rate known yet: the old anchor cannot be extended, start over
      anchors_.clear();
      anchors_.push_back({s.index, s.wire, 0});
      return;
    }
    const auto ticks = last.ticks + static_cast<std::int64_t>(
                                        std::llround(last_rate_ * static_cast<double>(s.index - last.index)));
    anchors_.push_back({s.index, ticks, ticks - s.wire});
    return;
  }
  last_rate_ = static_cast<double>(s.delta) / static_cast<double>(s.index - last.index);
  anchors_.push_back({s.index, last.ticks + s.delta, last.offset});
}

std::optional<SlotTime> PcrClock::time_of_slow(std::uint64_t index, bool final) const {
  if (anchors_.empty()) return std::nullopt;
  const std::size_t after = anchor_after(index);
  if (after == 0) {  // before the first PCR: extrapolate backwards
    if (anchors_.size() < 2) return std::nullopt;
    const Anchor& a = anchors_[0];
    const double r = rate_at(0);
    return SlotTime{
        a.ticks - static_cast<std::int64_t>(std::llround(r * static_cast<double>(a.index - index))),
        a.offset};
  }
  const Anchor& a = anchors_[after - 1];
  if (after == anchors_.size()) {  // after the last PCR
    if (!final || last_rate_ <= 0) return std::nullopt;
    return SlotTime{
        a.ticks + static_cast<std::int64_t>(std::llround(last_rate_ * static_cast<double>(index - a.index))),
        a.offset};
  }
  memo_ = {version_, a.index, anchors_[after].index, a.ticks, a.offset, rate_at(after - 1)};
  return time_of(index, final);  // from the interval just kept
}

std::optional<PcrClock::Interval> PcrClock::interval_of(std::uint64_t index) const {
  const std::size_t after = anchor_after(index);
  if (after == 0 || after == anchors_.size()) return std::nullopt;
  const Anchor& a = anchors_[after - 1];
  const Anchor& b = anchors_[after];
  return Interval{a.index, b.index, a.ticks, b.ticks};
}

std::uint64_t PcrClock::first_after(std::int64_t ticks, std::uint64_t from, std::uint64_t to) const {
  while (from < to) {  // times grow with the index: bisect
    const std::uint64_t mid = from + (to - from) / 2;
    const auto t = time_of(mid, false);
    if (t && t->ticks > ticks)
      to = mid;
    else
      from = mid + 1;
  }
  return from;
}

void PcrClock::forget_before(std::uint64_t index) {
  while (anchors_.size() > 2 && anchors_[1].index <= index) {
    anchors_.pop_front();
    memo_.version = UINT64_MAX;  // an index before the first anchor is now extrapolated
  }
}

std::int64_t PcrClock::continuous_pts(std::int64_t pts_wire, std::int64_t near_ticks,
                                      std::int64_t offset) const {
  const std::int64_t near_wire = wrap_mod(near_ticks - offset, kPcrWrap);
  return near_ticks + wrap_delta(near_wire, wrap_mod(pts_wire, kPtsWrap) * kPcrPerPts, kPcrWrap);
}

}  // namespace signts::ts::detail
