// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include "golden.hpp"
#include "signts/codec/codec.hpp"
#include "signts/codec/generator.hpp"

using namespace signts::codec;
using signts::core::ErrorCode;

namespace {
StreamHeader sample_header() {
  GeneratorOptions o;
  o.seconds = 0.04;
  StreamHeader h = StreamHeader::for_clip(generate_motion(o), CodecId::V1);
  h.tables.push_back({7, {1, 2, 3}});
  return h;
}
}  // namespace

TEST(StreamHeader, WriteThenParseRoundTrips) {
  const StreamHeader h = sample_header();
  const auto bytes = write_stream_header(h);
  EXPECT_EQ(bytes.size(), 4 + 10 + 78 * 16 + 1 + 6 + 4u);  // magic, fixed fields, bones, tables, crc
  auto back = parse_stream_header(bytes);
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(*back, h);
}

TEST(StreamHeader, FixedFieldsHaveTheDocumentedLayout) {
  const auto b = write_stream_header(sample_header());
  EXPECT_EQ(std::string(b.begin(), b.begin() + 4), "SGNT");  // magic
  EXPECT_EQ(b[4], 1);                                        // format_version
  EXPECT_EQ(b[5], 1);                                        // codec_id v1
  EXPECT_EQ(b[6], 0);                                        // header_flags
  EXPECT_EQ((b[7] << 8) | b[8], 25);                         // fps_num
  EXPECT_EQ((b[9] << 8) | b[10], 1);                         // fps_den
  EXPECT_EQ(b[11], 1);                                       // frames_per_au
  EXPECT_EQ(b[12], 1);                                       // skeleton_id
  EXPECT_EQ(b[13], 78);                                      // bone_count
}

TEST(StreamHeader, TruncationAtEveryByteIsATruncatedError) {
  const auto bytes = write_stream_header(sample_header());
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    auto r = parse_stream_header(std::span(bytes).first(n));
    ASSERT_FALSE(r) << n;
    EXPECT_TRUE(r.error().code == ErrorCode::Truncated || r.error().code == ErrorCode::BadCount)
        << n << ": " << r.error().detail;
    EXPECT_LE(r.error().where.byte_offset, n) << n;
  }
}

TEST(StreamHeader, MalformedFieldsGiveSpecificErrors) {
  const auto good = write_stream_header(sample_header());
  struct Case {
    const char* name;
    std::size_t at;
    std::uint8_t value;
    ErrorCode code;
    bool fix_crc;
  };
  const Case cases[] = {
      {"wrong magic", 0, 'X', ErrorCode::BadMagic, false},
      {"unknown version", 4, 2, ErrorCode::UnsupportedVersion, false},
      {"unknown codec", 5, 9, ErrorCode::BadValue, false},
      {"zero frame rate", 8, 0, ErrorCode::BadValue, false},
      {"zero frames per AU", 11, 0, ErrorCode::BadValue, false},
      {"unknown skeleton", 12, 2, ErrorCode::BadValue, false},
      {"bad bone count", 13, 77, ErrorCode::BadCount, false},
      {"flipped data bit", 40, 0x55, ErrorCode::CrcMismatch, false},
  };
  for (const auto& c : cases) {
    auto b = good;
    b[c.at] = c.value;
    auto r = parse_stream_header(b);
    ASSERT_FALSE(r) << c.name;
    EXPECT_EQ(r.error().code, c.code) << c.name << ": " << r.error().detail;
  }
  auto longer = good;
  longer.push_back(0);
  EXPECT_EQ(parse_stream_header(longer).error().code, ErrorCode::BadCount);
}

TEST(Units, SplitFindsEveryUnitAndRejectsBrokenFraming) {
  std::vector<std::uint8_t> s;
  const std::uint8_t a[] = {1, 2, 3};
  append_unit(s, UnitType::AccessUnit, a);
  append_unit(s, UnitType::StreamHeader, {});
  auto units = split_units(s);
  ASSERT_TRUE(units);
  ASSERT_EQ(units->size(), 2u);
  EXPECT_EQ((*units)[0].payload.size(), 3u);
  EXPECT_EQ((*units)[1].offset, 6u);
  for (std::size_t n = 1; n < 6; ++n)
    EXPECT_EQ(split_units(std::span(s).first(n)).error().code, ErrorCode::Truncated) << n;
  s[6] = 9;
  auto bad = split_units(s);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::BadValue);
  EXPECT_EQ(bad.error().where.byte_offset, 6u);
}

TEST(StreamFormat, GoldenHeaderIsKeptForever) {
  // tests/golden/v1/header_generated.bin: stream_header() of the 1-frame generated clip, v1.
  GeneratorOptions o;
  o.seconds = 0.04;
  const auto bytes = write_stream_header(StreamHeader::for_clip(generate_motion(o), CodecId::V1));
  signts::test::expect_matches_golden("v1/header_generated.bin", bytes);
  EXPECT_TRUE(
      parse_stream_header(signts::test::read_bytes(signts::test::golden_path("v1/header_generated.bin"))));
}
