// SPDX-License-Identifier: MIT
#include "signts/ts/packet.hpp"

#include <algorithm>
#include <string>

namespace signts::ts {

using core::Error;
using core::ErrorCode;
using core::Result;

namespace {
constexpr std::uint8_t kPcrFlag = 0x10;
constexpr std::uint8_t kOpcrFlag = 0x08;

// ISO/IEC 13818-1 §2.4.3.5: the optional fields that must fit inside
// adaptation_field_length. Only the ones we read are checked.
Result<void> check_adaptation_field(std::span<const std::uint8_t, kPacketSize> b, std::uint8_t af_len) {
  if (af_len == 0) return {};
  const std::uint8_t flags = b[5];
  std::size_t need = 1;              // the flags byte
  if (flags & kPcrFlag) need += 6;   // program_clock_reference 48 bits
  if (flags & kOpcrFlag) need += 6;  // original_program_clock_reference 48 bits
  if (need > af_len)
    return Error(ErrorCode::BadAdaptationField,
                 "adaptation_field_length " + std::to_string(af_len) + " too short for its flags");
  return {};
}
}  // namespace

Result<PacketView> PacketView::parse(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < kPacketSize)
    return Error(ErrorCode::Truncated, "TS packet of " + std::to_string(bytes.size()) + " bytes");
  const auto b = bytes.first<kPacketSize>();
  if (b[0] != kSyncByte) {
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02X", b[0]);
    return Error(ErrorCode::BadSyncByte, std::string("bad sync byte (") + hex + ")");
  }
  const std::uint8_t afc = (b[3] >> 4) & 0x03;  // adaptation_field_control, 2 bits
  if (afc == 0) return Error(ErrorCode::BadAdaptationField, "adaptation_field_control 00 is reserved");
  std::uint8_t offset = kHeaderSize;
  if (afc & 0x2) {
    const std::uint8_t af_len = b[4];
    // §2.4.3.5: 0..182 when a payload follows (afc 11), 183 without (afc 10).
    const std::uint8_t max_len = (afc == 0x3) ? 182 : 183;
    if (af_len > max_len)
      return Error(ErrorCode::BadAdaptationField,
                   "adaptation_field_length " + std::to_string(af_len) + " > " + std::to_string(max_len));
    SIGNTS_RETURN_IF_ERROR(check_adaptation_field(b, af_len));
    offset = static_cast<std::uint8_t>(kHeaderSize + 1 + af_len);
  }
  return PacketView(b, offset);
}

std::optional<Pcr27M> PacketView::pcr() const {
  if ((af_flags() & kPcrFlag) == 0) return std::nullopt;
  // program_clock_reference_base 33, reserved 6, program_clock_reference_extension 9
  const std::int64_t base = pcr_base_at(b_);
  const std::int64_t ext = ((b_[10] & 0x01) << 8) | b_[11];
  return Pcr27M::from_fields(base, ext);
}

namespace {
// Writes the adaptation field at p[4..]; returns its total size (1 + length).
std::size_t write_adaptation_field(std::uint8_t* p, const PacketFields& f, std::size_t af_total) {
  p[4] = static_cast<std::uint8_t>(af_total - 1);  // adaptation_field_length
  if (af_total == 1) return 1;
  std::uint8_t flags = 0;
  if (f.discontinuity) flags |= 0x80;
  if (f.random_access) flags |= 0x40;
  if (f.pcr) flags |= kPcrFlag;
  p[5] = flags;
  std::size_t at = 6;
  if (f.pcr) {
    const std::uint64_t base = static_cast<std::uint64_t>(f.pcr->base());
    const std::uint64_t ext = static_cast<std::uint64_t>(f.pcr->extension());
    p[6] = static_cast<std::uint8_t>(base >> 25);
    p[7] = static_cast<std::uint8_t>(base >> 17);
    p[8] = static_cast<std::uint8_t>(base >> 9);
    p[9] = static_cast<std::uint8_t>(base >> 1);
    p[10] = static_cast<std::uint8_t>(((base & 1) << 7) | 0x7E | (ext >> 8));  // 6 reserved bits = 1
    p[11] = static_cast<std::uint8_t>(ext);
    at = 12;
  }
  std::fill(p + at, p + 4 + af_total, std::uint8_t{0xFF});  // stuffing_byte
  return af_total;
}
}  // namespace

Packet build_packet(const PacketFields& f, std::span<const std::uint8_t> payload, std::size_t& taken,
                    Fill fill) {
  SIGNTS_ASSERT(f.pid <= kMaxPid && f.cc < 16, "PID or CC out of range");
  Packet pkt;
  std::uint8_t* p = pkt.bytes.data();
  const bool flags = f.pcr || f.discontinuity || f.random_access;
  std::size_t af_min = flags ? 2 + (f.pcr ? 6 : 0) : 0;  // length byte + flags + PCR
  std::size_t room = kMaxPayload - af_min;
  taken = std::min(room, payload.size());
  std::size_t af_total = af_min;
  if (taken < room && fill == Fill::AdaptationStuffing) af_total = kMaxPayload - taken;
  const bool has_payload = taken > 0 || fill == Fill::PayloadStuffing;
  const std::uint8_t afc = static_cast<std::uint8_t>((af_total > 0 ? 0x2 : 0) | (has_payload ? 0x1 : 0));
  p[0] = kSyncByte;
  p[1] = static_cast<std::uint8_t>((f.pusi ? 0x40 : 0) | (f.pid >> 8));
  p[2] = static_cast<std::uint8_t>(f.pid);
  p[3] = static_cast<std::uint8_t>((afc << 4) | f.cc);
  std::size_t at = kHeaderSize;
  if (af_total > 0) at += write_adaptation_field(p, f, af_total);
  std::copy_n(payload.data(), taken, p + at);
  std::fill(p + at + taken, p + kPacketSize, std::uint8_t{0xFF});
  return pkt;
}

Packet null_packet() {
  Packet pkt;
  pkt.bytes.fill(0xFF);
  pkt.bytes[0] = kSyncByte;
  pkt.bytes[1] = 0x1F;  // PID 0x1FFF
  pkt.bytes[2] = 0xFF;
  pkt.bytes[3] = 0x10;  // payload only, CC 0
  return pkt;
}

}  // namespace signts::ts
