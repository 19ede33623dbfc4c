// SPDX-License-Identifier: MIT
#pragma once
// A lenient, streaming decoder for broadcast reception: it takes the payloads
// a carrier delivers (PES payloads, UDP datagrams), waits for the first stream
// header, follows header changes, and drops what is damaged (counted) instead
// of stopping. Constant memory. decode_stream() is the strict file variant.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "signts/codec/codec.hpp"

namespace signts::codec {

struct StreamDecoderStats {
  std::size_t payloads = 0;               ///< carrier payloads pushed
  std::size_t headers = 0;                ///< stream header units seen
  std::size_t decoder_changes = 0;        ///< headers that (re)configured the decoder
  std::size_t access_units = 0;           ///< decoded
  std::size_t frames = 0;                 ///< produced
  std::size_t skipped_before_header = 0;  ///< access units before any usable header
  std::size_t damaged_units = 0;          ///< access units that failed to decode
  std::size_t bad_headers = 0;            ///< stream headers that failed to parse
  std::size_t bad_framing = 0;            ///< payloads whose unit framing is broken
  /// Access units that depend on one the decoder never had (a v4 unit lost,
  /// docs/format/v4.md §7): the codec gives the last pose again for each. Not
  /// among access_units and frames when drop_held() is on.
  std::size_t held_units = 0;
  std::string first_problem;  ///< the first damage seen, for reports
};

class StreamDecoder {
 public:
  /// Feeds one payload of whole units. `pts_90k` is the presentation time of
  /// its first access unit; the k-th frame of an access unit gets
  /// pts + k / fps. Decoded frames are appended to `out`.
  void push(core::ByteSpan payload, std::optional<std::int64_t> pts_90k, std::vector<Frame>& out);
  /// Feeds a payload whose first unit follows the last access unit fed before
  /// (a unit a split PES left unfinished, docs/format/ts-carriage.md §1.2): its
  /// frames are timed on from there (no time when the payload before had none).
  void push_continued(core::ByteSpan payload, std::vector<Frame>& out);
  /// Feeds a payload as push() does, with the same stats, without making the
  /// frames (Decoder::check): for a caller that only copies the units.
  void check(core::ByteSpan payload);
  /// On: the frames of held units (see StreamDecoderStats::held_units) are not
  /// given out, for a caller that keeps what was decoded (demux -o writes no
  /// invented frames; a join's held units would even repeat the previous
  /// recording's last pose). Off (the default): they are, for a display that
  /// holds the avatar. Their PTS are skipped either way.
  void drop_held(bool on) { drop_held_ = on; }
  bool drops_held() const { return drop_held_; }
  /// The current stream header, or null before the first one.
  const StreamHeader* header() const { return decoder_ ? &decoder_->header() : nullptr; }
  const StreamDecoderStats& stats() const { return stats_; }

 private:
  void take_header(core::ByteSpan payload);
  void feed(core::ByteSpan payload, std::optional<std::int64_t> pts_90k, std::vector<Frame>* out);
  void take_access_unit(core::ByteSpan payload, std::optional<std::int64_t> pts_90k, std::vector<Frame>* out);
  void note(const std::string& problem);
  std::unique_ptr<Decoder> decoder_;
  std::vector<std::uint8_t> header_bytes_;
  std::optional<std::int64_t> next_pts_;  // of the access unit after the last one fed
  StreamDecoderStats stats_;
  bool drop_held_ = false;
  // Damaged units since the last one that decoded: when the next header brings
  // another codec (recordings joined mid-way), they were the new stream's
  // units before its header, not damage (counted as skipped_before_header).
  std::size_t damaged_run_ = 0;
  std::string problem_before_run_;
};

}  // namespace signts::codec
