// SPDX-License-Identifier: MIT
#pragma once
// The motion mux: puts opaque access units into an existing TS as one
// private-data PES per unit on a new PID of one programme, leaving every other
// packet byte-identical at its position (docs/format/ts-carriage.md).
//
// READ ME FIRST
//  - Streaming, constant memory: packets go through a bounded look-ahead
//    window (enough to see the next PCR, and at the start the PAT, the PMT,
//    a PCR pair and the first video PTS). Units are pulled one at a time.
//  - Probe, plan, emit (decision 0011): the probe reads the head of the input
//    record by record; the plan fixes programme, clock, PID, PMT rewrite, start
//    and schedule; the emitter then looks at a packet beyond its PID only where
//    it may change it (nulls, PMT PID, PAT), rewrites it in place in a ring of
//    records and hands the records to the sink in large blocks.
//  - Live mode (mux_live): the same engine with units polled as they arrive.
//  - Time is the programme clock rebuilt from the PCR PID: a packet's time
//    is interpolated between the PCRs around it. A PCR discontinuity keeps
//    the clock running (the new base is stitched on); PTS are then written on
//    the new base.
//  - The clock is the PCR_PID's; when that PID carries no PCR (or is 0x1FFF)
//    the PCRs found on another PID; without any PCR, a timeline built from
//    the PTS/DTS of one ES. Each fallback is reported in MuxStats::warnings.
//  - Unit n has PTS = start + pts_offset_90k; start defaults to the first
//    video PTS of the programme the motion can reach (else the first PTS of
//    any of its PES; without a readable PTS, 1 s after the first PCR).
//  - Each PES arrives whole within (PTS - 1 s, PTS] (13818-1 §2.4.2.6, the
//    1 s T-STD rule), trimmed by small guards for the interpolation. Packets
//    are paced smoothly: the units that share a PTS are spread over the time
//    before it, due by PTS - target_lead_s; earlier only when null packets
//    are scarce. Leading units that can no longer be delivered in time are
//    skipped up to the next random access unit (MuxStats::units_skipped), as
//    are those of an input that gives no free slot in the second before the
//    first of them is due (units_skipped_no_room; for at most 5 s).
//  - ReplaceNulls (default) swaps null packets 1:1: the TS rate and every PCR
//    stay valid. Insert adds packets between input packets: the PCR-implied
//    rate between two PCRs rises by the inserted share (see the docs).
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "signts/ts/live_units.hpp"
#include "signts/ts/packet_reader.hpp"

namespace signts::ts {

/// One access unit (opaque bytes) and its PTS offset from frame 0 (90 kHz ticks).
struct MotionUnit {
  std::vector<std::uint8_t> payload;
  std::int64_t pts_offset_90k = 0;
  /// A receiver can start decoding here (a stream header). The motion never
  /// starts on a unit without it when leading units are skipped.
  bool random_access = true;
  /// Split packing (docs/format/ts-carriage.md §1.2): the payload is a split
  /// payload (first_unit_offset, then bytes of the unit stream) and the PES
  /// has data_alignment_indicator 0. pts_offset_90k is then the PTS of the
  /// first unit with a byte in it (the schedule's deadline), and the PES
  /// carries the PTS of the first unit that starts in it, pes_pts_delta_90k later.
  bool aligned = true;
  std::int64_t pes_pts_delta_90k = 0;
};

/// Pulls the next unit (in non-decreasing PTS order), or nullopt at the end.
using UnitSource = std::function<std::optional<MotionUnit>()>;

/// Receives the output: each write() carries one or more whole records
/// (188/192/204 bytes each, the input's format), in order. The engine may
/// hand over large blocks (hundreds of KB) or single records.
class PacketSink {
 public:
  virtual ~PacketSink() = default;
  virtual core::Result<void> write(std::span<const std::uint8_t> records) = 0;
  /// Called when the engine has nothing more to write for a while (after
  /// the last block of a run, and in live mode whenever the input paused):
  /// a buffering sink writes what it holds. Default: nothing to do.
  virtual core::Result<void> flush() { return {}; }
  /// Copy path (issue 13, decision 0011): true when the sink can take
  /// untouched records as a range of the input file (copy()) rather than
  /// their bytes. The engine then hands over untouched stretches with copy()
  /// and only rewritten or inserted records with write(), in output order.
  virtual bool copies_input() const { return false; }
  /// `records` are the input's bytes from `input_offset` on (the first
  /// record's first byte), unchanged. A sink may copy them from the input
  /// file instead of writing them. Default: write(records).
  virtual core::Result<void> copy(std::span<const std::uint8_t> records, std::uint64_t input_offset) {
    (void)input_offset;
    return write(records);
  }
};

/// ReplaceNulls and Insert: see the top of this file. Auto (what `signts mux`
/// uses for a file or pipe input): ReplaceNulls, unless the input holds no null
/// packet in the start-up window, which the probe then stretches over at least
/// kAutoInsertWindowS of the programme clock: a variable-rate TS (ffmpeg
/// without -muxrate, an M2TS) has no null packets to take, so the motion is
/// inserted instead, with a warning (docs/tools/mux.md).
enum class MuxMode : std::uint8_t { ReplaceNulls, Insert, Auto };
/// MuxMode::Auto: how much of the input's start the probe looks at for a null packet.
inline constexpr double kAutoInsertWindowS = 1.0;

struct MuxConfig {
  /// Default: the first programme in PAT order with a PMT, a PCR and video in
  /// the clear (else the first with a PMT and a PCR).
  std::optional<std::uint16_t> program;
  std::optional<std::uint16_t> pid;  ///< default: first free PID from 0x0100 up
  std::optional<Pts90k> start;       ///< PTS (wire value) of offset 0; default: first video PTS
  MuxMode mode = MuxMode::ReplaceNulls;
  double max_bitrate_bps = 0;                ///< maximum_bitrate_descriptor (0: no descriptor)
  std::vector<std::uint16_t> reserved_pids;  ///< PIDs known to be in use (from an earlier scan)
  std::optional<double> early_guard_s;       ///< default 1 ms (replace) / 100 ms (insert)
  std::optional<double> late_guard_s;        ///< default 1 ms (replace) / 100 ms (insert)
  /// The packets of the units presented at PTS are due by PTS - target_lead_s
  /// (smooth pacing); earlier, down to PTS - 1 s, only when null packets are scarce.
  double target_lead_s = 0.25;
  /// How long (programme time) the engine holds the input back before it
  /// writes it: to see the end of the input and the null packets coming. A
  /// live input (udp://) is held less, since every second held is a second
  /// of delay the multiplex gets (the units then find fewer nulls ahead: a
  /// scarce stretch is met later). 0.05 ... 1 s.
  double hold_s = 1.0;
  /// Leading units that can no longer be delivered in time (the first PMT
  /// comes too late) are skipped up to the next random access unit and
  /// counted; false (`--strict`): a Timing error instead.
  bool skip_late_start = true;
  /// When the input ends before every unit is delivered: stop there and count
  /// the rest in MuxStats::units_left (a unit cut short leaves an incomplete
  /// PES that a demuxer drops) instead of failing with NoRoom.
  bool truncate_at_end = false;
  /// Re-signing (`--replace-motion`): the motion streams the chosen programme
  /// already carries (PMT entries registered 'SGNT') are taken out: their PMT
  /// entries go, their packets become null packets (free for this motion, in
  /// replace mode), and this motion takes the first one's PID unless `pid` is
  /// given. None there: a warning, and the motion is added as without it.
  bool replace_motion = false;
  /// Errors: InvalidConfig (PID outside 0x0020-0x1FFA, negative rate or guard).
  core::Result<void> validate() const;
};

struct MuxStats {
  std::uint16_t program = 0;
  std::uint16_t pid = 0;
  std::uint16_t pmt_pid = 0;
  std::uint16_t pcr_pid = 0;
  PacketFormat format;
  std::uint64_t packets_in = 0;
  std::uint64_t packets_out = 0;
  std::uint64_t motion_packets = 0;
  std::uint64_t nulls_replaced = 0;
  std::vector<std::uint16_t> replaced_pids;  ///< replace_motion: the motion PIDs taken out
  std::uint64_t replaced_packets = 0;        ///< replace_motion: their packets, made null packets
  std::uint64_t pmt_packets = 0;             ///< PMT packets written (in old slots, null slots or inserted)
  std::uint64_t pmt_versions = 0;            ///< distinct new PMTs generated
  std::uint64_t pes_count = 0;               ///< PES delivered whole
  std::uint64_t units_left = 0;              ///< with truncate_at_end: units not (fully) delivered
  std::uint64_t units_skipped = 0;  ///< leading units not sent (too late for the first PMT, or no room)
  std::uint64_t units_skipped_no_room = 0;  ///< of those: no free slot in the second before they were due
  /// Where time comes from: "pcr_pid" (the PMT's PCR_PID), "pcr_other_pid"
  /// (PCRs found on another PID), "pts" (no PCR anywhere: PTS/DTS of `pcr_pid`).
  std::string clock = "pcr_pid";
  /// Where frame 0 comes from: "given", "video_pts", "audio_pts", "pts", "pcr" (no readable PTS).
  std::string start_from = "given";
  /// How the motion's packets went in: "replace_nulls" or "insert" (MuxMode::Auto resolved).
  std::string mode = "replace_nulls";
  std::vector<std::string> warnings;          ///< fallbacks taken, one line each (no file name)
  Pts90k start;                               ///< wire PTS of offset 0
  std::optional<Pts90k> first_pts, last_pts;  ///< wire values written
  double min_margin_s = 0;                    ///< smallest PTS - arrival of a PES's last packet
  double max_lead_s = 0;                      ///< largest PTS - arrival of a PES's first packet
  std::uint64_t pcr_discontinuities = 0;
  std::uint64_t pcr_outliers = 0;
  std::uint64_t psi_repaired = 0;  ///< PAT/PMT sections rebuilt from damaged copies (SectionAssembler)  ///<
                                   ///< isolated PCRs of the clock PID rejected (pcr_timeline.hpp)
  /// Why the run ended: "input_end" (the TS input ended), "stop" (the stop
  /// flag of LiveConfig was raised) or "duration" (LiveConfig::duration_s reached).
  std::string ended_by = "input_end";
  std::uint64_t live_units = 0;      ///< live mode: units received from the LiveUnitSource
  std::uint64_t header_repeats = 0;  ///< live mode: stream headers repeated by the engine
  std::uint64_t units_dropped = 0;   ///< live mode: units received but not carried (see mux_live)
  /// Units dropped because no free slot came before their PTS: a live
  /// multiplex goes on; so does a file mux (not --strict) over a stretch short
  /// of null packets, up to 50 units and a tenth of those carried (then it
  /// fails, with the reason).
  std::uint64_t units_late = 0;
  /// Live mode: input packets passed on unchanged while the start-up probe
  /// could not yet announce the motion PID (PAT, PMT and two PCRs not seen).
  std::uint64_t live_passed = 0;
  std::uint64_t unpinned = 0;  ///< times the window was copied out of pinned input blocks (MuxEngine::unpin)
  std::uint64_t live_packs = 0;  ///< live mode: PES that carry more than one unit (v4 packing)
  double live_pack_ms = 0;       ///< live mode: the packing delay used for v4 (0: none)
  ReaderStats reader;
};

/// Runs the whole mux. Errors: NotFound (no PAT, no such programme, PMT
/// never seen), PidInUse, NoPcr, NoRoom (nulls cannot carry the motion in
/// time: the message gives needed vs available kbit/s), Timing (a unit due
/// before the first new PMT, or PTS out of order), SectionTooLong,
/// InvalidArgument (a unit over one PES), InvalidConfig, Unsupported (PMT
/// PID shared by several programmes), Io. On error the sink holds a partial
/// stream: write through core::AtomicFile and do not commit.
core::Result<MuxStats> mux_motion(PacketReader& input, UnitSource units, PacketSink& output,
                                  const MuxConfig& config);

/// How packed v4 units are cut into PES (docs/format/ts-carriage.md §1.1, §1.2).
enum class PackMode {
  Split,  ///< the unit stream flows through PES that fill whole TS packets (default)
  Whole,  ///< each PES holds whole units (receivers before split payloads)
};

/// Live mode (issue 13 item 6): the motion arrives while the TS streams through.
struct LiveConfig {
  /// PTS of a unit = programme clock of the packet going out when it was
  /// polled + delay_s. 0.8 s: a typical broadcast video delay (the PTS - PCR
  /// distance of an MPEG-2/H.264 video PES in a CBR multiplex is 0.4-1 s), so
  /// the signer shows about as late as the picture being played out. Must
  /// leave room for the pacing: 0.35 s <= delay_s <= 0.99 s.
  double delay_s = 0.8;
  /// The latest stream header is carried again when none went out for this
  /// long (programme clock), whether or not units arrive. At most 1 s
  /// (kHeaderRepeatS in signts/ts/carriage.hpp).
  double header_repeat_s = 1.0;
  /// Raised by another thread (a signal handler's flag): the run ends at the
  /// next packet, with what is in flight written (ended_by "stop").
  const std::atomic<bool>* stop = nullptr;
  /// End after this much programme time of output (ended_by "duration").
  std::optional<double> duration_s;
  /// v4 packing (docs/format/ts-carriage.md §1.1): consecutive units of a v4
  /// stream share one PES while the last is due at most pack_ms after the
  /// first. A PES waits at most this long (programme time) before it is
  /// queued, so the packing takes its delay out of delay_s: the delay used is
  /// min(pack_ms, (delay_s - 0.35 s) in ms). 0 = one unit per PES. Streams of
  /// codecs v1-v3 are never packed.
  double pack_ms = 120;
  /// Split payloads (§1.2: the units flow across PES that fill whole TS
  /// packets) or whole units in a PES (§1.1, decision 0017).
  PackMode pack_mode = PackMode::Split;
  /// Errors: InvalidConfig.
  core::Result<void> validate() const;
};

/// Runs the mux with live motion. The TS passes through as in mux_motion()
/// (same probe, PMT rewrite, null replacement or insertion, pacing, cap of
/// config.max_bitrate_bps, which should be given: there is no clip to
/// measure). `units` is polled (never blocking) as packets go out; each unit
/// is stamped on the programme clock (LiveConfig::delay_s). Units that arrive
/// before the new PMT is out are not carried (counted in units_dropped; the
/// latest header among them is kept and sent first), nor units over one PES.
/// The latest header repeats every LiveConfig::header_repeat_s. The motion
/// PID and its PMT entry stay while the source is quiet or after it ended.
/// Units still in flight at the end are counted in units_left (no error).
/// config.start, truncate_at_end and skip_late_start are not used.
/// Errors: as mux_motion() (NoRoom when the nulls cannot carry a unit in time).
core::Result<MuxStats> mux_live(PacketReader& input, LiveUnitSource& units, PacketSink& output,
                                const MuxConfig& config, const LiveConfig& live);

/// UnitSource over a vector (the vector must outlive the source).
UnitSource units_from(const std::vector<MotionUnit>& units);

}  // namespace signts::ts
