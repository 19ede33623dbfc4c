// SPDX-License-Identifier: MIT
// v2 tables: statistics, derived component tables, table syntax, tables files
// and the summary for `signts info` (docs/format/v2.md §4-§5).
#include "signts/codec/v2_tables.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "signts/codec/codec.hpp"
#include "signts/codec/generator.hpp"
#include "signts/codec/quantize.hpp"
#include "v1/v1_frame.hpp"
#include "v2/v2_frame.hpp"

namespace signts::codec {
namespace {
using core::ErrorCode;

Clip short_clip(double seconds = 2, std::uint32_t seed = 1) {
  return generate_motion({seconds, {25, 1}, seed});
}

V2Statistics clip_statistics(const Clip& clip, DefaultSource d = DefaultSource::RestPose) {
  V2StatisticsBuilder b(clip.skeleton);
  b.add(clip);
  return b.finish(d);
}

TEST(V2Tables, StatisticsOfRestPoseClipAreZeroAndDefaultsAreRestCodes) {
  Clip clip;
  clip.frames.assign(10, rest_frame(clip.skeleton));
  const V2Statistics s = clip_statistics(clip);
  EXPECT_EQ(s.frames, 10u);
  std::size_t nonzero = 0;
  for (const auto& bone : s.stddev)
    for (float v : bone) nonzero += v != 0.0f;
  EXPECT_EQ(nonzero, 0u);
  const V2ComponentTable t = derive_components(s, 0.02f);
  EXPECT_EQ(t.transmitted_count(), 0u);  // the generator's rest pose has a non-zero w everywhere
}

TEST(V2Tables, GeneratedMotionTransmitsMovingComponentsOnly) {
  const V2Statistics s = clip_statistics(short_clip(4));
  const V2ComponentTable t = derive_components(s, 0.02f);
  std::size_t mismatches = 0;
  for (std::size_t b = 0; b < kBoneCount; ++b)
    for (std::size_t c = 0; c < 4; ++c) mismatches += t.transmitted[b][c] != (s.stddev[b][c] >= 0.02f);
  EXPECT_EQ(mismatches, 0u);
  EXPECT_GT(t.transmitted_count(), 0u);
  EXPECT_LT(t.transmitted_count(), 4 * kBoneCount);
  EXPECT_EQ(derive_components(s, 0.0f).transmitted_count(), 4 * kBoneCount);
  EXPECT_EQ(derive_components(s, 1.0f).transmitted_count(), 0u);
}

TEST(V2Tables, MeanDefaultsAreTheQuantisedMean) {
  Clip clip;
  clip.frames.assign(4, rest_frame(clip.skeleton));
  // Rotate bone 40 by 90 degrees about X in every frame: mean qx = sin(45 deg), rest qx = 0.
  for (Frame& f : clip.frames) {
    f.bones[40].x_axis = {1, 0, 0};
    f.bones[40].y_axis = {0, 0, 1};
    f.bones[40].z_axis = {0, -1, 0};
  }
  const V2Statistics mean = clip_statistics(clip, DefaultSource::Mean);
  const V2Statistics rest = clip_statistics(clip, DefaultSource::RestPose);
  const unsigned bits = v1::quat_bits(40);
  EXPECT_EQ(mean.default_code[40][0], quantize_quat_component(std::sqrt(0.5f), bits));
  EXPECT_EQ(rest.default_code[40][0],
            quantize_quat_component(v2::component_values(clip.skeleton.rest[40])[0], bits));
  EXPECT_EQ(mean.stddev[40][0], 0.0f);
}

TEST(V2Tables, InvalidGroupsStillCountBecauseTheReceiverShowsThem) {
  // Invalid frames carry held or eased values, and the receiver animates them; leaving
  // them out would replace a body that is never "valid" by its rest pose and move the
  // valid hands by a metre (seen on real keypoint clips).
  const Clip valid = short_clip(1);
  Clip clip = valid;
  for (Frame& f : clip.frames) f.valid = 0;  // nothing captured
  const V2Statistics s = clip_statistics(clip);
  EXPECT_EQ(s.frames, 25u);
  EXPECT_EQ(s, clip_statistics(valid));
  EXPECT_GT(derive_components(s, 0.02f).transmitted_count(), 0u);
}

TEST(V2Tables, TablesRoundTripThroughTheirSyntax) {
  const V2Statistics s = clip_statistics(short_clip(), DefaultSource::Mean);
  const V2ComponentTable t = derive_components(s, 0.02f);
  const V2Parameters p{0.03f, 0.05f, 0.95f, DefaultSource::Mean};
  EXPECT_EQ(*parse_v2_statistics(make_table(s)), s);
  EXPECT_EQ(*parse_v2_components(make_table(t)), t);
  EXPECT_EQ(*parse_v2_parameters(make_table(p)), p);
  EXPECT_EQ(make_table(t).data.size(), 2 + kBoneCount + 2 * (4 * kBoneCount - t.transmitted_count()));
}

TEST(V2Tables, ParametersTableBytesAreAsDocumented) {
  const CodecTable t = make_table(V2Parameters{});
  const std::vector<std::uint8_t> want = {0x01,                    // table_version
                                          0x3C, 0xA3, 0xD7, 0x0A,  // stddev_threshold 0.02f
                                          0x3D, 0xCC, 0xCC, 0xCD,  // zero_interval 0.1f
                                          0x3F, 0x66, 0x66, 0x66,  // one_interval 0.9f
                                          0x01};                   // default_source mean
  EXPECT_EQ(t.tag, 0x20);
  EXPECT_EQ(t.data, want);
}

struct TableCorruption {
  const char* name;
  std::size_t offset;
  std::uint8_t value;
  ErrorCode code;
};

TEST(V2Tables, ComponentTableCorruptionsGiveSpecificErrors) {
  V2ComponentTable t;  // nothing transmitted, every default the rest code 0.0 except w = 1.0
  for (std::size_t b = 0; b < kBoneCount; ++b)
    for (std::size_t c = 0; c < 4; ++c)
      t.default_code[b][c] =
          static_cast<std::uint16_t>(c == 3 ? quat_max_code(v1::quat_bits(b)) : quat_scale(v1::quat_bits(b)));
  const CodecTable good = make_table(t);
  ASSERT_TRUE(parse_v2_components(good));
  const TableCorruption cases[] = {
      {"version", 0, 2, ErrorCode::UnsupportedVersion},
      {"bone_count", 1, 77, ErrorCode::BadCount},
      {"reserved bits", 2, 0x10, ErrorCode::BadValue},
      {"default above max code", 3, 0xFF, ErrorCode::BadValue},
      {"w default 0 makes bone 0 all zero", 10, 0x01, ErrorCode::BadValue},
  };
  for (const auto& k : cases) {
    CodecTable bad = good;
    bad.data[k.offset] = k.value;
    if (k.offset == 10) bad.data[9] = 0x01, bad.data[10] = 0xFF;  // w code 511 = 0.0 (10 bits)
    auto r = parse_v2_components(bad);
    ASSERT_FALSE(r) << k.name;
    EXPECT_EQ(r.error().code, k.code) << k.name << ": " << r.error().message();
  }
  CodecTable longer = good;
  longer.data.push_back(0);
  EXPECT_EQ(parse_v2_components(longer).error().code, ErrorCode::BadCount);
  for (std::size_t n = 0; n < good.data.size(); ++n) {
    CodecTable cut{good.tag, {good.data.begin(), good.data.begin() + static_cast<std::ptrdiff_t>(n)}};
    auto r = parse_v2_components(cut);
    ASSERT_FALSE(r) << "cut at " << n;
    EXPECT_EQ(r.error().code, ErrorCode::Truncated) << "cut at " << n;
  }
}

TEST(V2Tables, ParametersOutOfRangeAreBadValues) {
  const V2Parameters bad[] = {
      {-0.1f, 0.1f, 0.9f}, {0.02f, 1.0f, 1.0f}, {0.02f, 0.5f, 0.4f}, {0.02f, NAN, 0.9f}};
  for (const auto& p : bad) {
    auto r = parse_v2_parameters(make_table(p));
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::BadValue) << r.error().message();
  }
  CodecTable t = make_table(V2Parameters{});
  t.data[13] = 2;  // default_source
  EXPECT_EQ(parse_v2_parameters(t).error().code, ErrorCode::BadValue);
}

TEST(V2Tables, TablesFileRoundTripsAndRejectsDamage) {
  const std::vector<CodecTable> tables = {make_table(clip_statistics(short_clip()))};
  const auto bytes = serialize_tables_file(tables);
  EXPECT_EQ(*parse_tables_file(bytes), tables);
  auto flipped = bytes;
  flipped[20] ^= 0x01;
  EXPECT_EQ(parse_tables_file(flipped).error().code, ErrorCode::CrcMismatch);
  auto magic = bytes;
  magic[0] = 'X';
  EXPECT_EQ(parse_tables_file(magic).error().code, ErrorCode::BadMagic);
  auto version = bytes;
  version[4] = 9;
  EXPECT_EQ(parse_tables_file(version).error().code, ErrorCode::UnsupportedVersion);
  std::size_t not_rejected = 0;
  for (std::size_t n = 0; n < bytes.size(); ++n)
    not_rejected += parse_tables_file(core::ByteSpan(bytes).first(n)).ok();
  EXPECT_EQ(not_rejected, 0u);
}

TEST(V2Tables, TablesFileOnDisk) {
  const auto path = std::filesystem::temp_directory_path() / "signts_v2_tables_test.tables";
  const std::vector<CodecTable> tables = {make_table(clip_statistics(short_clip()))};
  ASSERT_TRUE(write_tables_file(path.string(), tables));
  auto back = read_tables_file(path.string());
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(*back, tables);
  std::filesystem::remove(path);
  auto missing = read_tables_file(path.string());
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::Io);
}

TEST(V2Tables, SummarySaysSourceThresholdAndCounts) {
  EncoderConfig config;
  config.codec = CodecId::V2;
  auto enc = create_encoder(short_clip(), config);
  ASSERT_TRUE(enc) << enc.error().message();
  auto s = summarize_tables((*enc)->header());
  ASSERT_TRUE(s) << s.error().message();
  EXPECT_FALSE(s->trained);
  EXPECT_FLOAT_EQ(s->parameters.stddev_threshold, 0.02f);
  EXPECT_EQ(s->parameters.defaults, DefaultSource::Mean);
  EXPECT_EQ(s->components[1], 80u);
  EXPECT_LE(s->transmitted[1], s->components[1]);

  config.tables = {make_table(clip_statistics(short_clip(2, 7)))};
  config.tables_trained = true;
  auto trained = create_encoder(short_clip(), config);
  ASSERT_TRUE(trained);
  EXPECT_NE((*trained)->header().flags & kHeaderTablesTrained, 0);
  auto st = summarize_tables((*trained)->header());
  ASSERT_TRUE(st) << st.error().message();
  EXPECT_TRUE(st->trained);
  auto none = summarize_tables(StreamHeader{});
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code, ErrorCode::NotFound);
}

TEST(V2Tables, ThresholdWithTrainedStatisticsIsAppliedAtEncodeTime) {
  const V2Statistics s = clip_statistics(short_clip(4, 3));
  EncoderConfig config;
  config.codec = CodecId::V2;
  config.tables = {make_table(s)};
  std::size_t last = 4 * kBoneCount + 1;
  for (float threshold : {0.0f, 0.01f, 0.02f, 0.05f, 0.2f}) {
    config.stddev_threshold = threshold;
    auto enc = create_encoder(short_clip(), config);
    ASSERT_TRUE(enc);
    auto sum = summarize_tables((*enc)->header());
    ASSERT_TRUE(sum);
    std::size_t sent = 0;
    for (std::size_t n : sum->transmitted) sent += n;
    EXPECT_EQ(sent, derive_components(s, threshold).transmitted_count());
    EXPECT_LE(sent, last) << "threshold " << threshold;
    last = sent;
  }
  config.tables = {CodecTable{0x7F, {1, 2, 3}}};
  auto bad = create_encoder(short_clip(), config);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::InvalidConfig);
}

}  // namespace
}  // namespace signts::codec
