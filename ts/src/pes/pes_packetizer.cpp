// SPDX-License-Identifier: MIT
#include "signts/ts/pes.hpp"

namespace signts::ts {

using core::Error;
using core::ErrorCode;
using core::Result;

std::size_t pes_packet_count(std::size_t payload_size) {
  const std::size_t pes = kPesHeaderWithPts + payload_size;
  return (pes + kMaxPayload - 1) / kMaxPayload;
}

Result<void> PesPacketizer::packetize(std::span<const std::uint8_t> au, Pts90k pts, std::vector<Packet>& out,
                                      bool aligned) {
  SIGNTS_ASSIGN_OR_RETURN(const std::vector<std::uint8_t> pes, write_pes(au, pts, aligned));
  std::span<const std::uint8_t> rest(pes);
  bool first = true;
  while (!rest.empty()) {
    PacketFields f;
    f.pid = pid_;
    f.pusi = first;  // §2.4.3.2: PUSI on the packet holding the first PES byte
    f.cc = cc_;
    std::size_t taken = 0;
    out.push_back(build_packet(f, rest, taken, Fill::AdaptationStuffing));
    rest = rest.subspan(taken);
    cc_ = static_cast<std::uint8_t>((cc_ + 1) & 0x0F);
    first = false;
  }
  return {};
}

}  // namespace signts::ts
