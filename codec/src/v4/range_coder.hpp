// SPDX-License-Identifier: MIT
#pragma once
// Adaptive binary range coder of codec v4 (docs/format/v4.md §4).
//
// READ ME FIRST
// - The coder is the LZMA binary range coder (32-bit range, carry through a
//   cached byte) with two changes: the always-zero leading byte is not written,
//   and the final value is the smallest multiple of 2^24 in the last interval,
//   whose three zero low bytes are not written either. A decoder reads zero
//   bytes past the end of its buffer (counted, never out of bounds): exactly
//   three for a valid unit, so a unit cut short or extended is detected. A
//   frame in which nothing moved is a single byte.
// - Probabilities are 15-bit (kProbOne = 32768) and give the chance of a 0.
// - Adaptation (BitModel): the first observations are counted (Krichevsky-
//   Trofimov-like, p += (target - p) / (n + 2)), later ones are weighted by
//   1/(kMaxCount + 2), so a context learns within a few frames after a reset.
// - Every operation is integer arithmetic: encoder and decoder agree on every
//   platform, bit for bit.
#include <array>
#include <cstdint>
#include <vector>

#include "signts/core/bytes.hpp"

namespace signts::codec::v4 {

inline constexpr unsigned kProbBits = 15;
inline constexpr std::uint32_t kProbOne = 1u << kProbBits;
inline constexpr std::uint8_t kMaxCount = 30;
/// Zero bytes a decoder reads past the end of a valid unit.
inline constexpr std::size_t kTerminationZeros = 3;
inline constexpr std::uint32_t kTop = 1u << 24;
inline constexpr std::uint16_t kProbMin = 31;
inline constexpr std::uint16_t kProbMax = kProbOne - 31;

namespace detail {
// recip[n] = floor(65536 / (n + 2)): the adaptation weight after n observations.
constexpr std::array<std::uint32_t, 256> make_recip() {
  std::array<std::uint32_t, 256> r{};
  for (std::uint32_t n = 0; n < 256; ++n) r[n] = 65536u / (n + 2);
  return r;
}
inline constexpr auto kRecip = make_recip();
}  // namespace detail

/// One adaptive binary context: the probability of a 0 and a confidence count.
struct BitModel {
  std::uint16_t p0 = kProbOne / 2;
  std::uint8_t count = 0;
  void update(unsigned bit);
};

class RangeEncoder {
 public:
  void encode(BitModel& m, unsigned bit);
  /// `n` equiprobable bits of `value`, most significant first (n <= 24).
  void encode_bypass(std::uint32_t value, unsigned n);
  /// Terminates and returns the bytes; the encoder is left empty.
  std::vector<std::uint8_t> finish();

 private:
  void shift_low();
  void normalize();
  std::vector<std::uint8_t> out_;
  std::uint64_t low_ = 0;
  std::uint32_t range_ = 0xFFFFFFFFu;
  std::uint8_t cache_ = 0;
  std::uint64_t cache_size_ = 1;
};

class RangeDecoder {
 public:
  /// `data` must outlive the decoder.
  explicit RangeDecoder(core::ByteSpan data);
  unsigned decode(BitModel& m);
  std::uint32_t decode_bypass(unsigned n);
  /// The first four bytes form a value no encoder can produce.
  bool bad_start() const { return bad_start_; }
  /// Bytes of the buffer not yet read (a valid unit has none left at its end,
  /// and overrun() is then exactly kTerminationZeros).
  std::size_t unread() const { return data_.size() - pos_; }
  /// Zero bytes supplied past the end of the buffer.
  std::size_t overrun() const { return overrun_; }
  /// The ideal code length of the symbols decoded so far, in bits: the bytes
  /// taken past the first four, less what the range still holds (an adaptive
  /// bit of probability p takes -log2 p, a bypass bit 1). Diagnostics only.
  double bits() const;

 private:
  std::uint8_t next_byte() {
    if (pos_ < data_.size()) return data_[pos_++];
    ++overrun_;
    return 0;
  }
  void normalize();
  core::ByteSpan data_;
  std::size_t pos_ = 0;
  std::size_t overrun_ = 0;
  std::uint32_t range_ = 0xFFFFFFFFu;
  std::uint32_t code_ = 0;
  bool bad_start_ = false;
};

// Hot paths, inline (docs/format/v4.md §4: the arithmetic is normative).
inline void BitModel::update(unsigned bit) {
  const std::int32_t target = bit ? 0 : static_cast<std::int32_t>(kProbOne);
  const std::int32_t p = p0;
  // Arithmetic shift of a negative product rounds toward minus infinity; the
  // result is the same on every two's-complement platform (C++20).
  std::int32_t next =
      p + static_cast<std::int32_t>((static_cast<std::int64_t>(target - p) * detail::kRecip[count]) >> 16);
  if (next < kProbMin) next = kProbMin;
  if (next > kProbMax) next = kProbMax;
  p0 = static_cast<std::uint16_t>(next);
  count = static_cast<std::uint8_t>(count + (count < kMaxCount ? 1 : 0));
}

inline void RangeEncoder::normalize() {
  while (range_ < kTop) {
    range_ <<= 8;
    shift_low();
  }
}

inline void RangeEncoder::encode(BitModel& m, unsigned bit) {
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

inline void RangeDecoder::normalize() {
  while (range_ < kTop) {
    range_ <<= 8;
    code_ = (code_ << 8) | next_byte();
  }
}

inline unsigned RangeDecoder::decode(BitModel& m) {
  const std::uint32_t bound = (range_ >> kProbBits) * m.p0;
  // Branch-free (the bit of a busy context is a coin toss for the branch predictor).
  const unsigned bit = code_ >= bound ? 1u : 0u;
  const std::uint32_t mask = 0u - bit;
  code_ -= bound & mask;
  range_ = (bound & ~mask) | ((range_ - bound) & mask);
  m.update(bit);
  normalize();
  return bit;
}

}  // namespace signts::codec::v4
