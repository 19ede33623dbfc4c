// SPDX-License-Identifier: MIT
// Codec v2: code words, frame syntax, round trips within the v1 quantisation
// bound, exact dead zones, determinism (docs/format/v2.md §3).
#include "v2/v2_codec.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>

#include "signts/codec/codec.hpp"
#include "signts/codec/generator.hpp"
#include "signts/codec/quantize.hpp"
#include "signts/codec/rotation.hpp"
#include "v1/v1_frame.hpp"

namespace signts::codec {
namespace {
using v2::CodedComponent;
using v2::Symbol;

Clip clip_of(double seconds, std::uint32_t seed = 1) { return generate_motion({seconds, {25, 1}, seed}); }

EncoderConfig v2_config() {
  EncoderConfig c;
  c.codec = CodecId::V2;
  return c;
}

v2::FrameTables tables_for(const Clip& clip, const EncoderConfig& config) {
  StreamHeader h = StreamHeader::for_clip(clip, CodecId::V2);
  auto t = v2::prepare_header(h, clip, config);
  SIGNTS_ASSERT(t.ok(), "tables");
  return *t;
}

TEST(V2Codec, ClassifiesByTheDocumentsIntervals) {
  const V2Parameters p;  // 0.1, 0.9
  EXPECT_EQ(v2::classify(0.0f, 10, p).symbol, Symbol::Zero);
  EXPECT_EQ(v2::classify(0.0999f, 10, p).symbol, Symbol::Zero);
  EXPECT_EQ(v2::classify(-0.0999f, 10, p).symbol, Symbol::Zero);
  EXPECT_EQ(v2::classify(0.1f, 10, p).symbol, Symbol::Literal);  // "<0.1" is strict
  EXPECT_EQ(v2::classify(0.9f, 10, p).symbol, Symbol::Literal);  // ">0.9" is strict
  EXPECT_EQ(v2::classify(0.9001f, 10, p).symbol, Symbol::PlusOne);
  EXPECT_EQ(v2::classify(-0.9001f, 10, p).symbol, Symbol::MinusOne);
  const CodedComponent lit = v2::classify(0.5f, 10, p);
  EXPECT_EQ(lit.code, quantize_quat_component(0.5f, 10));
}

TEST(V2Codec, CodeWordsAreTheDocumentsTable) {
  core::BitWriter w;
  v2::write_component(w, {Symbol::Literal, 0x3FE}, 10);  // 1 1111111110
  v2::write_component(w, {Symbol::Zero, 0}, 10);         //             00
  v2::write_component(w, {Symbol::PlusOne, 0}, 10);      //               010
  v2::write_component(w, {Symbol::MinusOne, 0}, 10);     //                  011
  EXPECT_EQ(w.bit_count(), 19u);
  // 11111111 | 11000010 | 011 00000 (padding)
  EXPECT_EQ(w.finish(), (std::vector<std::uint8_t>{0xFF, 0xC2, 0x60}));
  const std::vector<std::uint8_t> bytes = {0xFF, 0xC2, 0x60};
  core::BitReader r(bytes);
  EXPECT_EQ(*v2::read_component(r, 10), (CodedComponent{Symbol::Literal, 0x3FE}));
  EXPECT_EQ(v2::read_component(r, 10)->symbol, Symbol::Zero);
  EXPECT_EQ(v2::read_component(r, 10)->symbol, Symbol::PlusOne);
  EXPECT_EQ(v2::read_component(r, 10)->symbol, Symbol::MinusOne);
}

TEST(V2Codec, ComponentsDecodeWithinTheV1BoundOrExactlyInDeadZones) {
  const Clip clip = clip_of(3);
  const EncoderConfig config = v2_config();
  const v2::FrameTables t = tables_for(clip, config);
  std::size_t literal_over = 0, dead_zone_wrong = 0, default_wrong = 0, literals = 0, dead = 0;
  for (const Frame& frame : clip.frames) {
    core::BitWriter w;
    v2::write_frame(w, v2::code_frame(frame, t), t.components);
    const auto bytes = w.finish();
    core::BitReader r(bytes);
    auto coded = v2::read_frame(r, t.components);
    ASSERT_TRUE(coded) << coded.error().message();
    const auto got = v2::decoded_components(*coded, t.components);
    for (std::size_t b = 0; b < kBoneCount; ++b) {
      const auto want = v2::component_values(frame.bones[b]);
      const unsigned bits = v1::quat_bits(b);
      for (std::size_t c = 0; c < 4; ++c) {
        if (!t.components.transmitted[b][c]) {
          default_wrong += got[b][c] != dequantize_quat_component(t.components.default_code[b][c], bits);
          continue;
        }
        const float v = want[c];
        if (std::fabs(v) < config.zero_interval || std::fabs(v) > config.one_interval) {
          ++dead;
          const float exact = std::fabs(v) < config.zero_interval ? 0.0f : (v > 0 ? 1.0f : -1.0f);
          dead_zone_wrong += got[b][c] != exact && (*coded).quat[b][c].symbol != Symbol::Literal;
        } else {
          ++literals;
          literal_over += std::fabs(got[b][c] - v) > 0.5f / static_cast<float>(quat_scale(bits)) + 1e-6f;
        }
      }
    }
  }
  EXPECT_EQ(literal_over, 0u);
  EXPECT_EQ(dead_zone_wrong, 0u);
  EXPECT_EQ(default_wrong, 0u);
  EXPECT_GT(literals, 0u);
  EXPECT_GT(dead, 0u);
}

TEST(V2Codec, DecoderRenormalisesTheDecodedComponents) {
  const Clip clip = clip_of(2);
  auto s = encode_clip(clip, v2_config());
  ASSERT_TRUE(s) << s.error().message();
  auto dec = create_decoder(s->header);
  ASSERT_TRUE(dec) << dec.error().message();
  const v2::FrameTables t = *v2::load_tables(s->header);
  double worst = 0;
  for (std::size_t i = 0; i < s->units.size(); ++i) {
    std::vector<Frame> out;
    ASSERT_TRUE((*dec)->decode(s->units[i], out));
    ASSERT_EQ(out.size(), 1u);
    core::BitReader r(s->units[i]);
    const auto comps = v2::decoded_components(*v2::read_frame(r, t.components), t.components);
    for (std::size_t b = 0; b < kBoneCount; ++b) {
      const glm::quat want = glm::normalize(glm::quat(comps[b][3], comps[b][0], comps[b][1], comps[b][2]));
      const Bone& bone = out[0].bones[b];
      worst = std::max(
          worst, angle_between_deg(want, quat_from_matrix(glm::mat3(bone.x_axis, bone.y_axis, bone.z_axis))));
      EXPECT_NEAR(glm::length(bone.x_axis), 1.0f, 1e-5f);
    }
  }
  EXPECT_LT(worst, 0.01);
}

TEST(V2Codec, RoundTripErrorIsBoundedForAllLiteralBones) {
  // Dead zones off (zero interval 0, one interval 1) and every component sent:
  // v2 then reproduces v1 quantisation, bound 2*asin(1/q) per bone.
  const Clip clip = clip_of(2);
  EncoderConfig config = v2_config();
  config.stddev_threshold = 0;
  config.zero_interval = 0;
  config.one_interval = 1;
  auto s = encode_clip(clip, config);
  ASSERT_TRUE(s);
  auto d = decode_stream(serialize_stream(*s, 25));
  ASSERT_TRUE(d) << d.error().message();
  ASSERT_EQ(d->frames.size(), clip.frames.size());
  std::size_t over = 0;
  for (std::size_t i = 0; i < clip.frames.size(); ++i)
    for (std::size_t b = 0; b < kBoneCount; ++b) {
      const Bone& a = clip.frames[i].bones[b];
      const Bone& z = d->frames[i].bones[b];
      const double q = quat_scale(v1::quat_bits(b));
      const double bound = 2 * std::asin(1 / q) * 180 / 3.14159265358979;
      over += angle_between_deg(quat_from_matrix(glm::mat3(a.x_axis, a.y_axis, a.z_axis)),
                                quat_from_matrix(glm::mat3(z.x_axis, z.y_axis, z.z_axis))) > bound;
      if (b >= kBodyBones && b < kBodyBones + kFaceBones)
        over += glm::length(a.position - z.position) > 0.87f;  // 0.5 mm per axis
    }
  EXPECT_EQ(over, 0u);
}

TEST(V2Codec, EncodingIsDeterministic) {
  const Clip clip = clip_of(2, 5);
  auto a = encode_clip(clip, v2_config());
  auto b = encode_clip(clip, v2_config());
  ASSERT_TRUE(a && b);
  EXPECT_EQ(serialize_stream(*a, 25), serialize_stream(*b, 25));
}

TEST(V2Codec, AccessUnitIsOneFramePaddedToAByte) {
  const Clip clip = clip_of(1);
  auto enc = create_encoder(clip, v2_config());
  ASSERT_TRUE(enc);
  EXPECT_EQ((*enc)->delay_frames(), 0);
  EXPECT_EQ((*enc)->header().frames_per_au, 1);
  std::vector<AccessUnit> out;
  (*enc)->encode(clip.frames[0], out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_LE(out[0].size(), v2::kMaxFrameBytes);
  EXPECT_LT(out[0].size(), v1::kFrameBytes);  // post-filtering and short codes pay off
}

TEST(V2Codec, NeverEmitsABoneThatDecodesToZero) {
  // Bone 0 sends every component and its rotation puts all four in the dead
  // zone's neighbourhood only if the guard failed; force the worst case: a
  // table where only x is sent, its default w is 0 and the value is tiny.
  Clip clip = clip_of(1);
  v2::FrameTables t = tables_for(clip, v2_config());
  const unsigned bits = v1::quat_bits(0);
  t.components.transmitted[0] = {true, false, false, false};
  t.components.default_code[0] = {
      static_cast<std::uint16_t>(quat_scale(bits)), static_cast<std::uint16_t>(quat_scale(bits)),
      static_cast<std::uint16_t>(quat_scale(bits)), static_cast<std::uint16_t>(quat_scale(bits))};
  Frame f = rest_frame(clip.skeleton);  // qx = 0: would be '00', then literal 0.0, then one step off
  const v2::CodedFrame coded = v2::code_frame(f, t);
  EXPECT_EQ(coded.quat[0][0].symbol, Symbol::Literal);
  EXPECT_NE(coded.quat[0][0].code, quat_scale(bits));
  Frame out;
  EXPECT_TRUE(v2::reconstruct(coded, t.components, StreamHeader::for_clip(clip, CodecId::V2), out));
}

TEST(V2Codec, BitrateOnGeneratedMotionIsBelowV1) {
  const Clip clip = clip_of(10);
  auto s = encode_clip(clip, v2_config());
  ASSERT_TRUE(s);
  std::size_t bytes = 0;
  for (const auto& u : s->units) bytes += u.size();
  const double kbps = static_cast<double>(bytes) * 8 / clip.duration_s() / 1000;
  EXPECT_LT(kbps, 100.0);
  RecordProperty("v2_kbps", std::to_string(kbps));
}

}  // namespace
}  // namespace signts::codec
