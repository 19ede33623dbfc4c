// SPDX-License-Identifier: MIT
#pragma once
// The motion stream format (docs/format/stream.md, normative).
//
// READ ME FIRST: a stream is a sequence of units. A unit is
//   unit_type u8, unit_length u16 (big-endian), unit_payload[unit_length].
// A stream header unit (type 1) carries everything a decoder needs; an access
// unit (type 2) carries one codec access unit (v1: exactly one 500-byte frame).
// The same units travel in .sgn files, in PES payloads and in UDP datagrams.
// A decoder may join at any stream header; headers repeat mid-stream.
#include <cstdint>
#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "signts/codec/clip.hpp"
#include "signts/core/bytes.hpp"
#include "signts/core/result.hpp"

namespace signts::codec {

/// Codec identifiers, serialised in the stream header. Never renumbered.
enum class CodecId : std::uint8_t { V1 = 1, V2 = 2, V3 = 3, V4 = 4 };
/// "v1" .. "v4"; parse_codec_id() is the inverse.
std::string codec_name(CodecId id);
std::optional<CodecId> parse_codec_id(const std::string& name);

enum class UnitType : std::uint8_t { StreamHeader = 1, AccessUnit = 2 };

inline constexpr char kStreamMagic[5] = "SGNT";
inline constexpr std::size_t kUnitHeaderSize = 3;
/// True when `bytes` are a signts stream (.sgn): a stream header unit (type 1,
/// length, 'SGNT') first, as the encoder writes it, or after up to 256 whole
/// access units (type 2, length), as a stream cut at a unit boundary, or
/// `demux --es` of a recording that starts mid-stream, begins. No other format
/// signts reads starts with a byte 1 or 2 followed by such units.
inline bool looks_like_stream(core::ByteSpan bytes) {
  std::size_t at = 0;
  for (int units = 0; units <= 256 && at + 3 <= bytes.size(); ++units) {
    const std::uint8_t type = bytes[at];
    if (type == static_cast<std::uint8_t>(UnitType::StreamHeader))
      return at + 7 <= bytes.size() &&
             std::string_view(reinterpret_cast<const char*>(bytes.data()) + at + 3, 4) == kStreamMagic;
    if (type != static_cast<std::uint8_t>(UnitType::AccessUnit)) return false;
    at += 3 + (static_cast<std::size_t>(bytes[at + 1]) << 8 | bytes[at + 2]);
  }
  return false;
}
inline constexpr std::size_t kMaxUnitPayload = 0xFFFF;

/// A codec table carried in the stream header (v2 statistics, defaults, ...).
struct CodecTable {
  std::uint8_t tag = 0;
  std::vector<std::uint8_t> data;
  bool operator==(const CodecTable&) const = default;
};

/// Header flags (stream_header.header_flags).
inline constexpr std::uint8_t kHeaderTablesTrained =
    0x01;  ///< tables from training clips, not the clip itself

/// Everything a decoder needs: codec, frame rate, skeleton constants (bone
/// lengths and joint positions that are not transmitted per frame) and tables.
struct StreamHeader {
  std::uint8_t format_version = 1;
  CodecId codec = CodecId::V1;
  std::uint8_t flags = 0;
  FrameRate rate;
  std::uint8_t frames_per_au = 1;    ///< frames carried by one access unit (v3: 8)
  std::uint8_t skeleton_id = 1;      ///< 1 = the signts-78 hierarchy
  std::vector<float> lengths;        ///< kBoneCount bone lengths, mm
  std::vector<glm::vec3> positions;  ///< kBoneCount joint positions in the parent frame, mm
  std::vector<CodecTable> tables;
  bool operator==(const StreamHeader&) const = default;

  /// Skeleton constants from a clip's skeleton (rest pose lengths and positions).
  static StreamHeader for_clip(const Clip& clip, CodecId codec);
  const CodecTable* table(std::uint8_t tag) const;
};

/// Appends table_count u(8), then { table_tag u(8), table_length u(16), table_data }
/// per table: the table list of the stream header and of tables files.
void append_table_list(std::vector<std::uint8_t>& out, const std::vector<CodecTable>& tables);

/// skeleton_delta() of a v4 header: the bones whose length or joint position
/// differs from the built-in skeleton (docs/format/stream.md §3.1).
void append_skeleton_delta(std::vector<std::uint8_t>& out, const StreamHeader& h);
/// stream_header() payload bytes, CRC included.
std::vector<std::uint8_t> write_stream_header(const StreamHeader& h);
/// Parses a stream_header() payload. Errors: Truncated, BadMagic,
/// UnsupportedVersion, BadValue (codec, rate, skeleton), BadCount, CrcMismatch;
/// byte offsets are relative to the payload start.
core::Result<StreamHeader> parse_stream_header(core::ByteSpan payload);

struct Unit {
  UnitType type;
  core::ByteSpan payload;  ///< points into the parsed buffer (must outlive the Unit)
  std::size_t offset;      ///< byte offset of the unit header in the buffer
};

/// Appends one unit (header + payload) to `out`. Asserts payload size <= 65535.
void append_unit(std::vector<std::uint8_t>& out, UnitType type, core::ByteSpan payload);
/// Splits a buffer (a .sgn file, a PES payload, a datagram) into units.
/// Errors: Truncated (a unit runs past the end), BadValue (unknown unit type),
/// with the byte offset in the buffer.
core::Result<std::vector<Unit>> split_units(core::ByteSpan data);

}  // namespace signts::codec
