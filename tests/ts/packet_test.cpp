// SPDX-License-Identifier: MIT
#include "signts/ts/packet.hpp"

#include <gtest/gtest.h>

#include "ts_test_util.hpp"

using namespace signts::ts;
using signts::core::ErrorCode;

namespace {
std::vector<std::uint8_t> golden_pcr_packet() {
  std::vector<std::uint8_t> b(188, 0xFF);
  b[0] = 0x47;  // sync_byte
  b[1] = 0x41;  // TEI 0, PUSI 1, priority 0, PID[12..8] = 0x01
  b[2] = 0x00;  // PID[7..0]: PID 0x0100
  b[3] = 0x37;  // scrambling 00, afc 11 (AF + payload), CC 7
  b[4] = 0x07;  // adaptation_field_length 7
  b[5] = 0x50;  // discontinuity 0, random_access 1, priority 0, PCR_flag 1
  // PCR base 0x123456789 (33 bits), reserved 111111, extension 0x12B (9 bits)
  b[6] = 0x91;   // base[32..25]
  b[7] = 0xA2;   // base[24..17]
  b[8] = 0xB3;   // base[16..9]
  b[9] = 0xC4;   // base[8..1]
  b[10] = 0xFF;  // base[0]=1, reserved 111111, ext[8]=1
  b[11] = 0x2B;  // ext[7..0]
  for (std::size_t i = 12; i < 188; ++i) b[i] = static_cast<std::uint8_t>(i);  // payload
  return b;
}
}  // namespace

TEST(PacketView, ReadsEveryHeaderFieldOfGoldenPacket) {
  const auto b = golden_pcr_packet();
  auto v = PacketView::parse(b);
  ASSERT_TRUE(v) << v.error().detail;
  EXPECT_EQ(v->pid(), 0x0100);
  EXPECT_TRUE(v->pusi());
  EXPECT_FALSE(v->transport_error());
  EXPECT_EQ(v->cc(), 7);
  EXPECT_EQ(v->adaptation_field_control(), 3);
  EXPECT_EQ(v->adaptation_field_length(), 7);
  EXPECT_TRUE(v->random_access_indicator());
  EXPECT_FALSE(v->discontinuity_indicator());
  ASSERT_TRUE(v->pcr());
  EXPECT_EQ(v->pcr()->base(), 0x123456789);
  EXPECT_EQ(v->pcr()->extension(), 0x12B);
  EXPECT_EQ(v->payload().size(), 176u);
  EXPECT_EQ(v->payload()[0], 12);
}

TEST(PacketBuilder, WritesGoldenPcrPacketByteForByte) {
  const auto golden = golden_pcr_packet();
  PacketFields f;
  f.pid = 0x0100;
  f.pusi = true;
  f.cc = 7;
  f.random_access = true;
  f.pcr = Pcr27M::from_fields(0x123456789, 0x12B);
  std::vector<std::uint8_t> payload(golden.begin() + 12, golden.end());
  std::size_t taken = 0;
  const Packet p = build_packet(f, payload, taken);
  EXPECT_EQ(taken, 176u);
  EXPECT_EQ(std::vector<std::uint8_t>(p.bytes.begin(), p.bytes.end()), golden);
}

TEST(PacketBuilder, StuffsShortPayloadThroughAdaptationFieldForEveryLength) {
  int mismatches = 0;
  for (std::size_t n = 0; n <= 184; ++n) {
    std::vector<std::uint8_t> payload(n, 0x5A);
    std::size_t taken = 0;
    const Packet p = build_packet(PacketFields{.pid = 0x200, .cc = 3}, payload, taken);
    auto v = PacketView::parse(p.bytes);
    const bool ok = v && taken == n && v->payload().size() == n && v->pid() == 0x200 &&
                    (n > 0 || v->adaptation_field_control() == 2);
    mismatches += !ok;
  }
  EXPECT_EQ(mismatches, 0);
}

TEST(PacketBuilder, PadsSectionPayloadWithFfInsteadOfAdaptationField) {
  std::vector<std::uint8_t> payload{0x00, 0x02, 0xB0};
  std::size_t taken = 0;
  const Packet p =
      build_packet(PacketFields{.pid = 0x20, .pusi = true}, payload, taken, Fill::PayloadStuffing);
  auto v = PacketView::parse(p.bytes);
  ASSERT_TRUE(v);
  EXPECT_FALSE(v->has_adaptation_field());
  EXPECT_EQ(v->payload().size(), 184u);
  EXPECT_EQ(v->payload()[3], 0xFF);
}

TEST(PacketView, PcrSurvivesBuildAndParseAtWrapEdges) {
  int mismatches = 0;
  for (std::int64_t ticks : {std::int64_t{0}, std::int64_t{299}, std::int64_t{300}, kPcrWrap - 1,
                             std::int64_t{27'000'000} * 3600, kPcrWrap / 2 + 12345}) {
    std::size_t taken = 0;
    const Packet p = build_packet(PacketFields{.pid = 0x31, .pcr = Pcr27M{ticks}}, {}, taken);
    auto v = PacketView::parse(p.bytes);
    mismatches += !(v && v->pcr() && v->pcr()->ticks == ticks);
  }
  EXPECT_EQ(mismatches, 0);
}

TEST(PacketView, NullPacketParses) {
  const Packet n = null_packet();
  auto v = PacketView::parse(n.bytes);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->pid(), kNullPid);
  EXPECT_EQ(v->payload().size(), 184u);
}

struct Corruption {
  const char* name;
  std::size_t offset;
  std::uint8_t value;
  ErrorCode expected;
};

TEST(PacketView, RejectsEachCorruptionWithItsOwnCode) {
  const Corruption table[] = {
      {"bad sync", 0, 0x48, ErrorCode::BadSyncByte},
      {"afc 00 reserved", 3, 0x07, ErrorCode::BadAdaptationField},
      {"AF length 184 with payload", 4, 184, ErrorCode::BadAdaptationField},
      {"AF length 183 with payload", 4, 183, ErrorCode::BadAdaptationField},
      {"PCR flag in a 3-byte AF", 4, 3, ErrorCode::BadAdaptationField},
  };
  for (const auto& c : table) {
    auto b = golden_pcr_packet();
    b[c.offset] = c.value;
    auto v = PacketView::parse(b);
    ASSERT_FALSE(v) << c.name;
    EXPECT_EQ(v.error().code, c.expected) << c.name;
  }
}

TEST(PacketView, RejectsTruncationAtEveryLength) {
  const auto b = golden_pcr_packet();
  int wrong = 0;
  for (std::size_t n = 0; n < 188; ++n) {
    auto v = PacketView::parse(std::span<const std::uint8_t>(b.data(), n));
    wrong += v.ok() || v.error().code != ErrorCode::Truncated;
  }
  EXPECT_EQ(wrong, 0);
}

TEST(PacketView, AcceptsAdaptationOnlyPacketWith183Bytes) {
  auto b = golden_pcr_packet();
  b[3] = 0x27;  // afc 10: adaptation field only
  b[4] = 183;
  auto v = PacketView::parse(b);
  ASSERT_TRUE(v);
  EXPECT_TRUE(v->payload().empty());
}

TEST(Clock, UnwrapperCountsOnThroughPtsWrap) {
  Unwrapper u(kPtsWrap);
  EXPECT_EQ(u.unwrap(kPtsWrap - 10), kPtsWrap - 10);
  EXPECT_EQ(u.unwrap(5), kPtsWrap + 5);
  EXPECT_EQ(u.unwrap(kPtsWrap - 1), kPtsWrap - 1);  // small step back stays near
  EXPECT_EQ(wrap_delta(kPtsWrap - 1, 2, kPtsWrap), 3);
  EXPECT_EQ(Pts90k{kPtsWrap + 7}.wire_value(), 7);
  EXPECT_EQ(to_pts(to_pcr(Pts90k{123456})).ticks, 123456);
}

// Two recordings joined, the second made just before a wrap (26.5 h into a
// broadcast): the nearest unwrap of its first PTS is negative, which demux
// wrote into the BAF (`frame 175 BFLR -145592`) and no reader took back. It is
// read as a step forward instead.
TEST(Clock, UnwrapperNeverGoesBelowZero) {
  Unwrapper u(kPtsWrap);
  EXPECT_EQ(u.unwrap(129600), 129600);  // 1.44 s
  const std::int64_t late = kPtsWrap - 3 * 90000;  // 3 s before the wrap
  EXPECT_EQ(u.unwrap(late), late);
  EXPECT_EQ(u.unwrap(late + 3600), late + 3600);
  EXPECT_EQ(u.unwrap(1800), kPtsWrap + 1800);  // and on through the wrap
}
