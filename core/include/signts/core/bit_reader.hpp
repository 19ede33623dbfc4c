// SPDX-License-Identifier: MIT
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>

#include "signts/core/assert.hpp"

namespace signts::core {

/// Reads bits most-significant-first from a caller-owned buffer (it must
/// outlive the reader). Over-reading returns 0 and sets error(); every later
/// read also returns 0. Parse a whole syntax element, then check error() once.
class BitReader {
 public:
  explicit BitReader(std::span<const std::uint8_t> data) : data_(data) {}
  std::uint32_t read_bits(unsigned nbits);  // 0 <= nbits <= 32
  /// The simple byte-at-a-time reader that read_bits() is tested against.
  std::uint32_t read_bits_reference(unsigned nbits);
  bool read_flag() { return read_bits(1) != 0; }
  bool skip_bits(std::size_t nbits) {
    if (error_ || nbits > bits_left()) {
      error_ = true;
      return false;
    }
    pos_ += nbits;
    return true;
  }
  std::size_t bits_left() const { return error_ ? 0 : data_.size() * 8 - pos_; }
  std::size_t bit_position() const { return pos_; }
  bool error() const { return error_; }

 private:
  std::span<const std::uint8_t> data_;
  std::size_t pos_ = 0;  // in bits
  bool error_ = false;
};

inline std::uint32_t BitReader::read_bits(unsigned nbits) {
  SIGNTS_ASSERT(nbits <= 32, "at most 32 bits per call");
  if (error_ || nbits > bits_left()) {
    error_ = true;
    return 0;
  }
  const std::size_t byte = pos_ >> 3;
  if (nbits != 0 && data_.size() - byte >= 8) {  // fast path: one big-endian 64-bit window
    std::uint64_t w = 0;
    for (int i = 0; i < 8; ++i) w = (w << 8) | data_[byte + static_cast<std::size_t>(i)];
    const unsigned used = static_cast<unsigned>(pos_ & 7);  // + nbits <= 39 < 64
    pos_ += nbits;
    return static_cast<std::uint32_t>((w << used) >> (64 - nbits));
  }
  return read_bits_reference(nbits);
}

inline std::uint32_t BitReader::read_bits_reference(unsigned nbits) {
  SIGNTS_ASSERT(nbits <= 32, "at most 32 bits per call");
  if (error_ || nbits > bits_left()) {
    error_ = true;
    return 0;
  }
  std::uint64_t value = 0;
  while (nbits > 0) {
    const unsigned used = static_cast<unsigned>(pos_ & 7);  // bits consumed in this byte
    const unsigned take = std::min(nbits, 8 - used);
    const unsigned byte = data_[pos_ >> 3];
    value = (value << take) | ((byte >> (8 - used - take)) & ((1u << take) - 1));
    pos_ += take;
    nbits -= take;
  }
  return static_cast<std::uint32_t>(value);
}

}  // namespace signts::core
