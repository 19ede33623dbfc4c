// SPDX-License-Identifier: MIT
// Arbitrary bytes -> PacketReader -> ContinuityChecker -> ProgramMap (PSI
// section assembly, PAT/PMT decoding through the libdvbpsi adapter). Every
// PMT decoded must survive generate -> decode unchanged.
#include "fuzz_target.hpp"
#include "signts/ts/packet_reader.hpp"
#include "signts/ts/program_map.hpp"

using namespace signts::ts;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  MemorySource src(signts::fuzz::bytes(data, size));
  auto reader = PacketReader::open(src);
  if (!reader) return 0;
  ProgramMap map;
  ContinuityChecker cc;
  std::uint64_t packets = 0;
  for (;;) {
    auto p = reader->next();
    if (!p || *p == nullptr) break;
    ++packets;
    auto view = PacketView::parse((*p)->packet());
    if (!view) continue;
    map.feed(*view, (*p)->index, cc.check(*view));
    for (const Section& s : map.last_sections()) FUZZ_CHECK(s.bytes.size() >= 3 && s.bytes.size() <= 4096);
  }
  FUZZ_CHECK(packets * kPacketSize <= size);
  for (const auto& [number, pmt] : map.pmts()) {
    FUZZ_CHECK(pmt.program_number == number);
    auto again = generate_pmt(pmt);
    if (!again) continue;  // a decoded PMT may not fit our generator (SectionTooLong)
    auto back = decode_pmt(*again);
    FUZZ_CHECK(back && *back == pmt);
  }
  if (map.pat()) {
    auto again = generate_pat(*map.pat());
    if (again) {
      auto back = decode_pat(*again);
      FUZZ_CHECK(back && *back == *map.pat());
    }
  }
  return 0;
}
