// SPDX-License-Identifier: MIT
// docs/format/v4.md §4: the arithmetic below is normative.
#include "range_coder.hpp"

#include <array>

#include "signts/core/assert.hpp"

namespace signts::codec::v4 {
namespace {
inline constexpr std::uint32_t kTop = 1u << 24;
inline constexpr std::uint16_t kProbMin = 31;
inline constexpr std::uint16_t kProbMax = kProbOne - 31;

// recip[n] = floor(65536 / (n + 2)): the adaptation weight after n observations.
constexpr std::array<std::uint32_t, kMaxCount + 1> make_recip() {
  std::array<std::uint32_t, kMaxCount + 1> r{};
  for (std::uint32_t n = 0; n <= kMaxCount; ++n) r[n] = 65536u / (n + 2);
  return r;
}
constexpr auto kRecip = make_recip();
}  // namespace

void BitModel::update(unsigned bit) {
  const std::int32_t target = bit ? 0 : static_cast<std::int32_t>(kProbOne);
  const std::int32_t p = p0;
  // Arithmetic shift of a negative product rounds toward minus infinity; the
  // result is the same on every two's-complement platform (C++20).
  std::int32_t next =
      p + static_cast<std::int32_t>((static_cast<std::int64_t>(target - p) * kRecip[count]) >> 16);
  if (next < kProbMin) next = kProbMin;
  if (next > kProbMax) next = kProbMax;
  p0 = static_cast<std::uint16_t>(next);
  if (count < kMaxCount) ++count;
}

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

void RangeEncoder::normalize() {
  while (range_ < kTop) {
    range_ <<= 8;
    shift_low();
  }
}

void RangeEncoder::encode(BitModel& m, unsigned bit) {
  const std::uint32_t bound = (range_ >> kProbBits) * m.p0;
  if (bit == 0) {
    range_ = bound;
  } else {
    low_ += bound;
    range_ -= bound;
  }
  m.update(bit);
  normalize();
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

void RangeDecoder::normalize() {
  while (range_ < kTop) {
    range_ <<= 8;
    code_ = (code_ << 8) | next_byte();
  }
}

unsigned RangeDecoder::decode(BitModel& m) {
  const std::uint32_t bound = (range_ >> kProbBits) * m.p0;
  unsigned bit;
  if (code_ < bound) {
    range_ = bound;
    bit = 0;
  } else {
    code_ -= bound;
    range_ -= bound;
    bit = 1;
  }
  m.update(bit);
  normalize();
  return bit;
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
