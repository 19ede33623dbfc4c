// SPDX-License-Identifier: MIT
#pragma once
// The live datagram syntax (docs/format/udp.md, normative).
//
// READ ME FIRST: a datagram is a 7-byte header (9 with a fragment pair) and
// one stream unit() of docs/format/stream.md, or one fragment of one. Sequence
// and frame numbers travel modulo 2^16; the receiver unwraps them (unwrap16).
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "signts/core/bytes.hpp"
#include "signts/core/result.hpp"

namespace signts::live {

inline constexpr std::size_t kMaxDatagram = 512;       ///< docs/format/udp.md §1.1
inline constexpr std::uint8_t kSyncByte = 0xB5;        ///< sync_byte
inline constexpr std::uint8_t kLiveVersion = 1;        ///< live_version
inline constexpr std::size_t kHeaderSize = 7;          ///< without a fragment pair
inline constexpr std::size_t kFragmentHeaderSize = 9;  ///< with fragment_index, fragment_count
inline constexpr std::size_t kMaxWholeUnit = kMaxDatagram - kHeaderSize;                ///< 505
inline constexpr std::size_t kMaxFragmentPayload = kMaxDatagram - kFragmentHeaderSize;  ///< 503
inline constexpr std::size_t kMaxFragments = 255;

/// The fields of live_datagram() before the payload.
struct DatagramHeader {
  std::uint8_t session_id = 0;
  std::uint16_t sequence = 0;      ///< sequence_number, mod 2^16
  std::uint16_t frame_number = 0;  ///< frame_number, mod 2^16
  bool fragmented = false;
  std::uint8_t fragment_index = 0;
  std::uint8_t fragment_count = 0;
  bool operator==(const DatagramHeader&) const = default;
};

/// A parsed datagram; `payload` points into the caller's buffer (must outlive it).
struct DatagramView {
  DatagramHeader header;
  core::ByteSpan payload;
};

/// Appends the 7- or 9-byte datagram header (docs/format/udp.md §2).
void write_datagram_header(std::vector<std::uint8_t>& out, const DatagramHeader& h);
/// Parses a datagram. Errors: Truncated (shorter than header + 1), BadMagic
/// (sync_byte), UnsupportedVersion, BadCount (fragment pair), BadValue (over
/// 512 bytes). Whether a whole payload is one unit is checked by the receiver.
core::Result<DatagramView> parse_datagram(core::ByteSpan bytes);

/// Splits one unit (unit header included) into the datagrams that carry it:
/// one datagram when it fits 505 bytes, else 503-byte fragments. Sequence
/// numbers start at `first_sequence`; returns the datagrams in sending order.
/// Asserts the unit is at most 255 fragments (every stream unit is).
std::vector<std::vector<std::uint8_t>> packetize_unit(core::ByteSpan unit, std::uint8_t session_id,
                                                      std::uint16_t first_sequence,
                                                      std::uint16_t frame_number);

/// Unwraps a 16-bit counter to the 64-bit value nearest to `reference`.
std::int64_t unwrap16(std::uint16_t value, std::int64_t reference);

}  // namespace signts::live
