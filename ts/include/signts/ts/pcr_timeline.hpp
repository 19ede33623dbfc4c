// SPDX-License-Identifier: MIT
#pragma once
// READ ME FIRST: the one set of rules that turns the PCRs of a reference PID
// into a timeline, shared by the muxer's clock and the bitrate analyser.
//
// Each PCR is a step from the last accepted one:
//   - Continue: a forward step of at most max_step_s, or a longer one of at
//     most sparse_limit_s whose packet rate stays within 2x of the interval
//     before (PCRs merely sparse: TR 101 290 2.3a, reported, interpolated);
//   - Break: the discontinuity_indicator, a step back, or a jump beyond that
//     (a new segment starts; what it means for time is the caller's business).
// A PCR that would be a Break is first held as a suspect. Damaged streams
// carry isolated corrupt PCRs (bit errors, stray adaptation fields, false
// discontinuity flags): when the next PCR continues the old line, the suspect
// is rejected as an outlier; when it continues from the suspect, the suspect
// was a real break and both are accepted. So a real break is known one PCR
// late (about 40-100 ms), and clean streams never wait.
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>

#include "signts/ts/psi_tables.hpp"

namespace signts::ts {

struct PcrStep {
  enum class Kind : std::uint8_t { First, Continue, Break };
  enum class Cause : std::uint8_t { None, Discontinuity, Backward, Jump };
  Kind kind = Kind::First;
  Cause cause = Cause::None;  ///< for a Break
  std::uint64_t index = 0;    ///< packet index of the PCR
  std::int64_t wire = 0;      ///< the PCR as on the wire (27 MHz, below 2^33 x 300)
  std::int64_t delta = 0;     ///< Continue: 27 MHz ticks since the previous accepted PCR (> 0)
  bool wrapped = false;       ///< Continue: the step crossed the 2^33 x 300 wrap
  bool sparse = false;        ///< Continue: longer than max_step_s (interpolated)
};

struct PcrTimelineRules {
  double max_step_s = 1.0;       ///< longer steps are jumps unless sparse
  double sparse_limit_s = 10.0;  ///< sparse steps up to this long, at a packet rate within 2x
  bool reject_outliers = true;   ///< hold would-be breaks until the next PCR confirms them
};

/// Steps accepted by one call: none, one, or a confirmed suspect then the new PCR.
struct PcrSteps {
  std::array<PcrStep, 2> steps{};
  std::size_t count = 0;
  const PcrStep* begin() const { return steps.data(); }
  const PcrStep* end() const { return steps.data() + count; }
};

class PcrTimeline {
 public:
  explicit PcrTimeline(PcrTimelineRules rules = {});
  /// One PCR of the reference PID at packet `index` (indices increase).
  PcrSteps add(std::uint64_t index, std::int64_t wire, bool discontinuity);
  /// A PCR is held: the time after the last accepted one is not yet settled.
  bool holding() const { return suspect_.has_value(); }
  /// End of input: a suspect nothing confirmed is rejected. Returns true when one was.
  bool finish();
  std::uint64_t outliers() const { return outliers_; }  ///< PCRs rejected as isolated outliers

 private:
  struct Seen {
    std::uint64_t index;
    std::int64_t wire;
    bool discontinuity;
  };
  PcrStep classify(const Seen& from, const Seen& to, bool use_flag) const;
  void accept(const PcrStep& s);
  PcrTimelineRules rules_;
  std::int64_t max_step_;
  std::int64_t sparse_limit_;
  std::optional<Seen> last_;     // last accepted
  std::optional<Seen> suspect_;  // held would-be break
  double last_rate_ = 0;         // packets per tick of the last Continue step (0: none)
  std::uint64_t outliers_ = 0;
};

/// The PID whose PCRs time a programme, for the muxer's clock and the
/// bitrate analyser's reference alike:
///   1. the PMT's PCR_PID, when it carries at least two PCRs;
///   2. else the programme's own PID with most PCRs (PMT order on a tie);
///   3. else the PID of the whole input with most PCRs (the lowest on a tie).
/// Real streams carry PCR_PID 0x1FFF, or a PCR_PID that never carries a PCR,
/// with the PCRs on another PID. A PID other than PCR_PID needs
/// `min_elsewhere` PCRs (one stray PCR in a damaged packet does not decide)
/// unless `forced` (the look-ahead is over). nullopt: not decided (yet).
struct PcrPidChoice {
  std::uint16_t pid = 0x1FFF;
  enum class From : std::uint8_t { Declared, Programme, Input } from = From::Declared;
};
/// `pmt` may be null (no programme known: rule 3 only); `pcr_pids` lists the
/// PIDs seen with a PCR, `pcrs_on` counts them.
std::optional<PcrPidChoice> choose_pcr_pid(const PmtTable* pmt, std::span<const std::uint16_t> pcr_pids,
                                           const std::function<std::uint64_t(std::uint16_t)>& pcrs_on,
                                           bool forced, std::uint64_t min_elsewhere = 16);

}  // namespace signts::ts
