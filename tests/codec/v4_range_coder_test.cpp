// SPDX-License-Identifier: MIT
// The v4 range coder (docs/format/v4.md §4): round trips, termination, bounds.
#include <gtest/gtest.h>

#include <random>

#include "v4/range_coder.hpp"

namespace signts::codec::v4 {
namespace {

struct Symbol {
  bool bypass;
  unsigned ctx;
  std::uint32_t value;
  unsigned bits;
};

std::vector<Symbol> random_symbols(std::uint32_t seed, std::size_t n, double skew) {
  std::mt19937 rng(seed);
  std::vector<Symbol> s;
  for (std::size_t i = 0; i < n; ++i) {
    if (rng() % 5 == 0) {
      const unsigned bits = rng() % 25;
      s.push_back({true, 0, bits == 0 ? 0u : static_cast<std::uint32_t>(rng() & ((1u << bits) - 1)), bits});
    } else {
      const unsigned ctx = rng() % 8;
      const bool one = std::uniform_real_distribution<double>(0, 1)(rng) < skew * (ctx + 1) / 8;
      s.push_back({false, ctx, one ? 1u : 0u, 1});
    }
  }
  return s;
}

void round_trip(const std::vector<Symbol>& symbols) {
  RangeEncoder enc;
  BitModel em[8];
  for (const auto& s : symbols) {
    if (s.bypass)
      enc.encode_bypass(s.value, s.bits);
    else
      enc.encode(em[s.ctx], s.value);
  }
  const auto bytes = enc.finish();
  RangeDecoder dec(bytes);
  ASSERT_FALSE(dec.bad_start());
  BitModel dm[8];
  for (std::size_t i = 0; i < symbols.size(); ++i) {
    const auto& s = symbols[i];
    const std::uint32_t v = s.bypass ? dec.decode_bypass(s.bits) : dec.decode(dm[s.ctx]);
    ASSERT_EQ(v, s.value) << "symbol " << i;
  }
  EXPECT_EQ(dec.unread(), 0u) << "a decoder reads every byte of a valid unit";
  EXPECT_EQ(dec.overrun(), kTerminationZeros) << "and exactly three zero bytes past it";
}

TEST(V4RangeCoder, RoundTripsRandomSymbols) {
  for (std::uint32_t seed = 1; seed <= 200; ++seed) round_trip(random_symbols(seed, seed * 7, 0.5));
}

TEST(V4RangeCoder, RoundTripsSkewedSymbols) {
  for (std::uint32_t seed = 1; seed <= 100; ++seed) round_trip(random_symbols(seed, 2000, 0.02));
}

TEST(V4RangeCoder, ProbableSymbolsCostAlmostNothing) {
  RangeEncoder enc;
  BitModel m;
  for (int i = 0; i < 10000; ++i) enc.encode(m, 0);
  EXPECT_LE(enc.finish().size(), 4u);  // about 0.0014 bit per symbol at the probability floor
  RangeEncoder empty;
  EXPECT_EQ(empty.finish(), std::vector<std::uint8_t>{0x00});
}

TEST(V4RangeCoder, AdaptationCountsFirstObservations) {
  BitModel m;
  m.update(0);
  EXPECT_EQ(m.p0, 24576);  // (0.5 + 1) / 2: the first zero counts half the way
  m.update(0);
  EXPECT_NEAR(m.p0 / 32768.0, 0.8333, 1e-3);
  for (int i = 0; i < 1000; ++i) m.update(1);
  EXPECT_EQ(m.p0, 31);  // the floor
}

TEST(V4RangeCoder, GarbageNeverReadsOutOfBounds) {
  std::mt19937 rng(7);
  for (int t = 0; t < 2000; ++t) {
    std::vector<std::uint8_t> bytes(rng() % 12);
    for (auto& b : bytes) b = static_cast<std::uint8_t>(rng());
    RangeDecoder dec(bytes);
    BitModel m[4];
    for (int i = 0; i < 200; ++i) (void)(i % 3 ? dec.decode(m[i % 4]) : dec.decode_bypass(i % 24));
    EXPECT_LE(dec.unread(), bytes.size());
  }
  const std::vector<std::uint8_t> ff = {0xFF, 0xFF, 0xFF, 0xFF};
  EXPECT_TRUE(RangeDecoder(ff).bad_start());
}

}  // namespace
}  // namespace signts::codec::v4
