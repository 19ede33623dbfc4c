// SPDX-License-Identifier: MIT
#pragma once
// The motion demux: finds our PID through the PMT's registration descriptor
// ('SGNT'), or by its content when a remux dropped the descriptor (a PES whose
// payload starts with a stream header unit: type 1, length, 'SGNT'), or takes
// a given PID, and yields each PES payload with its PTS (a PES without PTS,
// as an FFmpeg remux leaves them, is yielded with has_pts = false).
// Starts anywhere, survives CC errors and lost packets (damaged PES are
// counted and dropped, the next PUSI resynchronises) and unwraps PTS across
// the 2^33 wrap. Constant memory: one PES in flight.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "signts/ts/packet_reader.hpp"

namespace signts::ts {

struct DemuxConfig {
  std::optional<std::uint16_t> pid;      ///< default: the first ES with registration 'SGNT'
  std::optional<std::uint16_t> program;  ///< look only in this programme
};

/// One access unit as carried, with its PTS unwrapped (may exceed 2^33).
struct DemuxedUnit {
  std::vector<std::uint8_t> payload;
  Pts90k pts;           ///< without a PTS in the PES: the last PTS seen (0 before any)
  bool has_pts = true;  ///< false: the PES had no PTS; the receiver rebuilds the time
  std::uint64_t first_packet_index = 0;
  std::uint64_t last_packet_index = 0;
  /// One unit that a split payload left unfinished, finished by the next PES
  /// (docs/format/ts-carriage.md §1.2): its time follows the units yielded
  /// before it (has_pts false; pts is that of the PES it started in).
  bool continued = false;
  /// A PES was lost or damaged since the unit before (a CC error, a transport
  /// error, a dropped PES): frames may be missing between the two.
  bool after_loss = false;
  /// The programme clock (the PCR of the motion's programme, 90 kHz,
  /// unwrapped) when the PES that began this unit began: a PES arrives before
  /// its PTS (at most about a second), so this times a PES without PTS on the
  /// programme's clock. Empty before the first PCR.
  std::optional<std::int64_t> arrival_90k;
};

struct DemuxStats {
  std::optional<std::uint16_t> pid;
  std::uint16_t program = 0;  ///< 0 when the PID was given and no PMT lists it
  std::uint64_t packets_in = 0;
  std::uint64_t pid_packets = 0;
  std::uint64_t units = 0;        ///< payloads yielded (a split PES may yield none, one or two)
  std::uint64_t pes = 0;          ///< PES delivered (not dropped)
  std::uint64_t pes_dropped = 0;  ///< damaged PES (CC error, TEI, bad header, short)
  std::uint64_t cc_errors = 0;
  std::uint64_t transport_errors = 0;
  std::uint64_t scrambled = 0;
  std::uint64_t missing_pts = 0;  ///< PES without PTS (yielded with has_pts = false)
  std::uint64_t split_pes = 0;    ///< PES with a split payload (ts-carriage.md §1.2)
  /// Units begun in a split payload and never finished: a PES lost or damaged
  /// after it, or a PES of whole units next.
  std::uint64_t partial_units_dropped = 0;
  /// A unit begun in the last split payload of the input, which ends before the
  /// PES that would finish it (a recording stopped there, or a mux truncated at
  /// the end of its input; or the last recording of a join, at a PID switch):
  /// dropped, and not a loss (0 or 1 each).
  std::uint64_t units_cut_at_end = 0;
  std::uint64_t bad_split = 0;  ///< split payloads too short, or whose offset contradicts the unit before
  std::optional<std::uint64_t> first_bad_split_packet;  ///< packet index where the first such PES starts
  /// How the PID was found: "registration", "content" (no descriptor: by the
  /// stream header at the start of a PES), "given".
  std::string found_by;
  /// Other PIDs that the PMTs register as 'SGNT' (programme, PID), besides
  /// the one demuxed: a TS muxed twice carries two motion streams.
  std::vector<std::pair<std::uint16_t, std::uint16_t>> other_motion_pids;
  /// The motion stream moved to another PID: the PMT (or PAT) stopped listing
  /// the PID demuxed, as when recordings of two muxes are joined, and the next
  /// motion PID (registered, else found by content) was taken. Not with a
  /// given PID. The first 64 switches are listed.
  struct PidSwitch {
    std::uint64_t packet_index = 0;  ///< the PSI packet that ended the old PID's listing
    std::uint16_t from = 0;
    std::uint16_t to = 0;
    std::string found_by;  ///< of the new PID
  };
  std::vector<PidSwitch> pid_switches;
  std::uint64_t pid_switch_count = 0;
  /// The programme numbers the last PAT lists (for a message when --program finds nothing).
  std::vector<std::uint16_t> programs;
  std::uint64_t other_stream_id = 0;  ///< PES whose stream_id is not 0xBD (kept)
  std::uint64_t pts_wraps = 0;
  std::optional<Pts90k> first_pts, last_pts;  ///< unwrapped
  ReaderStats reader;
};

/// True when a PES payload starts with a motion stream header unit
/// (docs/format/stream.md: unit_type 1, unit_length, magic 'SGNT').
bool starts_with_stream_header(std::span<const std::uint8_t> pes_payload);
/// True when a packet starts a PES (PUSI, clear, not transport-errored) whose
/// payload starts with a motion stream header: how demux and bitrate find a
/// motion PID that no PMT registers (an FFmpeg remux drops the descriptor).
bool starts_motion_stream(const PacketView& packet);

/// Packet-by-packet demuxer (push style).
class MotionDemuxer {
 public:
  explicit MotionDemuxer(DemuxConfig config);
  ~MotionDemuxer();
  MotionDemuxer(MotionDemuxer&&) noexcept;
  MotionDemuxer& operator=(MotionDemuxer&&) noexcept;
  /// Feeds one packet; appends the units it completes to `out`.
  void feed(std::span<const std::uint8_t, kPacketSize> packet, std::uint64_t packet_index,
            std::vector<DemuxedUnit>& out);
  /// Feeds every packet of a block, as feed() of each in turn, stepping over
  /// the packets of other PIDs in a tight loop once the PID is known.
  void feed_block(const RecordBlock& block, PacketFormat format, std::vector<DemuxedUnit>& out);
  /// End of input.
  void finish(std::vector<DemuxedUnit>& out);
  const DemuxStats& stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Receives each unit; an error stops the demux and is returned.
using UnitSink = std::function<core::Result<void>(DemuxedUnit&&)>;

/// Reads everything and hands each unit to `sink`. Errors: NotFound (no
/// motion PID anywhere, by descriptor or content, and none given), Io, and
/// whatever the sink returns.
core::Result<DemuxStats> demux_motion(PacketReader& input, const DemuxConfig& config, const UnitSink& sink);

}  // namespace signts::ts
