// SPDX-License-Identifier: MIT
#pragma once
// Big-endian byte helpers for headers (network order, as MPEG uses).
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>
#include <vector>

namespace signts::core {

using Bytes = std::vector<std::uint8_t>;
using ByteSpan = std::span<const std::uint8_t>;

inline void put_u8(Bytes& b, std::uint8_t v) { b.push_back(v); }
inline void put_u16(Bytes& b, std::uint16_t v) {
  b.push_back(static_cast<std::uint8_t>(v >> 8));
  b.push_back(static_cast<std::uint8_t>(v));
}
inline void put_u32(Bytes& b, std::uint32_t v) {
  put_u16(b, static_cast<std::uint16_t>(v >> 16));
  put_u16(b, static_cast<std::uint16_t>(v));
}
inline void put_f32(Bytes& b, float f) { put_u32(b, std::bit_cast<std::uint32_t>(f)); }
inline void put_tag(Bytes& b, std::string_view four) {
  for (char c : four) b.push_back(static_cast<std::uint8_t>(c));
}

/// Sequential big-endian reader over a caller-owned span with a sticky error
/// flag: reading past the end returns 0 and sets error() (see BitReader).
class ByteReader {
 public:
  explicit ByteReader(ByteSpan data) : data_(data) {}
  std::uint8_t u8() { return need(1) ? data_[pos_++] : 0; }
  std::uint16_t u16() {
    if (!need(2)) return 0;
    const auto v = static_cast<std::uint16_t>((data_[pos_] << 8) | data_[pos_ + 1]);
    pos_ += 2;
    return v;
  }
  std::uint32_t u32() {
    const std::uint32_t hi = u16();
    const std::uint32_t lo = u16();
    return (hi << 16) | lo;
  }
  float f32() { return std::bit_cast<float>(u32()); }
  ByteSpan bytes(std::size_t n) {
    if (!need(n)) return {};
    auto s = data_.subspan(pos_, n);
    pos_ += n;
    return s;
  }
  bool skip(std::size_t n) { return !bytes(n).empty() || n == 0; }
  std::size_t position() const { return pos_; }
  std::size_t remaining() const { return error_ ? 0 : data_.size() - pos_; }
  bool error() const { return error_; }

 private:
  bool need(std::size_t n) {
    if (error_ || n > data_.size() - pos_) {
      error_ = true;
      return false;
    }
    return true;
  }
  ByteSpan data_;
  std::size_t pos_ = 0;
  bool error_ = false;
};

}  // namespace signts::core
