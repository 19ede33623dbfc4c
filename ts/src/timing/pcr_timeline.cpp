// SPDX-License-Identifier: MIT
// PcrTimeline: see the READ ME FIRST block in signts/ts/pcr_timeline.hpp.
#include "signts/ts/pcr_timeline.hpp"

#include <vector>

#include "signts/ts/clock.hpp"

namespace signts::ts {

PcrTimeline::PcrTimeline(PcrTimelineRules rules)
    : rules_(rules),
      max_step_(static_cast<std::int64_t>(rules.max_step_s * kPcrHz)),
      sparse_limit_(static_cast<std::int64_t>(rules.sparse_limit_s * kPcrHz)) {}

PcrStep PcrTimeline::classify(const Seen& from, const Seen& to, bool use_flag) const {
  PcrStep s;
  s.index = to.index;
  s.wire = to.wire;
  const std::int64_t d = wrap_delta(from.wire, to.wire, kPcrWrap);
  auto brk = [&](PcrStep::Cause c) {
    s.kind = PcrStep::Kind::Break;
    s.cause = c;
    return s;
  };
  if (use_flag && to.discontinuity) return brk(PcrStep::Cause::Discontinuity);
  if (d <= 0) return brk(PcrStep::Cause::Backward);
  if (d > max_step_) {
    if (d > sparse_limit_) return brk(PcrStep::Cause::Jump);
    const double rate_now = static_cast<double>(to.index - from.index) / static_cast<double>(d);
    const double rate_before = last_rate_ > 0 ? last_rate_ : rate_now;
    if (!(rate_now > 0 && rate_now <= 2 * rate_before && rate_before <= 2 * rate_now))
      return brk(PcrStep::Cause::Jump);
    s.sparse = true;
  }
  s.kind = PcrStep::Kind::Continue;
  s.delta = d;
  s.wrapped = to.wire < from.wire;
  return s;
}

void PcrTimeline::accept(const PcrStep& s) {
  if (s.kind == PcrStep::Kind::Continue && last_)
    last_rate_ = static_cast<double>(s.index - last_->index) / static_cast<double>(s.delta);
  else
    last_rate_ = 0;  // a new segment: its rate is not known yet
  last_ = Seen{s.index, s.wire, s.cause == PcrStep::Cause::Discontinuity};
}

PcrSteps PcrTimeline::add(std::uint64_t index, std::int64_t wire, bool discontinuity) {
  PcrSteps out;
  const Seen p{index, wrap_mod(wire, kPcrWrap), discontinuity};
  if (!last_) {
    PcrStep first;
    first.index = p.index;
    first.wire = p.wire;
    accept(first);
    out.steps[out.count++] = first;
    return out;
  }
  if (p.index <= last_->index || (suspect_ && p.index <= suspect_->index)) return out;
  if (suspect_) {
    const Seen s = *suspect_;
    const PcrStep on_old = classify(*last_, p, true);
    if (on_old.kind == PcrStep::Kind::Continue) {  // the old line goes on: the suspect was an outlier
      ++outliers_;
      suspect_.reset();
      accept(on_old);
      out.steps[out.count++] = on_old;
      return out;
    }
    const PcrStep brk = classify(*last_, s, true);
    const double rate_before = last_rate_;
    last_rate_ = 0;  // the suspect's segment has no rate of its own yet
    const PcrStep on_new = classify(s, p, true);
    last_rate_ = rate_before;
    suspect_.reset();
    if (on_new.kind == PcrStep::Kind::Continue) {  // confirmed: a real break, then time runs on
      accept(brk);
      out.steps[out.count++] = brk;
      accept(on_new);
      out.steps[out.count++] = on_new;
      return out;
    }
    ++outliers_;  // fits neither: the suspect goes, this PCR is the new suspect
    suspect_ = p;
    return out;
  }
  const PcrStep step = classify(*last_, p, true);
  if (step.kind == PcrStep::Kind::Continue || !rules_.reject_outliers) {
    accept(step);
    out.steps[out.count++] = step;
    return out;
  }
  suspect_ = p;
  return out;
}

bool PcrTimeline::finish() {
  if (!suspect_) return false;
  ++outliers_;
  suspect_.reset();
  return true;
}

std::optional<PcrPidChoice> choose_pcr_pid(const PmtTable* pmt, std::span<const std::uint16_t> pcr_pids,
                                           const std::function<std::uint64_t(std::uint16_t)>& pcrs_on,
                                           bool forced, std::uint64_t min_elsewhere) {
  constexpr std::uint16_t kNone = 0x1FFF;
  if (pmt != nullptr && pmt->pcr_pid != kNone && pcrs_on(pmt->pcr_pid) >= 2)
    return PcrPidChoice{pmt->pcr_pid, PcrPidChoice::From::Declared};
  auto most = [&](auto&& pids, bool lowest_first) {
    std::uint16_t best = kNone;
    for (const std::uint16_t pid : pids)
      if (pid != kNone && pcrs_on(pid) >= 2 &&
          (best == kNone || pcrs_on(pid) > pcrs_on(best) ||
           (lowest_first && pcrs_on(pid) == pcrs_on(best) && pid < best)))
        best = pid;
    return best;
  };
  if (pmt != nullptr) {
    std::vector<std::uint16_t> own;
    for (const PmtStream& es : pmt->streams) own.push_back(es.pid);
    if (const std::uint16_t b = most(own, false); b != kNone && (forced || pcrs_on(b) >= min_elsewhere))
      return PcrPidChoice{b, PcrPidChoice::From::Programme};
  }
  if (const std::uint16_t b = most(pcr_pids, true); b != kNone && (forced || pcrs_on(b) >= min_elsewhere))
    return PcrPidChoice{b, PcrPidChoice::From::Input};
  return std::nullopt;
}

}  // namespace signts::ts
