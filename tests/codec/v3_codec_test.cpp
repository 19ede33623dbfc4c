// SPDX-License-Identifier: MIT
// Codec v3: groups of 8 v2 frames, LZFG per group (docs/format/v3.md).
#include <gtest/gtest.h>

#include <chrono>

#include "signts/codec/codec.hpp"
#include "signts/codec/generator.hpp"
#include "v2/v2_codec.hpp"
#include "v3/lzfg.hpp"

namespace signts::codec {
namespace {

Clip clip_of(double seconds, std::uint32_t seed = 1) { return generate_motion({seconds, {25, 1}, seed}); }

EncoderConfig config_for(CodecId id) {
  EncoderConfig c;
  c.codec = id;
  return c;
}

TEST(V3Codec, GroupsEightFramesWithSevenFramesOfDelay) {
  const Clip clip = clip_of(1);
  auto enc = create_encoder(clip, config_for(CodecId::V3));
  ASSERT_TRUE(enc) << enc.error().message();
  EXPECT_EQ((*enc)->delay_frames(), 7);
  EXPECT_EQ((*enc)->header().frames_per_au, 8);
  std::vector<AccessUnit> out;
  for (std::size_t i = 0; i < 7; ++i) (*enc)->encode(clip.frames[i], out);
  EXPECT_TRUE(out.empty());
  (*enc)->encode(clip.frames[7], out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0][0], 8);  // frame_count
  (*enc)->encode(clip.frames[8], out);
  (*enc)->flush(out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1][0], 1);  // the last group is shorter
  (*enc)->flush(out);
  EXPECT_EQ(out.size(), 2u);  // nothing buffered: nothing emitted
}

TEST(V3Codec, DecodesToExactlyTheV2Frames) {
  // v3 is lossless on top of v2: same tables, so the same decoded frames.
  const Clip clip = clip_of(3, 4);
  auto s2 = encode_clip(clip, config_for(CodecId::V2));
  auto s3 = encode_clip(clip, config_for(CodecId::V3));
  ASSERT_TRUE(s2 && s3);
  EXPECT_EQ(s3->units.size(), (clip.frames.size() + 7) / 8);
  EXPECT_EQ(s2->header.tables, s3->header.tables);
  auto d2 = decode_stream(serialize_stream(*s2, 25));
  auto d3 = decode_stream(serialize_stream(*s3, 25));
  ASSERT_TRUE(d2 && d3) << (d3 ? "" : d3.error().message());
  EXPECT_EQ(d3->frames, d2->frames);
}

TEST(V3Codec, GroupDataIsTheConcatenatedV2Frames) {
  const Clip clip = clip_of(1);
  auto s2 = encode_clip(clip, config_for(CodecId::V2));
  auto s3 = encode_clip(clip, config_for(CodecId::V3));
  ASSERT_TRUE(s2 && s3);
  std::vector<std::uint8_t> want;
  for (std::size_t i = 0; i < 8; ++i) want.insert(want.end(), s2->units[i].begin(), s2->units[i].end());
  const AccessUnit& g = s3->units[0];
  ASSERT_EQ((std::size_t{g[1]} << 8) | g[2], want.size());
  std::vector<std::uint8_t> raw;
  ASSERT_TRUE(v3::lzfg_decompress(core::ByteSpan(g).subspan(3), want.size(), raw));
  EXPECT_EQ(raw, want);
}

TEST(V3Codec, EncodingIsDeterministic) {
  const Clip clip = clip_of(2, 9);
  auto a = encode_clip(clip, config_for(CodecId::V3));
  auto b = encode_clip(clip, config_for(CodecId::V3));
  ASSERT_TRUE(a && b);
  EXPECT_EQ(serialize_stream(*a, 25), serialize_stream(*b, 25));
}

TEST(V3Codec, DecoderJoinsAtAnyGroup) {
  const Clip clip = clip_of(2);
  auto s = encode_clip(clip, config_for(CodecId::V3));
  ASSERT_TRUE(s);
  auto dec = create_decoder(s->header);
  ASSERT_TRUE(dec);
  std::vector<Frame> all;
  for (const auto& u : s->units) ASSERT_TRUE((*dec)->decode(u, all));
  for (std::size_t g = s->units.size(); g-- > 0;) {  // fresh decoder, one group, in reverse order
    auto fresh = create_decoder(s->header);
    std::vector<Frame> one;
    ASSERT_TRUE((*fresh)->decode(s->units[g], one));
    for (std::size_t k = 0; k < one.size(); ++k) EXPECT_EQ(one[k], all[8 * g + k]) << "group " << g;
  }
}

TEST(V3Codec, CompressesBelowV2) {
  const Clip clip = clip_of(10);
  auto s2 = encode_clip(clip, config_for(CodecId::V2));
  auto s3 = encode_clip(clip, config_for(CodecId::V3));
  ASSERT_TRUE(s2 && s3);
  std::size_t b2 = 0, b3 = 0;
  for (const auto& u : s2->units) b2 += u.size();
  for (const auto& u : s3->units) b3 += u.size();
  EXPECT_LT(b3, b2);
  RecordProperty("v2_bytes", std::to_string(b2));
  RecordProperty("v3_bytes", std::to_string(b3));
}

TEST(V3Codec, GroupEncodingTakesWellUnderAMillisecond) {
  // Coarse guard only (bench/codec_v23_bench.cpp measures): 8 frames coded
  // and compressed in < 1 ms on average, even in a sanitiser build, x10 slack.
  const Clip clip = clip_of(8);
  auto enc = create_encoder(clip, config_for(CodecId::V3));
  ASSERT_TRUE(enc);
  std::vector<AccessUnit> out;
  const auto t0 = std::chrono::steady_clock::now();
  for (const Frame& f : clip.frames) (*enc)->encode(f, out);
  const auto us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(us / static_cast<double>(out.size()), 10000.0);
}

}  // namespace
}  // namespace signts::codec
