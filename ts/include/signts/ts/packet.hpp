// SPDX-License-Identifier: MIT
#pragma once
// TS packet layer: a validated read-only view and an owning 188-byte packet
// with a builder for the write side (ISO/IEC 13818-1 §2.4.3.2, §2.4.3.4).
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <span>
#include <string>

#include "signts/core/result.hpp"
#include "signts/ts/clock.hpp"

namespace signts::ts {

/// "0x0102", as every message names a PID.
inline std::string hex_pid(std::uint16_t pid) {
  char b[8];
  std::snprintf(b, sizeof b, "0x%04X", static_cast<unsigned>(pid));
  return b;
}

inline constexpr std::size_t kPacketSize = 188;
inline constexpr std::size_t kHeaderSize = 4;
inline constexpr std::size_t kMaxPayload = kPacketSize - kHeaderSize;  ///< 184
inline constexpr std::uint8_t kSyncByte = 0x47;
inline constexpr std::uint16_t kPatPid = 0x0000;
inline constexpr std::uint16_t kNullPid = 0x1FFF;
inline constexpr std::uint16_t kMaxPid = 0x1FFF;

/// PID straight from raw packet bytes (no validation beyond the size; 13 bits).
inline std::uint16_t raw_pid(std::span<const std::uint8_t, kPacketSize> b) {
  return static_cast<std::uint16_t>(((b[1] & 0x1F) << 8) | b[2]);
}

/// program_clock_reference_base (33 bits, 90 kHz) of a packet whose
/// adaptation field is known to hold a PCR (PCR_flag set, length >= 7).
inline std::int64_t pcr_base_at(std::span<const std::uint8_t, kPacketSize> b) {
  return (std::int64_t{b[6]} << 25) | (std::int64_t{b[7]} << 17) | (std::int64_t{b[8]} << 9) |
         (std::int64_t{b[9]} << 1) | (b[10] >> 7);
}
/// The PCR base straight from raw packet bytes, for a loop that does not parse
/// every packet (no validation beyond the adaptation field holding a PCR).
inline std::optional<std::int64_t> raw_pcr_base(std::span<const std::uint8_t, kPacketSize> b) {
  if ((b[3] & 0x20) == 0 || b[4] < 7 || (b[5] & 0x10) == 0) return std::nullopt;
  return pcr_base_at(b);
}

/// Non-owning, validated view of one 188-byte TS packet (the buffer must
/// outlive the view). parse() checks the sync byte, that
/// adaptation_field_control is not the reserved 00, and the
/// adaptation_field_length bounds (<= 182 with payload, <= 183 without) and
/// that a flagged PCR fits, so every accessor below is total.
class PacketView {
 public:
  /// Errors: Truncated (< 188 bytes), BadSyncByte, BadAdaptationField.
  static core::Result<PacketView> parse(std::span<const std::uint8_t> bytes);

  std::uint16_t pid() const { return raw_pid(b_); }                ///< PID, 13 bits
  bool pusi() const { return (b_[1] & 0x40) != 0; }                ///< payload_unit_start_indicator
  bool transport_error() const { return (b_[1] & 0x80) != 0; }     ///< transport_error_indicator
  bool transport_priority() const { return (b_[1] & 0x20) != 0; }  ///< transport_priority
  std::uint8_t scrambling() const { return (b_[3] >> 6) & 0x03; }  ///< transport_scrambling_control, 2 bits
  std::uint8_t adaptation_field_control() const { return (b_[3] >> 4) & 0x03; }  ///< 2 bits
  std::uint8_t cc() const { return b_[3] & 0x0F; }  ///< continuity_counter, 4 bits
  bool has_adaptation_field() const { return (b_[3] & 0x20) != 0; }
  bool has_payload() const { return (b_[3] & 0x10) != 0; }
  /// adaptation_field_length (8 bits), 0 when there is no adaptation field.
  std::uint8_t adaptation_field_length() const { return has_adaptation_field() ? b_[4] : 0; }
  bool discontinuity_indicator() const { return af_flags() & 0x80; }  ///< 1 bit in the AF
  bool random_access_indicator() const { return af_flags() & 0x40; }  ///< 1 bit in the AF
  /// program_clock_reference (33-bit base x 300 + 9-bit extension) when PCR_flag is set.
  std::optional<Pcr27M> pcr() const;
  /// Payload bytes after the header and adaptation field (empty when there is none).
  std::span<const std::uint8_t> payload() const {
    return has_payload() ? std::span<const std::uint8_t>(b_).subspan(payload_offset_)
                         : std::span<const std::uint8_t>{};
  }
  std::span<const std::uint8_t, kPacketSize> bytes() const { return b_; }

 private:
  PacketView(std::span<const std::uint8_t, kPacketSize> b, std::uint8_t payload_offset)
      : b_(b), payload_offset_(payload_offset) {}
  std::uint8_t af_flags() const { return adaptation_field_length() > 0 ? b_[5] : 0; }
  std::span<const std::uint8_t, kPacketSize> b_;
  std::uint8_t payload_offset_;  // 4 + (AF ? 1 + adaptation_field_length : 0), <= 188
};

/// Owning 188-byte packet for the write side (value semantics).
struct Packet {
  std::array<std::uint8_t, kPacketSize> bytes{};
  std::span<const std::uint8_t, kPacketSize> span() const { return bytes; }
  bool operator==(const Packet&) const = default;
};

/// What the builder writes besides the payload.
struct PacketFields {
  std::uint16_t pid = kNullPid;
  bool pusi = false;
  std::uint8_t cc = 0;         ///< 4 bits
  std::optional<Pcr27M> pcr;   ///< adds an adaptation field with PCR_flag
  bool discontinuity = false;  ///< discontinuity_indicator
  bool random_access = false;  ///< random_access_indicator
};

/// How the builder fills a packet whose payload is shorter than the room left.
enum class Fill : std::uint8_t {
  AdaptationStuffing,  ///< grow the adaptation field with 0xFF (PES; 13818-1 §2.4.3.5)
  PayloadStuffing,     ///< pad the payload with 0xFF (PSI sections; §2.4.4)
};

/// Builds one packet carrying the first bytes of `payload` (as many as fit).
/// Sets `taken` to the number of payload bytes used. With an empty payload and
/// AdaptationStuffing the packet is adaptation-field only (afc 10).
Packet build_packet(const PacketFields& fields, std::span<const std::uint8_t> payload, std::size_t& taken,
                    Fill fill = Fill::AdaptationStuffing);

/// A null packet (PID 0x1FFF, payload all 0xFF, CC 0).
Packet null_packet();

}  // namespace signts::ts
