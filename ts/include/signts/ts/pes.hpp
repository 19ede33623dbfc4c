// SPDX-License-Identifier: MIT
#pragma once
// PES packets (ISO/IEC 13818-1 §2.4.3.6-7): the header syntax, a packetiser
// for one access unit per PES, and an assembler that rebuilds PES from TS
// packets of one PID.
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "signts/ts/continuity.hpp"
#include "signts/ts/packet.hpp"

namespace signts::ts {

inline constexpr std::uint8_t kStreamIdPrivate1 = 0xBD;  ///< private_stream_1, Table 2-22
/// 65535 - 3 (flags, header length) - 5 (PTS): the largest payload one PES with a PTS holds.
inline constexpr std::size_t kMaxPesPayloadWithPts = 65527;

/// The PES header fields we write and read.
struct PesHeader {
  std::uint8_t stream_id = kStreamIdPrivate1;
  std::uint16_t pes_packet_length = 0;  ///< 0 = unbounded (video only)
  bool data_alignment = false;          ///< data_alignment_indicator
  std::optional<Pts90k> pts;            ///< wire value, 33 bits
  std::optional<Pts90k> dts;
  std::size_t header_size = 0;  ///< bytes before the payload (6 + 3 + PES_header_data_length)
};

/// True for stream_ids that carry the optional header (flags, PTS/DTS), §2.4.3.7.
bool has_optional_pes_header(std::uint8_t stream_id);

/// Parses the PES header at the start of `bytes`.
/// Errors: Truncated, BadPes (start code, marker bits, header length).
core::Result<PesHeader> parse_pes_header(std::span<const std::uint8_t> bytes);

/// Writes a private_stream_1 PES: start code, stream_id 0xBD, the real
/// PES_packet_length, data_alignment_indicator = `aligned` (0 for a split
/// payload, docs/format/ts-carriage.md §1.2), PTS only, then `payload`.
/// Errors: InvalidArgument when payload > kMaxPesPayloadWithPts.
core::Result<std::vector<std::uint8_t>> write_pes(std::span<const std::uint8_t> payload, Pts90k pts,
                                                  bool aligned = true);

/// One access unit + PTS -> TS packets of one PID. The first packet has PUSI,
/// the last is filled with adaptation-field stuffing, so no TS packet carries
/// two PES. Keeps the CC of its PID across calls.
class PesPacketizer {
 public:
  explicit PesPacketizer(std::uint16_t pid, std::uint8_t first_cc = 0) : pid_(pid), cc_(first_cc & 0x0F) {}
  /// Appends the packets to `out`. Errors: InvalidArgument (payload too big).
  core::Result<void> packetize(std::span<const std::uint8_t> access_unit, Pts90k pts,
                               std::vector<Packet>& out, bool aligned = true);
  std::uint16_t pid() const { return pid_; }
  std::uint8_t next_cc() const { return cc_; }

 private:
  std::uint16_t pid_;
  std::uint8_t cc_;
};

/// PES header bytes with a PTS and no DTS: 6 + 3 + 5.
inline constexpr std::size_t kPesHeaderWithPts = 14;

/// Number of TS packets one PES of `payload_size` bytes (with a PTS) takes.
std::size_t pes_packet_count(std::size_t payload_size);

/// A complete PES as reassembled.
struct PesPacket {
  PesHeader header;
  std::vector<std::uint8_t> payload;     ///< after the PES header
  std::uint64_t first_packet_index = 0;  ///< packet index of the PUSI packet
  std::uint64_t last_packet_index = 0;   ///< packet index of the packet with the last byte
};

/// Counters of what the assembler dropped.
struct PesAssemblerStats {
  std::uint64_t pes_complete = 0;
  std::uint64_t pes_dropped = 0;  ///< damaged: CC error, TEI, bad header, short or long
  std::uint64_t cc_errors = 0;
  std::uint64_t packets_before_start = 0;  ///< payload seen before the first PUSI
  std::uint64_t transport_errors = 0;
  std::uint64_t scrambled = 0;
};

/// Rebuilds PES packets from the TS packets of one PID. Starts anywhere
/// (waits for a PUSI), drops a PES hit by a CC error, a transport error, a
/// scrambled packet or a bad header, and resynchronises at the next PUSI.
/// Memory is bounded by `max_pes_size`.
class PesAssembler {
 public:
  explicit PesAssembler(std::size_t max_pes_size = 65536 + 6) : max_size_(max_pes_size) {}
  /// Feeds one packet of the PID (with its continuity status from a
  /// ContinuityChecker) and appends to `out` every PES it completes: a bounded
  /// PES ends with its last byte, an unbounded one (length 0) at the next PUSI.
  void feed(const PacketView& packet, std::uint64_t packet_index, CcStatus cc, std::vector<PesPacket>& out);
  /// Ends input: completes an unbounded PES in progress, drops a bounded one.
  void flush(std::vector<PesPacket>& out);
  const PesAssemblerStats& stats() const { return stats_; }

 private:
  void finish(std::vector<PesPacket>& out);
  void drop();
  void append(std::span<const std::uint8_t> bytes, std::uint64_t packet_index, std::vector<PesPacket>& out);
  std::size_t bounded_size() const;  // 6 + PES_packet_length, or 0 when unknown/unbounded

  std::size_t max_size_;
  std::vector<std::uint8_t> buf_;
  bool active_ = false;
  std::uint64_t first_index_ = 0;
  std::uint64_t last_index_ = 0;
  PesAssemblerStats stats_;
};

}  // namespace signts::ts
