// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <random>

#include "signts/core/bit_reader.hpp"
#include "signts/core/bit_writer.hpp"
#include "signts/core/bytes.hpp"

using namespace signts::core;

TEST(BitWriter, PacksMsbFirstAcrossByteBoundary) {
  BitWriter w;
  w.write_bits(0b101, 3);  // 101.....
  w.write_bits(0x3F, 6);   // ...11111 1........
  w.write_flag(false);     //          .0
  EXPECT_EQ(w.finish(), (std::vector<std::uint8_t>{0xBF, 0x80}));
}

TEST(BitWriter, WritesFull32BitWords) {
  BitWriter w;
  w.write_bits(0xDEADBEEF, 32);
  w.write_bits(1, 1);
  EXPECT_EQ(w.finish(), (std::vector<std::uint8_t>{0xDE, 0xAD, 0xBE, 0xEF, 0x80}));
}

TEST(BitReader, ReadsBackWhatWriterWroteForRandomWidths) {
  std::mt19937 rng(7);
  std::vector<std::pair<std::uint32_t, unsigned>> items;
  BitWriter w;
  for (int i = 0; i < 5000; ++i) {
    const unsigned n = rng() % 33;
    const std::uint32_t v = n == 32 ? rng() : (n == 0 ? 0 : rng() & ((1u << n) - 1));
    items.emplace_back(v, n);
    w.write_bits(v, n);
  }
  const auto bytes = w.finish();
  BitReader r(bytes);
  int mismatches = 0;
  for (auto [v, n] : items) mismatches += r.read_bits(n) != v;
  EXPECT_EQ(mismatches, 0);
  EXPECT_FALSE(r.error());
  EXPECT_LT(r.bits_left(), 8u);
}

TEST(BitReader, OverReadReturnsZeroAndSticks) {
  const std::uint8_t data[] = {0xFF};
  BitReader r(data);
  EXPECT_EQ(r.read_bits(4), 0xFu);
  EXPECT_EQ(r.read_bits(5), 0u);  // only 4 left
  EXPECT_TRUE(r.error());
  EXPECT_EQ(r.read_bits(1), 0u);  // sticky
  EXPECT_EQ(r.bits_left(), 0u);
}

TEST(ByteReader, BigEndianAndStickyError) {
  const std::uint8_t data[] = {0x12, 0x34, 0x56, 0x78, 0x9A};
  ByteReader r(data);
  EXPECT_EQ(r.u16(), 0x1234);
  EXPECT_EQ(r.u16(), 0x5678);
  EXPECT_EQ(r.u16(), 0);
  EXPECT_TRUE(r.error());
  EXPECT_EQ(r.u8(), 0);
}

TEST(Bytes, FloatRoundTripsBitExactly) {
  Bytes b;
  put_f32(b, -0.1f);
  put_f32(b, 1e-40f);  // subnormal
  ByteReader r(b);
  EXPECT_EQ(r.f32(), -0.1f);
  EXPECT_EQ(r.f32(), 1e-40f);
}

TEST(BitReader, FastPathMatchesTheReferenceReaderEverywhere) {
  std::mt19937 rng(9);
  std::vector<std::uint8_t> data(64);
  for (auto& b : data) b = static_cast<std::uint8_t>(rng());
  for (unsigned start = 0; start < 64; ++start)
    for (unsigned n = 0; n <= 32; ++n) {
      BitReader fast(data), ref(data);
      fast.skip_bits(start);
      ref.skip_bits(start);
      for (int k = 0; k < 12; ++k)
        ASSERT_EQ(fast.read_bits(n), ref.read_bits_reference(n)) << start << " " << n << " " << k;
      EXPECT_EQ(fast.error(), ref.error());
    }
}
