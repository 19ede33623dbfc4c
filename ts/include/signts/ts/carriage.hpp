// SPDX-License-Identifier: MIT
#pragma once
// The carriage rules (docs/format/ts-carriage.md §1, §1.1, §5): how a motion
// stream becomes the timed units the mux carries, and what that costs. One
// module for `signts mux`, `signts bitrate --stream` (which must predict what
// the mux will send) and the live path (header repetition). It knows nothing of
// the codec: the caller gives the units as framed stream units
// (docs/format/stream.md) and the frame each access unit starts at.
//  - PTS per unit: frame n is presented at n / fps (90 kHz, rounded).
//  - Header repetition: the stream header unit goes before access unit 0 and
//    before every access unit that starts a new interval of frames (once a
//    second for v1-v3, every key frame for v4), with the PTS of that unit.
//  - Packing (v4): consecutive units share one PES (the PTS of its first unit)
//    while the last one added is due at most `pack_ms` after the first; a
//    stream header starts a PES; the cuts are chosen to need the fewest TS
//    packets (pack_units) or, live, as the units arrive (live_pack_take,
//    pack_units_live).
//  - Cost: the PMT's maximum_bitrate_descriptor value is the peak 1 s TS rate of
//    the paced schedule (predict_motion_cost), rounded up to 400 bit/s.
#include <algorithm>
#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "signts/ts/mux.hpp"
#include "signts/ts/pes.hpp"

namespace signts::ts {

/// Default packing delay of v4 units (ms); 0 = one unit per PES.
inline constexpr double kDefaultPackMs = 120;
/// A packed PES holds at most this many payload bytes (under the 65 527 limit).
inline constexpr std::size_t kMaxPackedPayload = 60000;
/// The live path repeats the latest header at least this often (s).
inline constexpr double kHeaderRepeatS = 1.0;

/// Split payloads (docs/format/ts-carriage.md §1.2): a PES payload that starts
/// with this bit set (never a unit_type, which is 1 or 2) is a split payload:
/// `'1' first_unit_offset(15)`, then bytes of the unit stream, where the bytes
/// before first_unit_offset end the unit the PES before left unfinished.
inline constexpr std::uint8_t kSplitMarker = 0x80;
inline constexpr std::size_t kSplitPrefix = 2;
/// first_unit_offset when no unit starts in the PES.
inline constexpr std::uint16_t kSplitNoUnitStart = 0x7FFF;
/// first_unit_offset of a split payload (at least kSplitPrefix bytes).
inline std::size_t split_first_unit_offset(std::span<const std::uint8_t> payload) {
  return (static_cast<std::size_t>(payload[0] & 0x7F) << 8) | payload[1];
}
/// A split PES holds at most this many bytes of the unit stream (so that the
/// 15-bit offset can point anywhere in it): 178 TS packets.
inline constexpr std::size_t kMaxSplitStreamBytes = 178 * kMaxPayload - kPesHeaderWithPts - kSplitPrefix;

/// "split" or "whole" (`--pack-mode`); nullopt for anything else.
std::optional<PackMode> parse_pack_mode(std::string_view name);
const char* pack_mode_name(PackMode mode);

struct CarriageRules {
  std::uint32_t rate_num = 25;  ///< frame rate num / den
  std::uint32_t rate_den = 1;
  std::size_t header_interval_frames = 25;  ///< 0: the header only before the first unit
  double pack_ms = 0;                       ///< > 0: pack consecutive units (v4)
  PackMode pack_mode = PackMode::Split;     ///< with pack_ms > 0
};

/// PTS offset of frame n (90 kHz ticks, rounded to the nearest tick).
std::int64_t frame_pts_offset(std::size_t frame, std::uint32_t rate_num, std::uint32_t rate_den);

/// The units to carry: the header unit interleaved at its cadence, every access
/// unit with the PTS of its first frame, packed when the rules say so.
/// `access_units[i]` starts at frame `first_frame[i]` (non-decreasing).
/// (Taken by value: a caller that moves them in saves a copy of every unit.)
std::vector<MotionUnit> carry_units(std::span<const std::uint8_t> header_unit,
                                    std::vector<std::vector<std::uint8_t>> access_units,
                                    const std::vector<std::size_t>& first_frame, const CarriageRules& rules);

/// Packs consecutive units into PES (docs/format/ts-carriage.md §1.1): each
/// PES holds units due at most `max_delay_ms` after its first, and where to
/// cut is chosen to need the fewest TS packets in all (on a tie, the fewest
/// PES); a stream header starts a PES.
void pack_units(std::vector<MotionUnit>& units, double max_delay_ms);

/// Split packing (docs/format/ts-carriage.md §1.2): the units, back to back,
/// are cut into PES of split payloads. Each PES takes bytes of units due at
/// most `max_delay_ms` after the first unit it has a byte of, as many as fill
/// whole TS packets (the largest number that they fill), or, when they fill
/// none, all of them (through LiveSplitWindow, as the live mux cuts). Each PES:
/// pts_offset_90k of the first unit it has a byte of, the PTS of the first
/// unit starting in it pes_pts_delta_90k later, random_access when a stream
/// header (a random_access unit) starts in it, aligned false.
void pack_units_split(std::vector<MotionUnit>& units, double max_delay_ms);

/// One unit of the live packer's window: its payload bytes, and whether it
/// is a stream header (0 frames; it starts a PES and stays with the access unit after it).
struct PackItem {
  std::size_t bytes = 0;
  bool header = false;
};

/// The live packer's cut (docs/format/ts-carriage.md §1.1, where to cut live), made when the
/// window holds `max_frames` access units or its first unit is due: how many
/// of the window's first units the next PES takes. Of the prefixes allowed (at
/// most `max_frames` access units and kMaxPackedPayload bytes, a header not
/// without its access unit), the one that wastes the fewest bytes of TS payload
/// per frame in its last packet; on a tie the longer. At least 1.
std::size_t live_pack_take(std::span<const PackItem> window, std::size_t max_frames);

/// Access units one PES may hold within `max_delay_ms` of packing: the k-th
/// is presented k frames after the first (4 at 25 fps and 120 ms). At least 1.
std::size_t live_pack_max_frames(double max_delay_ms, std::uint32_t rate_num, std::uint32_t rate_den);

/// The live packer's window: units wait in it until the caller cuts (when
/// full(), when its first unit is due, before a stream header, at the end),
/// and cut() takes the prefix live_pack_take() chooses as one PES payload.
/// The live mux and pack_units_live() both pack through it.
class LivePackWindow {
 public:
  struct Unit {
    std::vector<std::uint8_t> payload;
    std::int64_t time = 0;  ///< the caller's stamp (the PES gets its first unit's)
    bool header = false;    ///< a stream header: 0 frames
    bool random_access = false;
  };
  struct Pes {
    std::vector<std::uint8_t> payload;  ///< the units, back to back
    std::int64_t time = 0;              ///< of its first unit
    bool random_access = false;         ///< of its first unit
    std::size_t units = 0, frames = 0;
  };
  explicit LivePackWindow(std::size_t max_frames = 1) { set_max_frames(max_frames); }
  void set_max_frames(std::size_t n) { max_frames_ = std::max<std::size_t>(n, 1); }
  bool empty() const { return units_.empty(); }
  /// It holds all the access units a PES may, or more bytes than one may.
  bool full() const { return frames_ >= max_frames_ || bytes_ > kMaxPackedPayload; }
  std::int64_t front_time() const { return units_.front().time; }  ///< not when empty()
  void push(Unit u);
  Pes cut();  ///< not when empty()

 private:
  std::deque<Unit> units_;
  std::vector<PackItem> items_;  // units_ as live_pack_take() sees them (kept: no allocation a cut)
  std::size_t frames_ = 0, bytes_ = 0, max_frames_ = 1;
};

/// The live packer of split payloads (docs/format/ts-carriage.md §1.2): the
/// units, back to back, wait in it; the caller cuts when the first unit with a
/// byte waiting is `pack` old, when a unit arrives that is due more than `pack`
/// after it, when bytes() reach kMaxSplitStreamBytes, and at the end. A cut
/// takes the bytes that fill the most whole TS packets, or all of them when
/// they fill none: the cuts of pack_units_split, made as the units arrive.
class LiveSplitWindow {
 public:
  struct Unit {
    std::vector<std::uint8_t> payload;
    std::int64_t time = 0;  ///< the caller's stamp
    bool header = false;    ///< a stream header: 0 frames
  };
  struct Pes {
    std::vector<std::uint8_t> payload;  ///< a split payload
    std::int64_t first_time = 0;        ///< stamp of the first unit with a byte in it
    bool continues = false;             ///< it begins inside a unit an earlier PES began
    bool starts = false;                ///< a unit starts in it ...
    std::int64_t start_time = 0;        ///< ... with this stamp
    bool random_access = false;         ///< a stream header starts in it
    std::size_t frames = 0;             ///< access units that start in it
    /// It ends inside a unit that started in it, after this many access units.
    std::optional<std::size_t> unfinished_after;
  };
  bool empty() const { return units_.empty(); }
  std::size_t bytes() const { return bytes_; }
  std::int64_t front_time() const { return units_.front().time; }  ///< not when empty()
  void push(Unit u);
  Pes cut();  ///< not when empty()

 private:
  std::deque<Unit> units_;
  std::size_t sent_ = 0;  // bytes of the front unit already cut
  std::size_t bytes_ = 0;
};

/// Packs units as the live mux does when they arrive at their PTS (each unit
/// joins the window at its time; the window is cut when full, when its first
/// unit is `max_delay_ms` old, or before a header): what `signts bitrate
/// --stream --live` predicts for `signts mux udp://... --motion udp://...`.
/// Split payloads: the cuts of pack_units_split, which the live mux makes too.
void pack_units_live(std::vector<MotionUnit>& units, double max_delay_ms, std::uint32_t rate_num,
                     std::uint32_t rate_den, PackMode mode = PackMode::Split);

/// The maximum_bitrate_descriptor value for these units: the peak 1 s TS rate
/// of the mux's schedule (predict_motion_cost), in the descriptor's 400 bit/s
/// unit rounded up. Errors: InvalidArgument (no units, a unit over one PES).
core::Result<double> announced_bitrate(std::span<const MotionUnit> units);

}  // namespace signts::ts
