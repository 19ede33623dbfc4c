// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <random>

#include "golden.hpp"
#include "signts/codec/baf.hpp"
#include "signts/codec/codec.hpp"
#include "signts/codec/evaluate.hpp"
#include "signts/codec/generator.hpp"
#include "signts/codec/rotation.hpp"

using namespace signts::codec;
using signts::core::ErrorCode;

namespace {
Clip clip_of(double seconds, std::uint32_t seed = 1) {
  GeneratorOptions o;
  o.seconds = seconds;
  o.seed = seed;
  return generate_motion(o);
}
EncodedStream encode_v1(const Clip& c) { return encode_clip(c, EncoderConfig{}).value(); }
glm::quat rot(const Bone& b) { return quat_from_matrix(glm::mat3(b.x_axis, b.y_axis, b.z_axis)); }
}  // namespace

TEST(CodecV1, EveryAccessUnitIsExactlyOneFiveHundredByteFrame) {
  const auto s = encode_v1(clip_of(2));
  ASSERT_EQ(s.units.size(), 50u);
  for (const auto& u : s.units) EXPECT_EQ(u.size(), 500u);
  std::vector<std::size_t> sizes(s.units.size(), 500);
  const auto rate = es_rate(sizes, s.first_frame, {25, 1}, 50);
  EXPECT_DOUBLE_EQ(rate.kbps_mean, 100.0);  // (16*4*10 + 20*4*12 + 20*3*12 + 21*2*4*10) * 25
  EXPECT_DOUBLE_EQ(rate.kbps_peak, 100.0);
}

TEST(CodecV1, RestPelvisIsTheIdentityQuaternionMsbFirst) {
  Clip c = clip_of(0.04);
  c.frames[0] = rest_frame(c.skeleton);
  const auto s = encode_v1(c);
  // pelvis qx=511 0111111111, qy=511, qz=511, qw=1022 1111111110
  const std::vector<std::uint8_t> first5(s.units[0].begin(), s.units[0].begin() + 5);
  EXPECT_EQ(first5, (std::vector<std::uint8_t>{0x7F, 0xDF, 0xF7, 0xFF, 0xFE}));
}

TEST(CodecV1, EncodingIsDeterministic) {
  const Clip c = clip_of(3, 9);
  EXPECT_EQ(serialize_stream(encode_v1(c), 25), serialize_stream(encode_v1(c), 25));
}

TEST(CodecV1, RoundTripStaysWithinTheQuantisationBound) {
  const Clip c = clip_of(4, 3);
  const auto bytes = serialize_stream(encode_v1(c), 25);
  auto d = decode_stream(bytes);
  ASSERT_TRUE(d) << d.error().message();
  ASSERT_EQ(d->frames.size(), c.frames.size());
  const double bound10 = 2 * std::asin(1.0 / 511) * 180 / 3.14159265358979 + 1e-3;
  const double bound12 = 2 * std::asin(1.0 / 2047) * 180 / 3.14159265358979 + 1e-3;
  double worst10 = 0, worst12 = 0, worst_pos = 0;
  for (std::size_t f = 0; f < c.frames.size(); ++f)
    for (std::size_t b = 0; b < kBoneCount; ++b) {
      const double a = angle_between_deg(rot(c.frames[f].bones[b]), rot(d->frames[f].bones[b]));
      const bool face = b >= kBodyBones && b < kBodyBones + kFaceBones;
      (face ? worst12 : worst10) = std::max(face ? worst12 : worst10, a);
      if (face)
        worst_pos = std::max(worst_pos, static_cast<double>(glm::length(c.frames[f].bones[b].position -
                                                                        d->frames[f].bones[b].position)));
      EXPECT_EQ(d->frames[f].bones[b].length, c.skeleton.rest[b].length);
    }
  EXPECT_LE(worst10, bound10);
  EXPECT_LE(worst12, bound12);
  EXPECT_LE(worst_pos, std::sqrt(3.0) * 0.5 + 1e-4);
}

TEST(CodecV1, GoldenStreamIsKeptForeverAndStillDecodes) {
  // tests/golden/v1/generated_1s.baf is `signts generate --seconds 1` (kept, so the golden does not
  // depend on the generator); generated_1s.sgn is it encoded with v1, header every 25 frames.
  if (std::getenv("SIGNTS_UPDATE_GOLDEN")) {
    ASSERT_TRUE(write_baf(signts::test::golden_path("v1/generated_1s.baf"), clip_of(1)));
  }
  auto input = read_baf(signts::test::golden_path("v1/generated_1s.baf"));
  ASSERT_TRUE(input) << input.error().message();
  const Clip& c = *input;
  signts::test::expect_matches_golden("v1/generated_1s.sgn", serialize_stream(encode_v1(c), 25));
  const auto golden = signts::test::read_bytes(signts::test::golden_path("v1/generated_1s.sgn"));
  auto d = decode_stream(golden);
  ASSERT_TRUE(d) << d.error().message();
  EXPECT_EQ(d->frames.size(), 25u);
  EXPECT_EQ(d->header.codec, CodecId::V1);
  const auto report = compare_clips(c, clip_from_stream(*d));
  EXPECT_LT(report.overall.orient_deg.max, 1.0);
}

TEST(CodecV1, MalformedAccessUnitsAreRejected) {
  const Clip c = clip_of(0.04);
  const auto s = encode_v1(c);
  auto dec = create_decoder(s.header).value();
  std::vector<Frame> out;
  auto au = s.units[0];
  struct Case {
    const char* name;
    std::vector<std::uint8_t> bytes;
    ErrorCode code;
  };
  auto with = [&](auto f) {
    auto b = au;
    f(b);
    return b;
  };
  const Case cases[] = {
      {"one byte short", std::vector<std::uint8_t>(au.begin(), au.end() - 1), ErrorCode::BadCount},
      {"one byte long", with([](auto& b) { b.push_back(0); }), ErrorCode::BadCount},
      {"empty", {}, ErrorCode::BadCount},
      {"reserved code 1023", with([](auto& b) {
         b[0] = 0xFF;
         b[1] |= 0xC0;
       }),
       ErrorCode::BadValue},
      // pelvis codes 511 511 511 511: all four components decode to 0.0
      {"zero quaternion", with([](auto& b) {
         b[0] = 0x7F;
         b[1] = 0xDF;
         b[2] = 0xF7;
         b[3] = 0xFD;
         b[4] = 0xFF;
       }),
       ErrorCode::BadValue},
  };
  for (const auto& k : cases) {
    auto r = dec->decode(k.bytes, out);
    ASSERT_FALSE(r) << k.name;
    EXPECT_EQ(r.error().code, k.code) << k.name << ": " << r.error().detail;
    EXPECT_TRUE(out.empty()) << k.name;
  }
}

TEST(CodecV1, TruncatedOrFlippedStreamsNeverCrash) {
  const auto bytes = serialize_stream(encode_v1(clip_of(0.2)), 2);
  std::size_t errors = 0;
  for (std::size_t n = 0; n < bytes.size(); n += 3) errors += !decode_stream(std::span(bytes).first(n));
  EXPECT_GT(errors, 100u);
  std::mt19937 rng(4);
  for (int i = 0; i < 2000; ++i) {
    auto b = bytes;
    for (int k = 0; k < 3; ++k) b[rng() % b.size()] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
    auto r = decode_stream(b);  // either an error or frames; never a crash
    if (r) {
      EXPECT_LE(r->frames.size(), 5u);
    }
  }
}

TEST(CodecV1, DecoderJoinsAtARepeatedHeader) {
  const auto s = encode_v1(clip_of(2));
  const auto bytes = serialize_stream(s, 25);  // H AU0..AU24 H AU25..AU49
  // Cut off the first header and the first 10 access units: decoding restarts at the second header.
  const std::size_t unit = 3 + 500;
  const std::size_t header_unit = 3 + write_stream_header(s.header).size();
  ASSERT_EQ(bytes.size(), 2 * header_unit + 50 * unit);
  const std::size_t cut = header_unit + 10 * unit;
  auto d = decode_stream(std::span(bytes).subspan(cut));
  ASSERT_TRUE(d) << d.error().message();
  EXPECT_EQ(d->skipped_before_header, 15u);
  EXPECT_EQ(d->frames.size(), 25u);
}
