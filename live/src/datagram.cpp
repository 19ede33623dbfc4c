// SPDX-License-Identifier: MIT
#include "signts/live/datagram.hpp"

#include "signts/core/assert.hpp"

namespace signts::live {
namespace {
using core::Error;
using core::ErrorCode;
using core::Location;
}  // namespace

// live_datagram()                          docs/format/udp.md §2
//   sync_byte u(8), live_version u(4), fragmented u(1), reserved u(3),
//   session_id u(8), sequence_number u(16), frame_number u(16),
//   if (fragmented) { fragment_index u(8), fragment_count u(8) }
void write_datagram_header(std::vector<std::uint8_t>& out, const DatagramHeader& h) {
  core::put_u8(out, kSyncByte);
  core::put_u8(out, static_cast<std::uint8_t>((kLiveVersion << 4) | (h.fragmented ? 0x08 : 0x00)));
  core::put_u8(out, h.session_id);
  core::put_u16(out, h.sequence);
  core::put_u16(out, h.frame_number);
  if (h.fragmented) {
    core::put_u8(out, h.fragment_index);
    core::put_u8(out, h.fragment_count);
  }
}

core::Result<DatagramView> parse_datagram(core::ByteSpan bytes) {
  if (bytes.size() > kMaxDatagram)
    return Error(ErrorCode::BadValue, "datagram of " + std::to_string(bytes.size()) + " bytes (at most 512)",
                 Location::at_byte(0));
  core::ByteReader r(bytes);
  DatagramView v;
  const std::uint8_t sync = r.u8();
  const std::uint8_t version_flags = r.u8();
  v.header.session_id = r.u8();
  v.header.sequence = r.u16();
  v.header.frame_number = r.u16();
  if (r.error())
    return Error(ErrorCode::Truncated,
                 "datagram of " + std::to_string(bytes.size()) + " bytes is shorter than its 7-byte header",
                 Location::at_byte(bytes.size()));
  if (sync != kSyncByte) return Error(ErrorCode::BadMagic, "sync_byte is not 0xB5", Location::at_byte(0));
  if ((version_flags >> 4) != kLiveVersion)
    return Error(ErrorCode::UnsupportedVersion, "live_version " + std::to_string(version_flags >> 4),
                 Location::at_byte(1));
  v.header.fragmented = (version_flags & 0x08) != 0;
  if (v.header.fragmented) {
    v.header.fragment_index = r.u8();
    v.header.fragment_count = r.u8();
    if (r.error()) return Error(ErrorCode::Truncated, "fragment header", Location::at_byte(bytes.size()));
    if (v.header.fragment_count < 2 || v.header.fragment_index >= v.header.fragment_count)
      return Error(ErrorCode::BadCount,
                   "fragment " + std::to_string(v.header.fragment_index) + " of " +
                       std::to_string(v.header.fragment_count),
                   Location::at_byte(kHeaderSize));
  }
  v.payload = bytes.subspan(r.position());
  if (v.payload.empty()) return Error(ErrorCode::Truncated, "empty payload", Location::at_byte(r.position()));
  return v;
}

std::vector<std::vector<std::uint8_t>> packetize_unit(core::ByteSpan unit, std::uint8_t session_id,
                                                      std::uint16_t first_sequence,
                                                      std::uint16_t frame_number) {
  std::vector<std::vector<std::uint8_t>> out;
  DatagramHeader h;
  h.session_id = session_id;
  h.frame_number = frame_number;
  h.sequence = first_sequence;
  if (unit.size() <= kMaxWholeUnit) {
    auto& d = out.emplace_back();
    write_datagram_header(d, h);
    d.insert(d.end(), unit.begin(), unit.end());
    return out;
  }
  const std::size_t count = (unit.size() + kMaxFragmentPayload - 1) / kMaxFragmentPayload;
  SIGNTS_ASSERT(count <= kMaxFragments, "a stream unit fits 255 fragments");
  h.fragmented = true;
  h.fragment_count = static_cast<std::uint8_t>(count);
  for (std::size_t i = 0; i < count; ++i) {
    h.fragment_index = static_cast<std::uint8_t>(i);
    h.sequence = static_cast<std::uint16_t>(first_sequence + i);
    auto& d = out.emplace_back();
    write_datagram_header(d, h);
    const std::size_t at = i * kMaxFragmentPayload;
    const std::size_t n = std::min(kMaxFragmentPayload, unit.size() - at);
    d.insert(d.end(), unit.begin() + static_cast<std::ptrdiff_t>(at),
             unit.begin() + static_cast<std::ptrdiff_t>(at + n));
  }
  return out;
}

std::int64_t unwrap16(std::uint16_t value, std::int64_t reference) {
  const auto diff =
      static_cast<std::int16_t>(static_cast<std::uint16_t>(value - static_cast<std::uint16_t>(reference)));
  return reference + diff;
}

}  // namespace signts::live
