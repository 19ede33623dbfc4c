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

// Borrowed packets (a reader of blocks in place, `signts bitrate`): the checker
// points at each packet and copies the last of each PID only at
// keep_borrowed(), before the caller's memory changes. The same statuses as
// copying every packet, here with the memory overwritten after each keep.
TEST(Continuity, BorrowedPacketsGiveTheSameStatusesAsCopiedOnes) {
  std::vector<Packet> seq = {
      make_packet(0x100, 5, std::vector<std::uint8_t>(184, 1)),
      make_packet(0x101, 0),
      make_packet(0x100, 5, std::vector<std::uint8_t>(184, 1)),  // duplicate
      make_packet(0x100, 6, std::vector<std::uint8_t>(184, 3)),
      make_packet(0x101, 1),
      make_packet(0x100, 6, std::vector<std::uint8_t>(184, 4)),  // same CC, other bytes
      make_packet(0x101, 1),                                     // duplicate
      make_packet(0x100, 7),
      make_packet(0x100, 7),  // duplicate of a packet kept in the checker
      make_packet(0x101, 9)};
  for (const std::size_t block : {1u, 2u, 3u, 10u}) {
    ContinuityChecker copied, borrowed;
    std::vector<Packet> buffer;  // the caller's memory: refilled block by block
    for (std::size_t i = 0; i < seq.size(); i += block) {
      borrowed.keep_borrowed();
      buffer.assign(seq.size(), null_packet());  // what was there is gone
      for (std::size_t j = i; j < std::min(seq.size(), i + block); ++j) buffer[j] = seq[j];
      for (std::size_t j = i; j < std::min(seq.size(), i + block); ++j) {
        const CcStatus want = feed(copied, seq[j]);
        EXPECT_EQ(borrowed.check(*PacketView::parse(buffer[j].bytes), true), want)
            << "packet " << j << ", blocks of " << block;
      }
    }
    EXPECT_EQ(borrowed.errors(), copied.errors());
    EXPECT_EQ(borrowed.duplicates(), copied.duplicates());
    EXPECT_EQ(copied.duplicates(), 3u);
    EXPECT_EQ(copied.errors(), 2u);
  }
}
