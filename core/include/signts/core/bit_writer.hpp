// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "signts/core/assert.hpp"

namespace signts::core {

/// Appends bits most-significant-first (MPEG "bslbf"/"uimsbf" order).
/// READ ME FIRST: `value` must already fit in `nbits`; this is asserted, not
/// masked, because a too-wide value is always a bug in the caller's quantiser.
class BitWriter {
 public:
  void write_bits(std::uint32_t value, unsigned nbits);  // 0 <= nbits <= 32
  void write_flag(bool flag) { write_bits(flag ? 1u : 0u, 1); }
  /// Pads to a byte boundary with `fill_bit`.
  void align_to_byte(bool fill_bit = false);
  std::size_t bit_count() const { return bytes_.size() * 8 + pending_bits_; }
  void reserve_bytes(std::size_t n) { bytes_.reserve(n); }
  /// Pads the final partial byte with zeros and returns the bytes. The writer is left empty.
  std::vector<std::uint8_t> finish();

 private:
  std::vector<std::uint8_t> bytes_;
  std::uint64_t pending_ = 0;  // right-aligned bits not yet emitted
  unsigned pending_bits_ = 0;  // always < 8 between calls
};

inline void BitWriter::write_bits(std::uint32_t value, unsigned nbits) {
  SIGNTS_ASSERT(nbits <= 32, "at most 32 bits per call");
  SIGNTS_ASSERT(nbits == 32 || (value >> nbits) == 0, "value wider than nbits");
  pending_ = (pending_ << nbits) | value;  // <= 7 + 32 bits: fits in 64
  pending_bits_ += nbits;
  while (pending_bits_ >= 8) {
    pending_bits_ -= 8;
    bytes_.push_back(static_cast<std::uint8_t>(pending_ >> pending_bits_));
  }
  pending_ &= (std::uint64_t{1} << pending_bits_) - 1;
}

inline void BitWriter::align_to_byte(bool fill_bit) {
  while (pending_bits_ != 0) write_flag(fill_bit);
}

inline std::vector<std::uint8_t> BitWriter::finish() {
  align_to_byte(false);
  std::vector<std::uint8_t> out;
  out.swap(bytes_);
  pending_ = 0;
  pending_bits_ = 0;
  return out;
}

}  // namespace signts::core
