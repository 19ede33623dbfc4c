// SPDX-License-Identifier: MIT
#pragma once
// Edits of a 188-byte-packet TS in memory, to make the imperfect inputs of
// the fallback tests from real files: move or remove PCRs, set scrambling
// bits, delay the first PMT, rewrite the PMT.
#include <cstring>
#include <functional>
#include <optional>
#include <set>

#include "signts/core/file.hpp"
#include "signts/ts/packet.hpp"
#include "signts/ts/pes.hpp"
#include "signts/ts/psi_tables.hpp"

namespace signts::ts::test {

/// samples/broadcast_cbr.ts (ships with the repository): PAT, PMT 0x1000,
/// MPEG-2 video 0x100 (PCR), MP2 audio 0x101, 39 % nulls, 5 s.
inline std::vector<std::uint8_t> sample_cbr() {
  auto b = core::read_file(std::string(SIGNTS_SOURCE_DIR) + "/samples/broadcast_cbr.ts");
  return b ? *b : std::vector<std::uint8_t>{};
}

inline std::size_t packet_count(const std::vector<std::uint8_t>& ts) { return ts.size() / kPacketSize; }
inline std::uint8_t* packet_at(std::vector<std::uint8_t>& ts, std::size_t i) {
  return ts.data() + i * kPacketSize;
}
inline std::uint16_t pid_at(const std::vector<std::uint8_t>& ts, std::size_t i) {
  return static_cast<std::uint16_t>(((ts[i * kPacketSize + 1] & 0x1F) << 8) | ts[i * kPacketSize + 2]);
}

/// Removes the PCR of every packet for which `drop(index, pid)` is true: the
/// PCR_flag is cleared and its 6 bytes become adaptation-field stuffing.
inline void strip_pcrs(std::vector<std::uint8_t>& ts,
                       const std::function<bool(std::size_t, std::uint16_t)>& drop) {
  for (std::size_t i = 0; i < packet_count(ts); ++i) {
    std::uint8_t* p = packet_at(ts, i);
    if ((p[3] & 0x20) == 0 || p[4] < 7 || (p[5] & 0x10) == 0 || !drop(i, pid_at(ts, i))) continue;
    p[5] &= static_cast<std::uint8_t>(~0x10);
    std::memmove(p + 6, p + 12, p[4] - 7u);  // later AF fields move up
    std::memset(p + 5 + p[4] - 6, 0xFF, 6);
  }
}

/// Sets transport_scrambling_control '10' on every packet with payload of `pids`.
inline void scramble(std::vector<std::uint8_t>& ts, const std::set<std::uint16_t>& pids) {
  for (std::size_t i = 0; i < packet_count(ts); ++i)
    if (pids.count(pid_at(ts, i)) && (packet_at(ts, i)[3] & 0x10))
      packet_at(ts, i)[3] = (packet_at(ts, i)[3] & 0x3F) | 0x80;
}

/// Packets of `pid` before packet `until` become null packets.
inline void null_out(std::vector<std::uint8_t>& ts, std::uint16_t pid, std::size_t until) {
  const Packet n = null_packet();
  for (std::size_t i = 0; i < std::min(until, packet_count(ts)); ++i)
    if (pid_at(ts, i) == pid) std::copy(n.bytes.begin(), n.bytes.end(), packet_at(ts, i));
}

/// Rewrites every one-packet PMT section on `pmt_pid` through `edit`.
inline bool rewrite_pmt(std::vector<std::uint8_t>& ts, std::uint16_t pmt_pid,
                        const std::function<void(PmtTable&)>& edit) {
  int done = 0;
  for (std::size_t i = 0; i < packet_count(ts); ++i) {
    std::uint8_t* p = packet_at(ts, i);
    if (pid_at(ts, i) != pmt_pid || (p[1] & 0x40) == 0 || (p[3] & 0x30) != 0x10) continue;
    const std::size_t start = 5 + p[4];
    const std::size_t len = 3 + (((p[start + 1] & 0x0F) << 8) | p[start + 2]);
    if (start + len > kPacketSize) return false;
    auto pmt = decode_pmt(std::span<const std::uint8_t>(p + start, len));
    if (!pmt) return false;
    edit(*pmt);
    auto sec = generate_pmt(*pmt);
    if (!sec || start + sec->size() > kPacketSize) return false;
    std::memset(p + start, 0xFF, kPacketSize - start);
    std::copy(sec->begin(), sec->end(), p + start);
    ++done;
  }
  return done > 0;
}

/// PTS of the first PES start on `pid`.
inline std::optional<std::int64_t> first_pts(const std::vector<std::uint8_t>& ts, std::uint16_t pid) {
  for (std::size_t i = 0; i < packet_count(ts); ++i) {
    if (pid_at(ts, i) != pid) continue;
    auto v = PacketView::parse(
        std::span<const std::uint8_t, kPacketSize>(ts.data() + i * kPacketSize, kPacketSize));
    if (!v || !v->pusi()) continue;
    if (auto h = parse_pes_header(v->payload()); h && h->pts) return h->pts->ticks;
  }
  return std::nullopt;
}

/// First PCR on `pid` (27 MHz wire value).
inline std::optional<std::int64_t> first_pcr(const std::vector<std::uint8_t>& ts, std::uint16_t pid) {
  for (std::size_t i = 0; i < packet_count(ts); ++i) {
    if (pid_at(ts, i) != pid) continue;
    auto v = PacketView::parse(
        std::span<const std::uint8_t, kPacketSize>(ts.data() + i * kPacketSize, kPacketSize));
    if (v && v->pcr()) return v->pcr()->ticks;
  }
  return std::nullopt;
}

}  // namespace signts::ts::test
