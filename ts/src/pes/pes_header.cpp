// SPDX-License-Identifier: MIT
#include <string>

#include "signts/ts/pes.hpp"

namespace signts::ts {

using core::Error;
using core::ErrorCode;
using core::Result;

bool has_optional_pes_header(std::uint8_t id) {
  // §2.4.3.7: program_stream_map, padding, private_stream_2, ECM, EMM,
  // program_stream_directory, DSMCC and H.222.1 type E have no optional header.
  return id != 0xBC && id != 0xBE && id != 0xBF && id != 0xF0 && id != 0xF1 && id != 0xFF && id != 0xF2 &&
         id != 0xF8;
}

namespace {
// PTS/DTS, 5 bytes: '00xx' 4, [32..30] 3, marker 1, [29..15] 15, marker 1, [14..0] 15, marker 1.
void put_timestamp(std::vector<std::uint8_t>& out, std::uint8_t prefix4, std::int64_t wire) {
  const auto v = static_cast<std::uint64_t>(wire);
  out.push_back(static_cast<std::uint8_t>((prefix4 << 4) | ((v >> 29) & 0x0E) | 1));
  out.push_back(static_cast<std::uint8_t>(v >> 22));
  out.push_back(static_cast<std::uint8_t>(((v >> 14) & 0xFE) | 1));
  out.push_back(static_cast<std::uint8_t>(v >> 7));
  out.push_back(static_cast<std::uint8_t>(((v << 1) & 0xFE) | 1));
}

std::optional<Pts90k> get_timestamp(std::span<const std::uint8_t> b) {
  if ((b[0] & 1) == 0 || (b[2] & 1) == 0 || (b[4] & 1) == 0) return std::nullopt;  // marker_bit
  const std::int64_t v = (std::int64_t{(b[0] >> 1) & 0x07} << 30) | (std::int64_t{b[1]} << 22) |
                         (std::int64_t{b[2] >> 1} << 15) | (std::int64_t{b[3]} << 7) | (b[4] >> 1);
  return Pts90k{v};
}
}  // namespace

Result<PesHeader> parse_pes_header(std::span<const std::uint8_t> b) {
  if (b.size() < 6) return Error(ErrorCode::Truncated, "PES header: " + std::to_string(b.size()) + " bytes");
  if (b[0] != 0 || b[1] != 0 || b[2] != 1)
    return Error(ErrorCode::BadPes, "PES packet_start_code_prefix missing");
  PesHeader h;
  h.stream_id = b[3];
  h.pes_packet_length = static_cast<std::uint16_t>((b[4] << 8) | b[5]);
  h.header_size = 6;
  if (!has_optional_pes_header(h.stream_id)) return h;
  if (b.size() < 9) return Error(ErrorCode::Truncated, "PES optional header");
  if ((b[6] & 0xC0) != 0x80) return Error(ErrorCode::BadPes, "PES optional header does not start with '10'");
  h.data_alignment = (b[6] & 0x04) != 0;
  const unsigned pts_dts_flags = b[7] >> 6;  // 2 bits; '01' is forbidden
  if (pts_dts_flags == 1) return Error(ErrorCode::BadPes, "PTS_DTS_flags '01' is forbidden");
  const std::size_t hdl = b[8];  // PES_header_data_length
  h.header_size = 9 + hdl;
  if (b.size() < h.header_size) return Error(ErrorCode::Truncated, "PES header data");
  if (h.pes_packet_length != 0 && std::size_t{h.pes_packet_length} + 6 < h.header_size)
    return Error(ErrorCode::BadPes, "PES_packet_length shorter than its header");
  const std::size_t ts_bytes = pts_dts_flags == 3 ? 10 : pts_dts_flags == 2 ? 5 : 0;
  if (ts_bytes > hdl) return Error(ErrorCode::BadPes, "PES_header_data_length too short for PTS/DTS");
  if (ts_bytes >= 5) {
    h.pts = get_timestamp(b.subspan(9, 5));
    if (!h.pts) return Error(ErrorCode::BadPes, "PTS marker bit not set");
  }
  if (ts_bytes == 10) {
    h.dts = get_timestamp(b.subspan(14, 5));
    if (!h.dts) return Error(ErrorCode::BadPes, "DTS marker bit not set");
  }
  return h;
}

Result<std::vector<std::uint8_t>> write_pes(std::span<const std::uint8_t> payload, Pts90k pts, bool aligned) {
  if (payload.size() > kMaxPesPayloadWithPts)
    return Error(ErrorCode::InvalidArgument, "access unit of " + std::to_string(payload.size()) +
                                                 " bytes exceeds one PES (max " +
                                                 std::to_string(kMaxPesPayloadWithPts) + ")");
  std::vector<std::uint8_t> out;
  out.reserve(14 + payload.size());
  const std::size_t length = 3 + 5 + payload.size();             // PES_packet_length counts bytes after it
  out.insert(out.end(), {0x00, 0x00, 0x01, kStreamIdPrivate1});  // packet_start_code_prefix, stream_id
  out.push_back(static_cast<std::uint8_t>(length >> 8));
  out.push_back(static_cast<std::uint8_t>(length));
  // '10', scrambling 00, priority 0, data_alignment_indicator, copyright 0, original 0
  out.push_back(aligned ? 0x84 : 0x80);
  out.push_back(0x80);  // PTS_DTS_flags '10', no ESCR/ES_rate/trick/copy_info/CRC/extension
  out.push_back(5);     // PES_header_data_length
  put_timestamp(out, 0x2, pts.wire_value());
  out.insert(out.end(), payload.begin(), payload.end());
  return out;
}

}  // namespace signts::ts
