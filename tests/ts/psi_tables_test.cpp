// SPDX-License-Identifier: MIT
#include "signts/ts/psi_tables.hpp"

#include <gtest/gtest.h>

#include "signts/core/crc32.hpp"
#include "signts/ts/section.hpp"

using namespace signts::ts;
using signts::core::ErrorCode;

namespace {
PmtTable sample_pmt() {
  PmtTable t;
  t.program_number = 0x0401;
  t.version = 7;
  t.pcr_pid = 0x0100;
  t.descriptors = {Descriptor{0x09, {0x01, 0x00, 0xE1, 0x23}}};  // CA descriptor
  t.streams = {PmtStream{0x1B, 0x0100, {}},
               PmtStream{0x03, 0x0101, {Descriptor{0x0A, {'f', 'r', 'a', 0x00}}}},
               PmtStream{0x06, 0x0102, {Descriptor{0xFD, {0x00, 0x01, 0x02}}, Descriptor{0x52, {0x07}}}}};
  return t;
}
}  // namespace

TEST(PsiTables, PmtRoundTripsThroughLibdvbpsiByteForByte) {
  const PmtTable t = sample_pmt();
  auto s = generate_pmt(t);
  ASSERT_TRUE(s) << s.error().detail;
  EXPECT_EQ(s->size(), pmt_section_size(t));
  EXPECT_EQ(signts::core::crc32_mpeg2(*s), 0u);
  auto back = decode_pmt(*s);
  ASSERT_TRUE(back) << back.error().detail;
  EXPECT_EQ(*back, t);
  auto again = generate_pmt(*back);
  EXPECT_EQ(*again, *s);
}

TEST(PsiTables, GoldenPmtSectionBytes) {
  PmtTable t;
  t.program_number = 1;
  t.version = 3;
  t.pcr_pid = 0x100;
  t.streams = {PmtStream{0x06, 0x0123, {make_registration_descriptor(kMotionFormatId)}}};
  auto s = generate_pmt(t);
  ASSERT_TRUE(s);
  const std::vector<std::uint8_t> head{0x02,        // table_id TS_program_map_section
                                       0xB0, 0x18,  // syntax 1, '0', reserved 11, section_length 24
                                       0x00, 0x01,  // program_number 1
                                       0xC7,        // reserved 11, version 3, current_next 1
                                       0x00, 0x00,  // section_number, last_section_number
                                       0xE1, 0x00,  // reserved 111, PCR_PID 0x100
                                       0xF0, 0x00,  // reserved 1111, program_info_length 0
                                       0x06,        // stream_type private PES
                                       0xE1, 0x23,  // reserved 111, elementary_PID 0x123
                                       0xF0, 0x06,  // reserved 1111, ES_info_length 6
                                       0x05, 0x04, 'S', 'G', 'N', 'T'};  // registration_descriptor 'SGNT'
  ASSERT_EQ(s->size(), head.size() + 4);
  EXPECT_EQ(std::vector<std::uint8_t>(s->begin(), s->begin() + static_cast<std::ptrdiff_t>(head.size())),
            head);
}

TEST(PsiTables, PatRoundTrips) {
  PatTable p{0x1234, 31, true, {{0, 0x10}, {1, 0x1000}, {2, 0x1001}}};
  auto s = generate_pat(p);
  ASSERT_TRUE(s);
  auto back = decode_pat(*s);
  ASSERT_TRUE(back) << back.error().detail;
  EXPECT_EQ(*back, p);
}

TEST(PsiTables, RejectsPmtLargerThanOneSection) {
  PmtTable t = sample_pmt();
  for (std::uint16_t i = 0; i < 60; ++i)
    t.streams.push_back(PmtStream{
        0x06, static_cast<std::uint16_t>(0x200 + i), {Descriptor{0xFE, std::vector<std::uint8_t>(12, 1)}}});
  auto s = generate_pmt(t);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::SectionTooLong);
}

TEST(PsiTables, DecodeRejectsBadCrcAndWrongTable) {
  auto s = *generate_pmt(sample_pmt());
  auto bad = s;
  bad[10] ^= 0xFF;
  EXPECT_EQ(decode_pmt(bad).error().code, ErrorCode::CrcMismatch);
  EXPECT_EQ(decode_pat(s).error().code, ErrorCode::BadSection);
}

TEST(PsiTables, KeepsEmptyDescriptors) {
  PmtTable t = sample_pmt();
  t.streams[0].descriptors.push_back(Descriptor{0x7F, {}});
  auto s = generate_pmt(t);
  ASSERT_TRUE(s);
  auto back = decode_pmt(*s);
  ASSERT_TRUE(back);
  EXPECT_EQ(*back, t);
}

TEST(Descriptors, MaxBitrateIsIn50BytePerSecondUnits) {
  const Descriptor d = make_max_bitrate_descriptor(200'000);
  EXPECT_EQ(d.tag, 0x0E);
  EXPECT_EQ(d.data, (std::vector<std::uint8_t>{0xC0, 0x01, 0xF4}));  // 500 units x 400 bit/s
  EXPECT_DOUBLE_EQ(*max_bitrate_bps({d}), 200'000);
  EXPECT_EQ(registration_format({make_registration_descriptor(kMotionFormatId)}), kMotionFormatId);
}

TEST(Descriptors, ClassifiesCommonStreams) {
  EXPECT_EQ(classify_stream(PmtStream{0x1B, 1, {}}), StreamKind::Video);
  EXPECT_EQ(classify_stream(PmtStream{0x0F, 1, {}}), StreamKind::Audio);
  EXPECT_EQ(classify_stream(PmtStream{0x06, 1, {Descriptor{0x6A, {0}}}}), StreamKind::Audio);
  EXPECT_EQ(classify_stream(PmtStream{0x06, 1, {Descriptor{0x56, {}}}}), StreamKind::Subtitle);
  EXPECT_EQ(classify_stream(PmtStream{0x06, 1, {make_registration_descriptor(kMotionFormatId)}}),
            StreamKind::Motion);
  EXPECT_EQ(classify_stream(PmtStream{0x86, 1, {}}), StreamKind::Data);
}
