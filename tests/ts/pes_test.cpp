// SPDX-License-Identifier: MIT
#include "signts/ts/pes.hpp"

#include <gtest/gtest.h>

#include "ts_test_util.hpp"

using namespace signts::ts;
using signts::core::ErrorCode;

namespace {
std::vector<PesPacket> reassemble(const std::vector<Packet>& packets, PesAssembler& a) {
  ContinuityChecker cc;
  std::vector<PesPacket> out;
  for (std::size_t i = 0; i < packets.size(); ++i) {
    auto v = PacketView::parse(packets[i].bytes);
    a.feed(*v, i, cc.check(*v), out);
  }
  a.flush(out);
  return out;
}
std::vector<std::uint8_t> ramp(std::size_t n) {
  std::vector<std::uint8_t> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<std::uint8_t>(i * 7 + 1);
  return v;
}
}  // namespace

TEST(PesWriter, WritesGoldenHeaderForPrivateStream1) {
  const std::vector<std::uint8_t> au{0xAA, 0xBB};
  auto pes = write_pes(au, Pts90k{0x1'2345'6789});
  ASSERT_TRUE(pes);
  const std::vector<std::uint8_t> golden{0x00, 0x00, 0x01,  // packet_start_code_prefix
                                         0xBD,              // stream_id private_stream_1
                                         0x00, 0x0A,        // PES_packet_length = 3 + 5 + 2
                                         0x84,              // '10', not scrambled, data_alignment_indicator 1
                                         0x80,              // PTS_DTS_flags '10'
                                         0x05,              // PES_header_data_length
                                         0x29,        // '0010', PTS[32..30]=100, marker   (PTS 0x1'2345'6789)
                                         0x8D, 0x15,  // PTS[29..15]=0x468A, marker
                                         0xCF, 0x13,  // PTS[14..0]=0x6789, marker
                                         0xAA, 0xBB};  // payload
  EXPECT_EQ(*pes, golden);
}

TEST(PesHeader, ParsesWhatTheWriterWrote) {
  auto pes = write_pes(ramp(10), Pts90k{kPtsWrap - 1});
  auto h = parse_pes_header(*pes);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->stream_id, 0xBD);
  EXPECT_TRUE(h->data_alignment);
  ASSERT_TRUE(h->pts);
  EXPECT_EQ(h->pts->ticks, kPtsWrap - 1);
  EXPECT_EQ(h->header_size, 14u);
  EXPECT_EQ(h->pes_packet_length, 18);
}

TEST(PesHeader, RejectsTruncationAtEveryByteOfTheHeader) {
  auto pes = write_pes(ramp(4), Pts90k{90000});
  int wrong = 0;
  for (std::size_t n = 0; n < 14; ++n) {
    auto h = parse_pes_header(std::span<const std::uint8_t>(pes->data(), n));
    wrong += h.ok() || h.error().code != ErrorCode::Truncated;
  }
  EXPECT_EQ(wrong, 0);
}

TEST(PesHeader, RejectsBadStartCodeMarkerAndFlags) {
  struct Case {
    const char* name;
    std::size_t at;
    std::uint8_t v;
  } cases[] = {{"start code", 2, 0x02},
               {"'10' bits", 6, 0x44},
               {"PTS_DTS_flags 01", 7, 0x40},
               {"PTS marker", 13, 0x12},
               {"header too short for PTS", 8, 2}};
  for (const auto& c : cases) {
    auto pes = *write_pes(ramp(4), Pts90k{90000});
    pes[c.at] = c.v;
    auto h = parse_pes_header(pes);
    ASSERT_FALSE(h) << c.name;
    EXPECT_EQ(h.error().code, ErrorCode::BadPes) << c.name;
  }
}

TEST(PesPacketizer, RefusesAccessUnitLargerThanOnePes) {
  PesPacketizer p(0x300);
  std::vector<Packet> out;
  auto r = p.packetize(std::vector<std::uint8_t>(kMaxPesPayloadWithPts + 1), Pts90k{0}, out);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::InvalidArgument);
  EXPECT_TRUE(p.packetize(std::vector<std::uint8_t>(kMaxPesPayloadWithPts), Pts90k{0}, out));
}

TEST(PesPacketizer, RoundTripsEverySizeUpTo600BytesThroughAssembler) {
  int mismatches = 0;
  PesPacketizer pz(0x300, 9);
  for (std::size_t n = 0; n <= 600; ++n) {
    std::vector<Packet> pk;
    ASSERT_TRUE(pz.packetize(ramp(n), Pts90k{static_cast<std::int64_t>(n) * 3600}, pk));
    mismatches += pk.size() != pes_packet_count(n);
    PesAssembler a;
    auto out = reassemble(pk, a);
    mismatches += !(out.size() == 1 && out[0].payload == ramp(n) && out[0].header.pts &&
                    out[0].header.pts->ticks == static_cast<std::int64_t>(n) * 3600);
  }
  EXPECT_EQ(mismatches, 0);
}

TEST(PesPacketizer, KeepsCcAcrossUnitsAndPusiOnlyOnFirstPacket) {
  PesPacketizer pz(0x300, 14);
  std::vector<Packet> pk;
  ASSERT_TRUE(pz.packetize(ramp(400), Pts90k{0}, pk));  // 414 bytes -> 3 packets
  ASSERT_TRUE(pz.packetize(ramp(10), Pts90k{0}, pk));
  ASSERT_EQ(pk.size(), 4u);
  const std::uint8_t want_cc[] = {14, 15, 0, 1};
  const bool want_pusi[] = {true, false, false, true};
  for (std::size_t i = 0; i < 4; ++i) {
    auto v = PacketView::parse(pk[i].bytes);
    EXPECT_EQ(v->cc(), want_cc[i]);
    EXPECT_EQ(v->pusi(), want_pusi[i]);
    EXPECT_EQ(v->pid(), 0x300);
  }
  auto last = PacketView::parse(pk[2].bytes);
  EXPECT_TRUE(last->has_adaptation_field());  // stuffing in the last packet
  EXPECT_EQ(last->payload().size(), 414u - 2 * 184u);
}

TEST(PesAssembler, DropsUnitHitByCcErrorAndResyncsAtNextStart) {
  PesPacketizer pz(0x300);
  std::vector<Packet> pk;
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(pz.packetize(ramp(500), Pts90k{i * 3000}, pk));  // 3 packets each
  pk.erase(pk.begin() + 4);  // lose the middle packet of unit 1
  PesAssembler a;
  auto out = reassemble(pk, a);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].header.pts->ticks, 0);
  EXPECT_EQ(out[1].header.pts->ticks, 6000);
  EXPECT_EQ(a.stats().pes_dropped, 1u);
  EXPECT_EQ(a.stats().cc_errors, 1u);
}

TEST(PesAssembler, StartsMidStreamAndIgnoresDuplicates) {
  PesPacketizer pz(0x300);
  std::vector<Packet> pk;
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(pz.packetize(ramp(300), Pts90k{i * 3000}, pk));  // 2 packets each
  pk.erase(pk.begin());              // start in the middle of unit 0
  pk.insert(pk.begin() + 2, pk[1]);  // duplicate a packet of unit 1
  PesAssembler a;
  auto out = reassemble(pk, a);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].payload, ramp(300));
  EXPECT_EQ(a.stats().packets_before_start, 1u);
}

TEST(PesAssembler, DropsTransportErrorAndScrambledPackets) {
  PesPacketizer pz(0x300);
  std::vector<Packet> pk;
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(pz.packetize(ramp(100), Pts90k{i}, pk));
  pk[0].bytes[1] |= 0x80;  // transport_error_indicator
  pk[1].bytes[3] |= 0x80;  // transport_scrambling_control 10
  PesAssembler a;
  auto out = reassemble(pk, a);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(a.stats().transport_errors, 1u);
  EXPECT_EQ(a.stats().scrambled, 1u);
}
