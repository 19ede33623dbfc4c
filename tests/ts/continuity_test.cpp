// SPDX-License-Identifier: MIT
#include "signts/ts/continuity.hpp"

#include <gtest/gtest.h>

#include "ts_test_util.hpp"

using namespace signts::ts;
using signts::ts::test::make_packet;

namespace {
CcStatus feed(ContinuityChecker& c, const Packet& p) { return c.check(*PacketView::parse(p.bytes)); }
}  // namespace

TEST(Continuity, CountsUpModulo16WithoutErrors) {
  ContinuityChecker c;
  EXPECT_EQ(feed(c, make_packet(0x100, 14)), CcStatus::First);
  EXPECT_EQ(feed(c, make_packet(0x100, 15)), CcStatus::Ok);
  EXPECT_EQ(feed(c, make_packet(0x100, 0)), CcStatus::Ok);
  EXPECT_EQ(c.errors(), 0u);
}

TEST(Continuity, AcceptsOneDuplicateButNotTwo) {
  ContinuityChecker c;
  const Packet p = make_packet(0x100, 5);
  feed(c, p);
  EXPECT_EQ(feed(c, p), CcStatus::Duplicate);
  EXPECT_EQ(feed(c, p), CcStatus::Error);
}

TEST(Continuity, SameCcWithDifferentPayloadIsAnError) {
  ContinuityChecker c;
  feed(c, make_packet(0x100, 5, std::vector<std::uint8_t>(184, 1)));
  EXPECT_EQ(feed(c, make_packet(0x100, 5, std::vector<std::uint8_t>(184, 2))), CcStatus::Error);
}

TEST(Continuity, AdaptationOnlyPacketsDoNotAdvance) {
  ContinuityChecker c;
  feed(c, make_packet(0x100, 3));
  std::size_t taken = 0;
  const Packet af_only = build_packet(PacketFields{.pid = 0x100, .cc = 3, .pcr = Pcr27M{1000}}, {}, taken);
  EXPECT_EQ(feed(c, af_only), CcStatus::NotChecked);
  EXPECT_EQ(feed(c, make_packet(0x100, 4)), CcStatus::Ok);
}

TEST(Continuity, JumpIsLegalOnlyWithDiscontinuityIndicator) {
  ContinuityChecker c;
  feed(c, make_packet(0x100, 3));
  std::size_t taken = 0;
  std::vector<std::uint8_t> pl(100, 7);
  const Packet disc = build_packet(PacketFields{.pid = 0x100, .cc = 9, .discontinuity = true}, pl, taken);
  EXPECT_EQ(feed(c, disc), CcStatus::Discontinuity);
  EXPECT_EQ(feed(c, make_packet(0x100, 12)), CcStatus::Error);
  EXPECT_EQ(c.errors(), 1u);
}

TEST(Continuity, NullPacketsAreNotChecked) {
  ContinuityChecker c;
  const Packet n = null_packet();
  EXPECT_EQ(feed(c, n), CcStatus::NotChecked);
  EXPECT_EQ(feed(c, n), CcStatus::NotChecked);
}
