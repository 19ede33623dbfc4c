// SPDX-License-Identifier: MIT
#pragma once
// Bitrate analysis on the PCR time base (modelled on TSDuck's PCRAnalyzer,
// split into pure pieces): per-PID counts, averages, min/max over sliding
// windows, PCR segments; a pure budget check; a motion-stream cost predictor.
//
// READ ME FIRST: time comes only from the reference PCR PID. Between two
// consecutive reference PCRs the packets are spread evenly (the T-STD model of
// a constant rate between PCRs), so the rate of an interval is exact:
// packets x 1504 bit / (PCR delta / 27 MHz). A PCR delta <= 0 or > max_pcr_gap
// (unless the PCRs are only sparse: a step up to 10 s at a packet rate within
// 2x of the interval before), or a discontinuity_indicator, ends a segment; the packets around the break
// are counted but take no part in any rate. Without any usable PCR there is no
// time base: the report says so (TimeBase::None) and holds no rate, unless an
// assumed constant TS rate is given (TimeBase::AssumedRate, labelled as such).
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "signts/ts/packet_reader.hpp"
#include "signts/ts/program_map.hpp"

namespace signts::ts {

/// A budget for one PID, or for "the motion PID" (found through its registration descriptor).
struct Budget {
  std::uint16_t pid = kNullPid;
  bool motion = false;  ///< applies to every PID of kind Motion
  double bps = 0;
  bool operator==(const Budget&) const = default;
};

/// "0x101=200k", "257=1.5M", "motion=64000". Errors: Syntax.
core::Result<Budget> parse_budget(std::string_view text);
/// One budget per line, '#' starts a comment, blank lines ignored. Errors: Syntax (with line).
core::Result<std::vector<Budget>> parse_budget_file(std::string_view text);
/// "200k" -> 200000, "1.5M" -> 1500000, "1G" -> 1e9 (bit/s; k/M/G in either
/// case). The one rate parser of the project (options and budget files). Errors: Syntax.
core::Result<double> parse_rate_text(std::string_view text);

enum class TimeBase : std::uint8_t {
  Pcr,          ///< from the PCRs of `pcr_pid`
  AssumedRate,  ///< no usable PCR: a constant TS rate given by the caller
  None,         ///< no usable PCR and no assumed rate: no rate can be given
};
std::string_view to_string(TimeBase t);

struct BitrateConfig {
  double window_s = 1.0;                 ///< sliding window length
  std::optional<std::uint16_t> program;  ///< whose PCR PID is the time base (default: first in PAT with one)
  std::optional<std::uint16_t> pcr_pid;  ///< force the reference PCR PID
  double max_pcr_gap_s = 1.0;            ///< larger PCR steps start a new segment (TR 101 290 allows 0.1 s)
  std::optional<double> assumed_ts_bps;  ///< fallback when there is no usable PCR
  std::vector<Budget> budgets;           ///< if known up front, windows over budget are counted
  core::Result<void> validate() const;
};

/// One window of time on the reference clock.
struct WindowRef {
  double start_s = 0;  ///< seconds from the first reference PCR (segments concatenated)
  double end_s = 0;
  std::uint64_t first_packet = 0;  ///< index of the first packet in the window
  double bps = 0;
};

struct PidStats {
  std::uint16_t pid = 0;
  PidKind kind = PidKind::Unreferenced;
  std::uint16_t program = 0;
  std::uint64_t packets = 0;        ///< all packets of the PID in the file
  std::uint64_t timed_packets = 0;  ///< packets inside timed intervals (used for rates)
  double share = 0;                 ///< packets / all packets
  double avg_bps = 0, min_bps = 0, max_bps = 0;
  WindowRef max_window;  ///< the window with the highest rate
  std::uint64_t cc_errors = 0;
  std::uint64_t pcr_count = 0;
  std::uint64_t windows_over_budget = 0;  ///< only with BitrateConfig::budgets
  std::optional<WindowRef> first_over_budget;
};

struct BitrateReport {
  TimeBase time_base = TimeBase::None;
  std::uint16_t pcr_pid = kNullPid;
  std::uint16_t program = 0;
  std::string pcr_pid_reason;  ///< "PCR_PID of programme N", "most PCRs", "given"
  std::uint64_t packets = 0;
  /// PCR time base: packets outside every timed interval (before the first
  /// reference PCR, after the last, across a discontinuity): in `packets` and
  /// the shares, not in any rate.
  std::uint64_t untimed_packets = 0;
  double duration_s = 0;  ///< timed span (sum of segments)
  double ts_bps = 0;
  double null_bps = 0;
  double null_share = 0;
  std::uint64_t pcr_count = 0;            ///< PCRs on the reference PID
  std::uint64_t pcr_discontinuities = 0;  ///< segment breaks (indicator, jump or step back)
  std::uint64_t pcr_outliers = 0;         ///< isolated PCRs rejected (signts/ts/pcr_timeline.hpp)
  std::uint64_t pcr_wraps = 0;            ///< 2^33 base wrap-arounds crossed
  std::uint64_t segments = 0;
  double window_s = 1;
  std::uint64_t windows = 0;                   ///< sliding windows evaluated (0: stream shorter than one)
  std::uint64_t pcr_intervals = 0;             ///< timed intervals between reference PCRs
  std::uint64_t pcr_intervals_over_100ms = 0;  ///< TR 101 290 2.3a PCR_repetition_error
  double pcr_interval_max_s = 0;
  std::vector<std::string> warnings;  ///< stream problems worth a line (PCR repetition)
  std::vector<PidStats> pids;         ///< sorted by PID
  ReaderStats reader;
  const PidStats* find(std::uint16_t pid) const;
};

/// A tumbling (back-to-back) window of `window_s`, for CSV and plots.
struct WindowSample {
  WindowRef span;                                         ///< bps = whole TS
  std::vector<std::pair<std::uint16_t, double>> pid_bps;  ///< PIDs with packets in the window
};
using WindowSink = std::function<void(const WindowSample&)>;

/// Streaming analyzer: feed every packet in order, then report(). Memory is
/// bounded (per-PID tables, one window of PCR intervals, and a pre-roll of
/// at most 2^20 packet records kept until the reference PCR PID is known).
class BitrateAnalyzer {
 public:
  explicit BitrateAnalyzer(BitrateConfig config, WindowSink sink = {});
  ~BitrateAnalyzer();
  BitrateAnalyzer(BitrateAnalyzer&&) noexcept;
  BitrateAnalyzer& operator=(BitrateAnalyzer&&) noexcept;
  /// One 188-byte packet (validated or not: unparsable packets count by PID).
  void feed(std::span<const std::uint8_t, kPacketSize> packet, std::uint64_t packet_index);
  /// The same for a packet whose bytes stay where they are until
  /// keep_borrowed() (a block read in place: no copy for the continuity check).
  void feed_borrowed(std::span<const std::uint8_t, kPacketSize> packet, std::uint64_t packet_index);
  /// Call before the memory of packets fed with feed_borrowed() changes.
  void keep_borrowed();
  /// Every packet of a block, borrowed (as feed_borrowed() of each in turn,
  /// with the same report), through a fused loop for the common packet: a
  /// payload without adaptation field on a PID already seen that is not PSI.
  void feed_block(const RecordBlock& block, PacketFormat format);
  /// Finishes and returns the report. Call once.
  BitrateReport report();

 private:
  void feed_packet(std::span<const std::uint8_t, kPacketSize> packet, std::uint64_t packet_index,
                   bool borrowed);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Reads everything from `reader` and analyses it. Errors: Io, InvalidConfig.
core::Result<BitrateReport> analyze_bitrate(PacketReader& reader, const BitrateConfig& config,
                                            WindowSink sink = {});

/// One budget not held.
struct Violation {
  std::uint16_t pid = 0;
  double budget_bps = 0;
  double measured_bps = 0;
  bool average = false;  ///< the average broke the budget (else a window did)
  WindowRef where;       ///< the worst window (or the whole span for the average)
  std::uint64_t windows_over = 0;
};

struct Limits {
  std::vector<Budget> budgets;
  bool average_only = false;  ///< judge the average, not each window
};

/// Pure check of a report against budgets. A "motion" budget applies to every
/// Motion PID found; an absent PID has rate 0 and holds its budget.
std::vector<Violation> check(const BitrateReport& report, const Limits& limits);

/// What a motion stream costs on the TS level.
struct MotionCost {
  double fps = 0;
  std::uint64_t units = 0;
  double payload_bps = 0;  ///< access-unit bytes only
  double pes_bps = 0;      ///< with 14-byte PES headers
  double ts_bps = 0;       ///< whole TS packets (188 bytes) incl. header and stuffing
  double peak_ts_bps = 0;  ///< highest 1 s sliding window of TS packets
  double packets_per_s = 0;
};
/// One unit as carried: its size (one PES) and its PTS offset from frame 0.
struct UnitCost {
  std::size_t size = 0;
  std::int64_t pts_offset_90k = 0;
};
/// Cost of one PES per unit, paced as `signts mux` sends them (the units that
/// share a PTS spread evenly over the time before it, docs/format/ts-carriage.md
/// §5): peak_ts_bps is the most packets in any 1 s of that schedule, x 1504 bit,
/// plus 10 % (the catch-up room of the mux, which keeps it as a cap), rounded
/// up to the maximum_bitrate_descriptor's unit of 400 bit/s.
/// `fps` in the result is units per second. The mean rates are over
/// `duration_s` when given (the time the units cover: a clip's frames / fps),
/// else over the span of their PTS plus the first group's spacing (which a
/// short clip of packed or multi-frame units gets wrong). Errors:
/// InvalidArgument (no units, a unit over one PES, PTS going back).
core::Result<MotionCost> predict_motion_cost(std::span<const UnitCost> units,
                                             std::optional<double> duration_s = std::nullopt);
/// The same with unit i presented at i / fps. Errors: also fps <= 0.
core::Result<MotionCost> predict_motion_cost(std::span<const std::size_t> unit_sizes, double fps);

}  // namespace signts::ts
