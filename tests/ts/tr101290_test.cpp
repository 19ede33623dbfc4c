// SPDX-License-Identifier: MIT
// The TR 101 290 checker of the tests finds what it claims to find: a clean
// constant-rate stream has no error, and each kind of damage raises its own
// indicator (so the "mux adds no error" checks in mux_real_test.cpp can fail).
#include "tr101290.hpp"

#include <gtest/gtest.h>

#include "mux_check.hpp"
#include "signts/core/file.hpp"
#include "test_data.hpp"

using namespace signts::ts;
using namespace signts::ts::test;

namespace {
std::vector<std::uint8_t> clean() { return make_cbr_stream(CbrSpec{.periods = 120}); }
std::uint8_t* packet(std::vector<std::uint8_t>& b, std::size_t i) { return b.data() + i * 188; }
}  // namespace

TEST(Tr101290, CleanConstantRateStreamHasNoError) {
  const auto b = clean();
  const auto c = check_tr101290(b);
  EXPECT_TRUE(c.timed);
  EXPECT_TRUE(c.cbr);
  for (const auto& [name, v] : c.fields()) EXPECT_EQ(v, 0u) << name << ": " << c.describe();
}

TEST(Tr101290, EachKindOfDamageRaisesItsIndicator) {
  {  // sync bytes
    auto b = clean();
    packet(b, 500)[0] = 0x46;
    packet(b, 501)[0] = 0x00;
    const auto c = check_tr101290(b);
    EXPECT_EQ(c.sync_byte_error, 2u);
    EXPECT_EQ(c.ts_sync_loss, 1u);
  }
  {  // a lost video packet: the CC jumps
    auto b = clean();
    b.erase(b.begin() + 503 * 188, b.begin() + 504 * 188);
    EXPECT_GE(check_tr101290(b).cc_error, 1u);
  }
  {  // transport_error_indicator
    auto b = clean();
    packet(b, 700)[1] |= 0x80;
    EXPECT_EQ(check_tr101290(b).transport_error, 1u);
  }
  {  // a PMT CRC broken
    auto b = clean();
    packet(b, 101)[20] ^= 0xFF;  // packet 101 is the second period's PMT
    EXPECT_EQ(check_tr101290(b).crc_error, 1u);
  }
  {  // PAT and PMT gone for a while: 10 periods of 100 packets at 10 Mbit/s = 150 ms each
    auto b = clean();
    for (std::size_t period = 10; period < 50; ++period) {
      packet(b, period * 100)[1] = 0x1F, packet(b, period * 100)[2] = 0xFF;
      packet(b, period * 100 + 1)[1] = 0x1F, packet(b, period * 100 + 1)[2] = 0xFF;
    }
    const auto c = check_tr101290(b);
    EXPECT_EQ(c.pat_error, 1u);
    EXPECT_EQ(c.pmt_error, 1u);
  }
  {  // a PCR moved by 1 ms: accuracy, and a discontinuity-free step is kept
    auto b = clean();
    std::uint8_t* p = packet(b, 50 * 100 + 2);  // first video packet of period 50 carries the PCR
    ASSERT_TRUE(p[5] & 0x10);
    p[9] = static_cast<std::uint8_t>(p[9] + 1);  // +2 base ticks = 22 us
    const auto c = check_tr101290(b);
    EXPECT_EQ(c.pcr_accuracy, 1u) << c.describe();
  }
}

TEST(Tr101290, BundledSampleIsCleanWhereItMatters) {
  const auto b = signts::core::read_file(signts::test::sample_path("broadcast_cbr.ts"));
  ASSERT_TRUE(b);
  const auto c = check_tr101290(*b);
  EXPECT_TRUE(c.timed);
  EXPECT_EQ(c.sync_byte_error, 0u);
  EXPECT_EQ(c.cc_error, 0u);
  EXPECT_EQ(c.crc_error, 0u);
  EXPECT_EQ(c.transport_error, 0u);
}
