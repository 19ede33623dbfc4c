// SPDX-License-Identifier: MIT
// Arbitrary text -> parse_baf(). A clip that parses formats to text that
// parses to the same clip (floats are written in shortest round-trip form).
#include "fuzz_target.hpp"
#include "signts/codec/baf.hpp"

using namespace signts::codec;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto clip = parse_baf(signts::fuzz::text(data, size));
  if (!clip) {
    FUZZ_CHECK(!clip.error().detail.empty());
    return 0;
  }
  const std::string text = format_baf(*clip);
  auto again = parse_baf(text);
  FUZZ_CHECK(again);
  FUZZ_CHECK(again->frames.size() == clip->frames.size());
  FUZZ_CHECK(format_baf(*again) == text);
  return 0;
}
