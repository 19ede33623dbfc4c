// SPDX-License-Identifier: MIT
// docs/format/v4.md §4: the arithmetic below is normative.
#include "range_coder.hpp"

#include <array>
#include <cmath>

#include "signts/core/assert.hpp"

namespace signts::codec::v4 {
namespace {}  // namespace

void RangeEncoder::shift_low() {
  if (static_cast<std::uint32_t>(low_) < 0xFF000000u || (low_ >> 32) != 0) {
    const auto carry = static_cast<std::uint8_t>(low_ >> 32);
    std::uint8_t temp = cache_;
    do {
      out_.push_back(static_cast<std::uint8_t>(temp + carry));
      temp = 0xFF;
    } while (--cache_size_ != 0);
    cache_ = static_cast<std::uint8_t>(low_ >> 24);
  }
  ++cache_size_;
  low_ = (low_ & 0x00FFFFFFu) << 8;
}

void RangeEncoder::encode_bypass(std::uint32_t value, unsigned n) {
  SIGNTS_ASSERT(n <= 24 && (n == 24 || (value >> n) == 0), "bypass value wider than n");
  while (n-- > 0) {
    range_ >>= 1;
    if ((value >> n) & 1u) low_ += range_;
    normalize();
  }
}

std::vector<std::uint8_t> RangeEncoder::finish() {
  // The smallest multiple of 2^24 in [low, low + range): it exists because
  // range >= 2^24 after normalisation. Its three low bytes are 0 and are not
  // sent, so a decoder reads exactly kTerminationZeros bytes past the end of a
  // valid unit: a unit that is longer or shorter is detected (docs/format/v4.md §4.2).
  const std::uint64_t v = (low_ + (kTop - 1)) & ~std::uint64_t{kTop - 1};
  SIGNTS_ASSERT(v <= low_ + range_ - 1, "range coder termination");
  low_ = v;
  for (int i = 0; i < 5; ++i) shift_low();
  std::vector<std::uint8_t> out = std::move(out_);
  // The first byte is always 0 (the coded value is below 1): not sent.
  SIGNTS_ASSERT(out.size() >= 1 + kTerminationZeros && out[0] == 0, "range coder leading byte");
  for (std::size_t i = 0; i < kTerminationZeros; ++i) {
    SIGNTS_ASSERT(out.back() == 0, "range coder termination bytes");
    out.pop_back();
  }
  out.erase(out.begin());
  *this = RangeEncoder();
  return out;
}

RangeDecoder::RangeDecoder(core::ByteSpan data) : data_(data) {
  for (int i = 0; i < 4; ++i) code_ = (code_ << 8) | next_byte();
  bad_start_ = code_ >= range_;
}

double RangeDecoder::bits() const {
  return 8.0 * static_cast<double>(pos_ + overrun_ - 4) + 32.0 - std::log2(static_cast<double>(range_));
}

std::uint32_t RangeDecoder::decode_bypass(unsigned n) {
  std::uint32_t v = 0;
  while (n-- > 0) {
    range_ >>= 1;
    unsigned bit = 0;
    if (code_ >= range_) {
      code_ -= range_;
      bit = 1;
    }
    v = (v << 1) | bit;
    normalize();
  }
  return v;
}

}  // namespace signts::codec::v4
