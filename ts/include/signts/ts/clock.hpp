// SPDX-License-Identifier: MIT
#pragma once
// READ ME FIRST: the two MPEG clocks as strong types.
//   Pts90k  - PTS/DTS, 90 kHz, 33 bits on the wire (ISO/IEC 13818-1 §2.4.3.7).
//   Pcr27M  - PCR, 27 MHz = base(33 bits) x 300 + extension(9 bits) (§2.4.3.5).
// Both hold a signed 64-bit tick count that may be *unwrapped* (beyond the
// wire range); wire_value() reduces it modulo the wrap. Use Unwrapper to turn
// a sequence of wire values into a monotonic-ish timeline.
#include <compare>
#include <cstdint>

namespace signts::ts {

inline constexpr std::int64_t kPtsWrap = std::int64_t{1} << 33;  ///< 2^33 ticks of 90 kHz (~26.5 h)
inline constexpr std::int64_t kPcrPerPts = 300;                  ///< 27 MHz / 90 kHz
inline constexpr std::int64_t kPcrWrap = kPtsWrap * kPcrPerPts;  ///< PCR wraps with its 33-bit base
inline constexpr std::int64_t kPtsHz = 90'000;
inline constexpr std::int64_t kPcrHz = 27'000'000;

/// Reduces `v` into [0, modulus).
constexpr std::int64_t wrap_mod(std::int64_t v, std::int64_t modulus) {
  const std::int64_t r = v % modulus;
  return r < 0 ? r + modulus : r;
}

/// Shortest signed distance from `from` to `to` on a circle of `modulus` ticks,
/// in [-modulus/2, modulus/2).
constexpr std::int64_t wrap_delta(std::int64_t from, std::int64_t to, std::int64_t modulus) {
  std::int64_t d = wrap_mod(to - from, modulus);
  if (d >= modulus / 2) d -= modulus;
  return d;
}

/// A 90 kHz timestamp (PTS or DTS).
struct Pts90k {
  std::int64_t ticks = 0;
  constexpr std::int64_t wire_value() const { return wrap_mod(ticks, kPtsWrap); }  ///< 33 bits
  constexpr double seconds() const { return static_cast<double>(ticks) / kPtsHz; }
  constexpr auto operator<=>(const Pts90k&) const = default;
};

/// A 27 MHz program clock reference value.
struct Pcr27M {
  std::int64_t ticks = 0;
  constexpr std::int64_t wire_value() const { return wrap_mod(ticks, kPcrWrap); }
  constexpr std::int64_t base() const { return wire_value() / kPcrPerPts; }       ///< 33 bits
  constexpr std::int64_t extension() const { return wire_value() % kPcrPerPts; }  ///< 9 bits, < 300
  constexpr double seconds() const { return static_cast<double>(ticks) / kPcrHz; }
  static constexpr Pcr27M from_fields(std::int64_t base, std::int64_t ext) {
    return {base * kPcrPerPts + ext};
  }
  constexpr auto operator<=>(const Pcr27M&) const = default;
};

/// PTS ticks -> PCR ticks on the same programme clock (exact).
constexpr Pcr27M to_pcr(Pts90k p) { return {p.ticks * kPcrPerPts}; }
/// PCR ticks -> PTS ticks, rounded down.
constexpr Pts90k to_pts(Pcr27M p) {
  return {p.ticks >= 0 ? p.ticks / kPcrPerPts : -((-p.ticks + kPcrPerPts - 1) / kPcrPerPts)};
}

/// Turns wire values (already reduced modulo `modulus`) into an unwrapped
/// sequence: each value is placed at the representative nearest to the
/// previous one, so a wrap (…, 2^33-1, 0, …) keeps counting upward.
class Unwrapper {
 public:
  explicit constexpr Unwrapper(std::int64_t modulus) : modulus_(modulus) {}
  constexpr std::int64_t unwrap(std::int64_t wire) {
    if (!has_last_) {
      has_last_ = true;
      last_ = wrap_mod(wire, modulus_);
      return last_;
    }
    last_ += wrap_delta(last_, wire, modulus_);
    // A step back past the first value's wrap period (two recordings joined,
    // the second made just before a wrap) would be a negative time: it is
    // read as a step forward instead, so that times stay >= 0 (a BAF frame
    // time cannot be negative).
    if (last_ < 0) last_ += modulus_;
    return last_;
  }
  constexpr void reset() { has_last_ = false; }
  constexpr bool started() const { return has_last_; }

 private:
  std::int64_t modulus_;
  std::int64_t last_ = 0;
  bool has_last_ = false;
};

}  // namespace signts::ts
