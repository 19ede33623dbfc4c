// SPDX-License-Identifier: MIT
#include "signts/ts/section.hpp"

#include <gtest/gtest.h>

#include "signts/core/crc32.hpp"
#include "ts_test_util.hpp"

using namespace signts::ts;
using signts::core::ErrorCode;

namespace {
// A long-form section with `body` bytes between the 8-byte header and the CRC.
std::vector<std::uint8_t> make_section(std::uint8_t table_id, std::size_t body, std::uint8_t fill = 0x11) {
  const std::size_t len = 5 + body + 4;
  std::vector<std::uint8_t> s{table_id,
                              static_cast<std::uint8_t>(0xB0 | (len >> 8)),
                              static_cast<std::uint8_t>(len),
                              0x00,
                              0x01,
                              0xC1,
                              0x00,
                              0x00};
  s.insert(s.end(), body, fill);
  const std::uint32_t crc = signts::core::crc32_mpeg2(s);
  for (int k = 3; k >= 0; --k) s.push_back(static_cast<std::uint8_t>(crc >> (8 * k)));
  return s;
}

std::vector<Section> assemble(const std::vector<Packet>& packets, SectionAssembler& a) {
  ContinuityChecker cc;
  std::vector<Section> out;
  for (std::size_t i = 0; i < packets.size(); ++i) {
    auto v = PacketView::parse(packets[i].bytes);
    a.feed(*v, i, cc.check(*v), out);
  }
  return out;
}
}  // namespace

TEST(SectionPacketizer, WritesPointerFieldAndFfFill) {
  SectionPacketizer sp(0x1000, 4);
  std::vector<Packet> pk;
  const auto s = make_section(0x02, 10);
  sp.packetize(s, pk);
  ASSERT_EQ(pk.size(), 1u);
  const auto& b = pk[0].bytes;
  EXPECT_EQ(b[1], 0x50);  // PUSI, PID 0x1000 high bits
  EXPECT_EQ(b[3], 0x14);  // payload only, CC 4
  EXPECT_EQ(b[4], 0x00);  // pointer_field
  EXPECT_EQ(b[5], 0x02);  // table_id
  EXPECT_EQ(b[5 + s.size()], 0xFF);
  EXPECT_EQ(b[187], 0xFF);
  EXPECT_EQ(sp.next_cc(), 5);
}

TEST(SectionAssembler, RoundTripsSectionsOfEverySizeUpToTheLimit) {
  int mismatches = 0;
  for (std::size_t body = 0; body + 12 <= 1024; body += 7) {
    SectionPacketizer sp(0x100);
    std::vector<Packet> pk;
    const auto s = make_section(0x02, body, static_cast<std::uint8_t>(body));
    sp.packetize(s, pk);
    sp.packetize(s, pk);
    mismatches += pk.size() != 2 * section_packet_count(s.size());
    SectionAssembler a;
    auto out = assemble(pk, a);
    mismatches += !(out.size() == 2 && out[0].bytes == s && out[1].bytes == s);
  }
  EXPECT_EQ(mismatches, 0);
}

TEST(SectionAssembler, ReadsSeveralSectionsInOnePacketAndOneAfterPointer) {
  const auto s1 = make_section(0x02, 3, 0x01), s2 = make_section(0x02, 4, 0x02), s3 = make_section(0x02, 200);
  // Packet 0: pointer 0, s1, s2, start of s3. Packet 1: rest of s3.
  std::vector<std::uint8_t> stream{0x00};
  for (const auto* s : {&s1, &s2, &s3}) stream.insert(stream.end(), s->begin(), s->end());
  std::vector<Packet> pk;
  std::size_t taken = 0;
  pk.push_back(
      build_packet(PacketFields{.pid = 0x100, .pusi = true, .cc = 0}, stream, taken, Fill::PayloadStuffing));
  std::vector<std::uint8_t> rest(stream.begin() + static_cast<std::ptrdiff_t>(taken), stream.end());
  pk.push_back(build_packet(PacketFields{.pid = 0x100, .cc = 1}, rest, taken, Fill::PayloadStuffing));
  SectionAssembler a;
  auto out = assemble(pk, a);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].bytes, s1);
  EXPECT_EQ(out[1].bytes, s2);
  EXPECT_EQ(out[2].bytes, s3);
}

namespace {
// Copies of `s`, each damaged in other bytes (as bit errors in a weak signal do); {} is a good copy.
std::vector<Packet> damaged_copies(const std::vector<std::uint8_t>& s,
                                   const std::vector<std::vector<std::size_t>>& flips) {
  SectionPacketizer sp(0x100);
  std::vector<Packet> pk;
  for (const auto& positions : flips) {
    auto copy = s;
    for (std::size_t p : positions) copy[p] ^= 0x5A;
    sp.packetize(copy, pk);
  }
  return pk;
}
}  // namespace

TEST(SectionAssembler, RebuildsATableFromDamagedCopiesByMajorityAndCrc) {
  const auto s = make_section(0x02, 300, 0x3C);
  // Every copy fails its CRC; no byte is damaged in more than one copy.
  SectionAssembler a;
  auto out = assemble(damaged_copies(s, {{20}, {56, 63, 250}, {9, 300}}), a);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out[0].repaired);
  EXPECT_EQ(out[0].bytes, s);
  EXPECT_EQ(a.stats().crc_errors, 3u);
  EXPECT_EQ(a.stats().repaired, 1u);
}

TEST(SectionAssembler, RepairNeedsThreeCopiesAndAMajorityThatPassesTheCrc) {
  const auto s = make_section(0x02, 100);
  {
    SectionAssembler a;  // two copies: no vote
    EXPECT_TRUE(assemble(damaged_copies(s, {{20}, {30}}), a).empty());
  }
  {
    SectionAssembler
        a;  // the same byte damaged the same way in 2 of 3: the majority is wrong, CRC refuses it
    EXPECT_TRUE(assemble(damaged_copies(s, {{20}, {20}, {30}}), a).empty());
    EXPECT_EQ(a.stats().repaired, 0u);
  }
  {
    SectionAssembler a;  // a good copy (no flips) in between forgets the damaged ones
    auto out = assemble(damaged_copies(s, {{20}, {30}, {}, {40}, {50}}), a);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_FALSE(out[0].repaired);
  }
}

TEST(SectionAssembler, CountsBadCrcAndDropsTheSection) {
  auto s = make_section(0x02, 20);
  s[12] ^= 0x01;
  SectionPacketizer sp(0x100);
  std::vector<Packet> pk;
  sp.packetize(s, pk);
  SectionAssembler a;
  EXPECT_TRUE(assemble(pk, a).empty());
  EXPECT_EQ(a.stats().crc_errors, 1u);
}

TEST(SectionAssembler, DropsSectionCutByCcError) {
  SectionPacketizer sp(0x100);
  std::vector<Packet> pk;
  const auto big = make_section(0x02, 400);  // 3 packets
  sp.packetize(big, pk);
  sp.packetize(make_section(0x02, 5), pk);
  pk.erase(pk.begin() + 1);
  SectionAssembler a;
  auto out = assemble(pk, a);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(a.stats().dropped, 1u);
}

TEST(Section, ValidateRejectsLengthPastBufferAndOverLimit) {
  auto s = make_section(0x02, 10);
  auto cut = std::vector<std::uint8_t>(s.begin(), s.end() - 1);
  EXPECT_EQ(validate_section(cut).error().code, ErrorCode::BadSection);
  auto big = make_section(0x02, 1100);
  EXPECT_EQ(validate_section(big).error().code, ErrorCode::BadSection);
  EXPECT_TRUE(validate_section(make_section(0x40, 1100)));  // private tables may reach 4096
  EXPECT_EQ(validate_section(std::vector<std::uint8_t>{0x02, 0xB0}).error().code, ErrorCode::Truncated);
}

TEST(SectionAssembler, SurvivesPointerFieldPastThePacket) {
  std::vector<std::uint8_t> payload(184, 0x00);
  payload[0] = 200;  // pointer_field beyond the payload
  std::size_t taken = 0;
  std::vector<Packet> pk{build_packet(PacketFields{.pid = 0x100, .pusi = true}, payload, taken)};
  SectionAssembler a;
  EXPECT_TRUE(assemble(pk, a).empty());
  EXPECT_EQ(a.stats().bad_sections, 1u);
}
