// SPDX-License-Identifier: MIT
#pragma once
// Our value types for the PAT and PMT (ISO/IEC 13818-1 §2.4.4.3, §2.4.4.8),
// decoded and generated through libdvbpsi behind this header (no libdvbpsi
// type appears here). Descriptors are kept as raw bytes, so unknown ones
// survive a decode -> generate round trip byte for byte.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "signts/core/result.hpp"

namespace signts::ts {

/// One descriptor: tag and payload (without the tag and length bytes).
struct Descriptor {
  std::uint8_t tag = 0;
  std::vector<std::uint8_t> data;  ///< at most 255 bytes
  bool operator==(const Descriptor&) const = default;
};

struct PatProgram {
  std::uint16_t program_number = 0;  ///< 0 = network_PID (NIT)
  std::uint16_t pid = 0;             ///< program_map_PID or network_PID
  bool operator==(const PatProgram&) const = default;
};

struct PatTable {
  std::uint16_t transport_stream_id = 0;
  std::uint8_t version = 0;  ///< 5 bits
  bool current_next = true;
  std::vector<PatProgram> programs;
  bool operator==(const PatTable&) const = default;
};

struct PmtStream {
  std::uint8_t stream_type = 0;
  std::uint16_t pid = 0;  ///< elementary_PID
  std::vector<Descriptor> descriptors;
  bool operator==(const PmtStream&) const = default;
};

struct PmtTable {
  std::uint16_t program_number = 0;
  std::uint8_t version = 0;  ///< 5 bits
  bool current_next = true;
  std::uint16_t pcr_pid = 0x1FFF;
  std::vector<Descriptor> descriptors;  ///< program_info loop
  std::vector<PmtStream> streams;
  bool operator==(const PmtTable&) const = default;
  const PmtStream* find_stream(std::uint16_t pid) const;
};

/// Decodes one complete PAT section (table_id 0x00, CRC checked first).
/// Errors: BadSection, CrcMismatch.
core::Result<PatTable> decode_pat(std::span<const std::uint8_t> section);
/// Decodes one complete PMT section (table_id 0x02). Errors: BadSection, CrcMismatch.
core::Result<PmtTable> decode_pmt(std::span<const std::uint8_t> section);

/// One PAT section with CRC. Errors: SectionTooLong.
core::Result<std::vector<std::uint8_t>> generate_pat(const PatTable& pat);
/// One PMT section with CRC, descriptors byte for byte. Errors:
/// SectionTooLong when the table needs more than one 1024-byte section,
/// InvalidArgument for a descriptor over 255 bytes.
core::Result<std::vector<std::uint8_t>> generate_pmt(const PmtTable& pmt);
/// Size in bytes of the PMT section `pmt` would generate.
std::size_t pmt_section_size(const PmtTable& pmt);

// ---- Descriptors we read and write (§2.6) --------------------------------

inline constexpr std::uint8_t kRegistrationTag = 0x05;    ///< registration_descriptor, §2.6.8
inline constexpr std::uint8_t kMaxBitrateTag = 0x0E;      ///< maximum_bitrate_descriptor, §2.6.26
inline constexpr std::uint8_t kIso639LanguageTag = 0x0A;  ///< ISO_639_language_descriptor
/// Our format_identifier 'SGNT'. NOT registered with the SMPTE-RA: a private
/// value documented in docs/format/ts-carriage.md.
inline constexpr std::uint32_t kMotionFormatId = 0x53474E54;
inline constexpr std::uint8_t kStreamTypePrivatePes = 0x06;  ///< PES packets containing private data

/// registration_descriptor with `format_identifier` (32 bits, big endian).
Descriptor make_registration_descriptor(std::uint32_t format_identifier);
/// maximum_bitrate_descriptor: '11' reserved + 22-bit rate in units of 50 bytes/s, rounded up.
Descriptor make_max_bitrate_descriptor(double bitrate_bps);
/// The format_identifier of the first registration_descriptor, if any.
std::optional<std::uint32_t> registration_format(const std::vector<Descriptor>& descriptors);
/// The rate of a maximum_bitrate_descriptor in bit/s, if any.
std::optional<double> max_bitrate_bps(const std::vector<Descriptor>& descriptors);

/// Coarse kind of an elementary stream, from stream_type and descriptors.
enum class StreamKind : std::uint8_t { Video, Audio, Subtitle, Data, Motion, Other };
StreamKind classify_stream(const PmtStream& es);
std::string_view to_string(StreamKind kind);

}  // namespace signts::ts
