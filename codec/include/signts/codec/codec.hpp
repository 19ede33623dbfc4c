// SPDX-License-Identifier: MIT
#pragma once
// Encoder and decoder interfaces shared by every codec. The codec produces
// access units and a frame rate; it knows nothing about TS or UDP.
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "signts/codec/clip.hpp"
#include "signts/codec/stream.hpp"
#include "signts/core/result.hpp"

namespace signts::codec {

using AccessUnit = std::vector<std::uint8_t>;

struct EncoderConfig {
  CodecId codec = CodecId::V1;
  /// v2/v3: quaternion components whose standard deviation is below this are not sent.
  float stddev_threshold = 0.02f;
  /// v2/v3: |value| below this is coded as 0.0 ('00').
  float zero_interval = 0.1f;
  /// v2/v3: value above this is coded as 1.0 ('010'), below its negative as -1.0 ('011').
  float one_interval = 0.9f;
  /// v2/v3: tables to put in the header. Empty: computed from the clip given to create_encoder().
  std::vector<CodecTable> tables;
  bool tables_trained = false;  ///< `tables` came from `signts train`
  /// v4: object-space tolerance at fingertips, shell vertices and face points, mm.
  float max_error_mm = 1.0f;
  /// v4: a rate target in kbit/s (elementary stream, headers included); 0 = use max_error_mm.
  /// resolve_rate_target() turns it into a tolerance.
  float target_kbps = 0;
  /// v4: frames between key frames; 0 = one second of frames.
  int key_interval = 0;
  /// v4: the syntax revision to write (docs/format/v4.md §2.2): 0 = the newest
  /// (kV4Revision, 4); 3 = every context starting at 1/2, for decoders that
  /// predate revision 4's trained initial probabilities.
  int v4_revision = 0;

  /// Ranges and combinations; InvalidConfig with a reason.
  core::Result<void> validate() const;
};

class Encoder {
 public:
  virtual ~Encoder() = default;
  /// The stream header to send before (and repeat among) the access units.
  const StreamHeader& header() const { return header_; }
  /// Encodes one frame (local bone values). Appends zero or more complete
  /// access units to `out` (v3 emits one every 8 frames). Deterministic.
  virtual void encode(const Frame& frame, std::vector<AccessUnit>& out) = 0;
  /// Emits what is buffered (the last, shorter v3 group).
  virtual void flush(std::vector<AccessUnit>& /*out*/) {}
  /// Frames of algorithmic delay (0 for intra codecs, 7 for v3 groups of 8).
  virtual int delay_frames() const { return 0; }

 protected:
  explicit Encoder(StreamHeader header) : header_(std::move(header)) {}
  StreamHeader header_;
};

/// Where the bits of the access units go, for a codec that can tell (v4): the
/// ideal code length (-log2 p) of the symbols coded for each group's bones and
/// its group flag, and everything else in the units (frame flags, validity
/// flags, the coder's termination and byte rounding, units not decoded). The
/// parts add up to the units' bytes x 8.
struct BitAccount {
  std::array<double, kGroupCount> group_bits{};
  double frame_bits = 0;
  std::size_t units = 0;  ///< access units counted
};

class Decoder {
 public:
  virtual ~Decoder() = default;
  const StreamHeader& header() const { return header_; }
  /// Decodes one access unit and appends its frames to `out`. Never reads
  /// outside `au`; malformed input gives an Error (byte offset within the AU)
  /// and leaves `out` as it was.
  virtual core::Result<void> decode(core::ByteSpan au, std::vector<Frame>& out) = 0;
  /// Whether one access unit decodes, with the error decode() would give, and
  /// how many frames it carries, for a caller that only copies the units
  /// (`signts demux --es`). The decoder's state moves on as with decode().
  /// The default decodes; a codec may tell without reconstructing the frames (v1).
  virtual core::Result<std::size_t> check(core::ByteSpan au);
  /// Adds where the bits of every unit decode() reads from now on go to
  /// `*account` (nullptr: stop). False, and nothing counted, for a codec that
  /// cannot tell (v1-v3: fixed or table codes, not split by group here).
  virtual bool account_bits(BitAccount* account) {
    (void)account;
    return false;
  }
  /// Access units decode() took that depend on one this decoder never had (a
  /// unit lost from a v4 stream, docs/format/v4.md §7): each gave the last pose
  /// again. 0 for codecs whose units stand alone (v1-v3).
  virtual std::size_t held_units() const { return 0; }

 protected:
  explicit Decoder(StreamHeader header) : header_(std::move(header)) {}
  StreamHeader header_;
};

/// An encoder for `clip`'s skeleton and frame rate. For v2/v3 with no tables
/// in `config`, the tables are computed from the clip's frames.
core::Result<std::unique_ptr<Encoder>> create_encoder(const Clip& clip, const EncoderConfig& config);
/// A decoder for a parsed stream header. Errors: Unsupported, BadValue (tables).
core::Result<std::unique_ptr<Decoder>> create_decoder(const StreamHeader& header);

/// Frames an access unit carries, read from its syntax without decoding it
/// (v3: its frame_count field; otherwise frames_per_au). 0 for an empty v3 unit.
std::size_t frames_in_access_unit(const StreamHeader& header, core::ByteSpan au);

/// For a v4 config with a rate target: the config with the largest precision
/// (smallest max_error_mm, searched by bisection over whole-clip encodes) whose
/// stream, headers included, stays within target_kbps. Other configs unchanged.
core::Result<EncoderConfig> resolve_rate_target(const Clip& clip, const EncoderConfig& config);

/// Frames between repeated stream headers: v4 repeats it before every key
/// frame; the other codecs once per second of frames (rounded up).
std::size_t header_interval_frames(const StreamHeader& header);

/// Encodes a whole clip into a stream (.sgn bytes): a header, then access units,
/// with the header repeated before every access unit that starts a new second.
struct EncodedStream {
  StreamHeader header;
  std::vector<AccessUnit> units;         ///< access units in order
  std::vector<std::size_t> first_frame;  ///< index of each unit's first frame
};
/// A v4 rate target is resolved first (resolve_rate_target()).
core::Result<EncodedStream> encode_clip(const Clip& clip, const EncoderConfig& config);
/// Stream-header and access-unit payload bytes of serialize_stream(s, interval)
/// without the unit framing: the elementary-stream size, headers included.
std::size_t stream_payload_bytes(const EncodedStream& s, std::size_t header_interval_frames);
/// Serialises to .sgn bytes: header unit, then AU units, the header unit
/// repeated at least once a second of frames (`header_interval_frames`, 0 = once).
std::vector<std::uint8_t> serialize_stream(const EncodedStream& s, std::size_t header_interval_frames);

/// Decodes .sgn bytes (any units, headers anywhere; AUs before the first header
/// are skipped and counted). Frames have all groups valid.
struct DecodedStream {
  StreamHeader header;
  std::vector<Frame> frames;
  std::size_t headers = 0;       ///< stream header units seen
  std::size_t access_units = 0;  ///< access units decoded
  std::size_t skipped_before_header = 0;
  std::size_t au_bytes = 0;  ///< total access-unit payload bytes
  /// Units that depend on one missing from the stream (v4, §7): the last pose
  /// held in their frames, in `gaps` runs, the first at access unit `first_held`.
  std::size_t held_units = 0, gaps = 0, first_held = 0;
};
core::Result<DecodedStream> decode_stream(core::ByteSpan sgn);
/// A clip with the decoded frames and the header's skeleton constants.
Clip clip_from_stream(const DecodedStream& d);

}  // namespace signts::codec
