// SPDX-License-Identifier: MIT
// Arbitrary bytes -> parse_tables_file() and the v2/v3 table parsers. The
// harness rewrites the trailing crc32 so that mutations reach the parsers
// behind it. A file that parses serialises to the same bytes; a table that
// parses serialises to the same table.
#include <vector>

#include "fuzz_target.hpp"
#include "signts/codec/v2_tables.hpp"
#include "signts/core/crc32.hpp"

using namespace signts::codec;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint8_t> file(data, data + size);
  if (file.size() >= 10) {
    const std::uint32_t crc = signts::core::crc32_mpeg2(std::span(file).first(file.size() - 4));
    for (int i = 0; i < 4; ++i) file[file.size() - 4 + i] = static_cast<std::uint8_t>(crc >> (24 - 8 * i));
  }
  auto tables = parse_tables_file(file);
  if (!tables) return 0;
  FUZZ_CHECK(serialize_tables_file(*tables) == file);
  for (const CodecTable& t : *tables) {
    if (auto p = parse_v2_parameters(t)) FUZZ_CHECK(make_table(*p).data == t.data);
    if (auto c = parse_v2_components(t)) FUZZ_CHECK(make_table(*c).data == t.data);
    if (auto s = parse_v2_statistics(t)) FUZZ_CHECK(make_table(*s).data == t.data);
  }
  return 0;
}
