// SPDX-License-Identifier: MIT
// docs/format/udp.md: datagram syntax, malformed input, fragments, sequence accounting.
#include "signts/live/datagram.hpp"

#include <gtest/gtest.h>

#include <numeric>

#include "signts/live/reassembly.hpp"

namespace signts::live {
namespace {

std::vector<std::uint8_t> unit_of(std::size_t payload) {
  std::vector<std::uint8_t> u = {2, static_cast<std::uint8_t>(payload >> 8),
                                 static_cast<std::uint8_t>(payload)};
  for (std::size_t i = 0; i < payload; ++i) u.push_back(static_cast<std::uint8_t>(i * 7 + 3));
  return u;
}

TEST(Datagram, HeaderRoundTripsAndMatchesTheTable) {
  DatagramHeader h{0x42, 0xBEEF, 0x1234, true, 3, 7};
  std::vector<std::uint8_t> b;
  write_datagram_header(b, h);
  ASSERT_EQ(b.size(), kFragmentHeaderSize);
  EXPECT_EQ(b, (std::vector<std::uint8_t>{0xB5, 0x18, 0x42, 0xBE, 0xEF, 0x12, 0x34, 3, 7}));
  b.push_back(9);
  auto v = parse_datagram(b);
  ASSERT_TRUE(v) << v.error().message();
  EXPECT_EQ(v->header, h);
  EXPECT_EQ(v->payload.size(), 1u);
  DatagramHeader whole{1, 2, 3, false, 0, 0};
  b.clear();
  write_datagram_header(b, whole);
  EXPECT_EQ(b.size(), kHeaderSize);
}

TEST(Datagram, MalformedInputIsAnErrorNamingThePlace) {
  struct Case {
    std::vector<std::uint8_t> bytes;
    core::ErrorCode code;
  };
  const std::vector<Case> cases = {
      {{}, core::ErrorCode::Truncated},
      {{0xB5, 0x10, 0, 0, 0, 0}, core::ErrorCode::Truncated},
      {{0xB5, 0x10, 0, 0, 0, 0, 0}, core::ErrorCode::Truncated},  // no payload
      {{0xB4, 0x10, 0, 0, 0, 0, 0, 1}, core::ErrorCode::BadMagic},
      {{0xB5, 0x20, 0, 0, 0, 0, 0, 1}, core::ErrorCode::UnsupportedVersion},
      {{0xB5, 0x18, 0, 0, 0, 0, 0, 1}, core::ErrorCode::Truncated},       // fragment pair cut
      {{0xB5, 0x18, 0, 0, 0, 0, 0, 0, 1, 5}, core::ErrorCode::BadCount},  // count 1
      {{0xB5, 0x18, 0, 0, 0, 0, 0, 4, 4, 5}, core::ErrorCode::BadCount},  // index == count
      {std::vector<std::uint8_t>(513, 0xB5), core::ErrorCode::BadValue},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    auto v = parse_datagram(cases[i].bytes);
    ASSERT_FALSE(v) << "case " << i;
    EXPECT_EQ(v.error().code, cases[i].code) << "case " << i << ": " << v.error().message();
  }
}

TEST(Datagram, V1SizedUnitIsOneDatagramOf510Bytes) {
  const auto u = unit_of(500);  // a v1 access unit: 503 bytes as a unit
  auto d = packetize_unit(u, 1, 10, 20);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].size(), 510u);
  EXPECT_EQ(d[0][1] & 0x08, 0);
}

TEST(Datagram, LargeUnitsSplitIntoFragmentsOfAtMost512AndReassembleInAnyOrder) {
  for (std::size_t size : {503u, 505u, 506u, 1270u, 4000u, 65538u}) {
    const auto u = unit_of(size - 3);
    auto d = packetize_unit(u, 9, 65534, 77);  // sequence numbers wrap inside the unit
    const std::size_t expect = size <= kMaxWholeUnit ? 1 : (size + 502) / 503;
    ASSERT_EQ(d.size(), expect) << size;
    if (expect == 1) continue;
    Reassembler r;
    std::vector<std::size_t> order(d.size());
    std::iota(order.begin(), order.end(), 0);
    std::reverse(order.begin(), order.end());
    std::optional<CompleteUnit> out;
    std::int64_t ref = 65536 + 65534;
    for (std::size_t i : order) {
      ASSERT_LE(d[i].size(), kMaxDatagram);
      auto v = parse_datagram(d[i]);
      ASSERT_TRUE(v);
      EXPECT_EQ(v->header.frame_number, 77);
      ASSERT_FALSE(out);
      out = r.push(v->header, unwrap16(v->header.sequence, ref), v->payload);
    }
    ASSERT_TRUE(out) << size;
    EXPECT_EQ(out->bytes, u);
    EXPECT_EQ(r.incomplete_units(), 0u);
  }
}

TEST(Datagram, AUnitMissingAFragmentIsDroppedAndCounted) {
  const auto a = unit_of(1500), b = unit_of(1500);
  auto da = packetize_unit(a, 1, 100, 0);
  auto db = packetize_unit(b, 1, static_cast<std::uint16_t>(100 + da.size()), 8);
  Reassembler r;
  std::int64_t ref = 65536 + 100;
  auto push = [&](const std::vector<std::uint8_t>& d) {
    auto v = parse_datagram(d);
    return r.push(v->header, unwrap16(v->header.sequence, ref), v->payload);
  };
  for (std::size_t i = 0; i + 1 < da.size(); ++i) EXPECT_FALSE(push(da[i]));  // last part lost
  std::optional<CompleteUnit> got;
  for (const auto& d : db) got = push(d);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->bytes, b);
  // The unit that lost a part is dropped once it is too old or on reset.
  r.reset();
  EXPECT_EQ(r.incomplete_units(), 1u);
}

TEST(Datagram, FragmentDisagreeingWithItsUnitDropsIt) {
  const auto a = unit_of(1500);
  auto d = packetize_unit(a, 1, 0, 0);
  Reassembler r;
  auto v0 = parse_datagram(d[0]);
  EXPECT_FALSE(r.push(v0->header, 0, v0->payload));
  auto v1 = parse_datagram(d[1]);
  DatagramHeader forged = v1->header;
  forged.fragment_count = 9;
  EXPECT_FALSE(r.push(forged, 1, v1->payload));
  EXPECT_EQ(r.inconsistent(), 1u);
}

TEST(Unwrap16, NearestValue) {
  EXPECT_EQ(unwrap16(5, 65536 + 65530), 65536 * 2 + 5);
  EXPECT_EQ(unwrap16(65530, 65536 * 2 + 5), 65536 + 65530);
  EXPECT_EQ(unwrap16(100, 100), 100);
}

TEST(SequenceWindow, CountsLossDuplicatesAndReorderingExactly) {
  SequenceWindow w;
  // 0..9999 (wrapping past 65535 on purpose: start at 60000) with every 7th lost,
  // pairs swapped every 11, and every 13th duplicated.
  std::vector<std::uint16_t> order;
  std::uint64_t lost = 0, dups = 0;
  for (std::uint32_t i = 0; i < 10000; ++i) {
    const auto s = static_cast<std::uint16_t>(60000 + i);
    if (i % 7 == 3 && i < 9990) {  // (a loss after the last arrival is invisible)
      ++lost;
      continue;
    }
    order.push_back(s);
    if (i % 13 == 5) {
      order.push_back(s);
      ++dups;
    }
  }
  for (std::size_t i = 10; i + 1 < order.size(); i += 11) std::swap(order[i], order[i + 1]);
  std::uint64_t seen_dups = 0;
  for (auto s : order)
    if (w.arrive(s) == SequenceVerdict::Duplicate) ++seen_dups;
  EXPECT_EQ(seen_dups, dups);
  EXPECT_EQ(w.lost_final(), lost);
}

TEST(SequenceWindow, HugeJumpsAndOldDatagramsStayBounded) {
  SequenceWindow w;
  w.arrive(0);
  // Over 1024 ahead: taken once a second datagram follows it (a long outage).
  EXPECT_EQ(w.arrive(30000), SequenceVerdict::Jump);
  EXPECT_EQ(w.arrive(30001), SequenceVerdict::New);
  EXPECT_EQ(w.lost_final(), 30000u);  // 1..30000 (the jump itself was dropped)
  EXPECT_EQ(w.arrive(5), SequenceVerdict::Late);
  EXPECT_EQ(w.arrive(30001), SequenceVerdict::Duplicate);
  EXPECT_EQ(w.arrive(29990), SequenceVerdict::New);  // within the window: it was not lost after all
  EXPECT_EQ(w.lost_final(), 29999u);
}

// One datagram with a number far ahead (bit error, forgery) used to move the
// window there: every later datagram of the session was "late" and dropped.
TEST(SequenceWindow, OneFarJumpDoesNotEndTheSession) {
  SequenceWindow w;
  for (std::uint16_t s = 0; s < 20; ++s) EXPECT_EQ(w.arrive(s), SequenceVerdict::New);
  EXPECT_EQ(w.arrive(30020), SequenceVerdict::Jump);
  for (std::uint16_t s = 20; s < 40; ++s) EXPECT_EQ(w.arrive(s), SequenceVerdict::New) << s;
  EXPECT_EQ(w.arrive(20000), SequenceVerdict::Jump);  // another lone one
  EXPECT_EQ(w.arrive(40), SequenceVerdict::New);
  EXPECT_EQ(w.lost_final(), 0u);
  EXPECT_EQ(w.highest(), 65536 + 40);
}

}  // namespace
}  // namespace signts::live
