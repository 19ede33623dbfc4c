// SPDX-License-Identifier: MIT
// Arbitrary bytes cut into 188-byte packets -> one PesAssembler per PID. A
// PES handed out keeps its stated length and packet order.
#include <map>
#include <memory>

#include "fuzz_target.hpp"
#include "signts/ts/pes.hpp"

using namespace signts::ts;

namespace {
void check(const std::vector<PesPacket>& out, std::size_t max_size) {
  for (const PesPacket& pes : out) {
    FUZZ_CHECK(pes.first_packet_index <= pes.last_packet_index);
    FUZZ_CHECK(pes.header.header_size + pes.payload.size() <= max_size);
    if (pes.header.pes_packet_length != 0)
      FUZZ_CHECK(pes.header.header_size + pes.payload.size() == 6u + pes.header.pes_packet_length);
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // The first byte picks a small or the default PES size limit, so both the
  // limit and the normal path are reached.
  if (size < 1) return 0;
  const std::size_t max_size = (data[0] & 1) ? 600 : 65536 + 6;
  ++data;
  --size;
  std::map<std::uint16_t, std::unique_ptr<PesAssembler>> by_pid;
  ContinuityChecker cc;
  std::vector<PesPacket> out;
  for (std::size_t i = 0; i + kPacketSize <= size; i += kPacketSize) {
    auto view = PacketView::parse(std::span<const std::uint8_t>(data + i, kPacketSize));
    if (!view) continue;
    auto& a = by_pid[view->pid()];
    if (!a) a = std::make_unique<PesAssembler>(max_size);
    a->feed(*view, i / kPacketSize, cc.check(*view), out);
    check(out, max_size);
    out.clear();
  }
  for (auto& [pid, a] : by_pid) {
    a->flush(out);
    check(out, max_size);
    out.clear();
    const auto& s = a->stats();
    FUZZ_CHECK(s.pes_complete <= size / kPacketSize + 1);
  }
  return 0;
}
