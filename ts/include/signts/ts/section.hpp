// SPDX-License-Identifier: MIT
#pragma once
// PSI sections in TS packets (ISO/IEC 13818-1 §2.4.4): pointer_field,
// sections spanning packets, several sections in one packet, 0xFF stuffing.
#include <cstdint>
#include <span>
#include <vector>

#include "signts/ts/continuity.hpp"
#include "signts/ts/packet.hpp"

namespace signts::ts {

inline constexpr std::size_t kMaxPsiSectionSize = 1024;      ///< section_length <= 1021 (PAT, CAT, PMT)
inline constexpr std::size_t kMaxPrivateSectionSize = 4096;  ///< section_length <= 4093

/// One complete section (header to CRC_32 included) as reassembled.
struct Section {
  std::vector<std::uint8_t> bytes;
  std::uint64_t first_packet_index = 0;  ///< packet holding its first byte
  /// Rebuilt by majority vote from damaged copies (SectionAssembler), CRC verified.
  bool repaired = false;
  std::uint8_t table_id() const { return bytes[0]; }
  bool syntax_indicator() const { return (bytes[1] & 0x80) != 0; }
  /// table_id_extension (program_number for a PMT, transport_stream_id for a PAT); long form only.
  std::uint16_t table_id_extension() const {
    return syntax_indicator() && bytes.size() >= 8 ? static_cast<std::uint16_t>((bytes[3] << 8) | bytes[4])
                                                   : 0;
  }
  std::uint8_t version() const { return bytes.size() >= 8 ? (bytes[5] >> 1) & 0x1F : 0; }
};

/// Reads section_length (12 bits) from the first 3 bytes. Precondition: size >= 3.
inline std::size_t section_length_field(std::span<const std::uint8_t> b) {
  return static_cast<std::size_t>(((b[1] & 0x0F) << 8) | b[2]);
}

/// Checks a complete long-form section: length field against the buffer, the
/// 1021/4093 limits and the CRC_32. Errors: Truncated, BadSection, CrcMismatch.
core::Result<void> validate_section(std::span<const std::uint8_t> section);

/// Counters of what the assembler saw and dropped.
struct SectionAssemblerStats {
  std::uint64_t sections = 0;
  std::uint64_t crc_errors = 0;
  std::uint64_t bad_sections = 0;  ///< impossible length or pointer_field
  std::uint64_t dropped = 0;       ///< partial sections lost to CC errors or damaged packets
  std::uint64_t repaired = 0;      ///< sections rebuilt from damaged copies (see SectionAssembler)
};

/// Rebuilds sections from the TS packets of one PID. Sections with a bad CRC
/// or length are counted and dropped, never returned as they are.
///
/// Repair of damaged repetitions: a capture with bit errors (a weak satellite
/// or terrestrial signal) can damage every copy of a table, each in other
/// bytes. The assembler keeps the last kRepairCopies long-form sections that
/// failed their CRC; once kRepairMinCopies of them have the same length, it
/// takes the byte-wise majority of those copies and returns it, marked
/// `repaired`, when that majority passes the CRC_32 (so a wrong repair is as
/// unlikely as an undetected CRC error). Copies are forgotten once a good
/// section arrives.
class SectionAssembler {
 public:
  static constexpr std::size_t kRepairCopies = 7;
  static constexpr std::size_t kRepairMinCopies = 3;

 public:
  void feed(const PacketView& packet, std::uint64_t packet_index, CcStatus cc, std::vector<Section>& out);
  const SectionAssemblerStats& stats() const { return stats_; }

 private:
  bool consume(std::span<const std::uint8_t>& data, std::vector<Section>& out);  // false: give up on packet
  void complete(std::vector<Section>& out);
  void drop();
  bool repair(std::vector<Section>& out);  // true: a majority of the damaged copies passed the CRC

  std::vector<std::uint8_t> buf_;
  bool active_ = false;
  std::uint64_t first_index_ = 0;
  std::uint64_t index_ = 0;
  std::vector<std::vector<std::uint8_t>> damaged_;  // last sections that failed their CRC, oldest first
  SectionAssemblerStats stats_;
};

/// Puts sections into TS packets of one PID: PUSI and pointer_field 0 on the
/// first packet of each section, 0xFF payload fill after its end, CC kept
/// across calls.
class SectionPacketizer {
 public:
  explicit SectionPacketizer(std::uint16_t pid, std::uint8_t first_cc = 0)
      : pid_(pid), cc_(first_cc & 0x0F) {}
  void packetize(std::span<const std::uint8_t> section, std::vector<Packet>& out);
  std::uint8_t next_cc() const { return cc_; }
  void set_next_cc(std::uint8_t cc) { cc_ = cc & 0x0F; }

 private:
  std::uint16_t pid_;
  std::uint8_t cc_;
};

/// Packets one section needs: ceil((1 + size) / 184).
inline std::size_t section_packet_count(std::size_t section_size) {
  return (1 + section_size + kMaxPayload - 1) / kMaxPayload;
}

}  // namespace signts::ts
