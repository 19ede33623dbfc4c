// SPDX-License-Identifier: MIT
// Golden v3 streams (tests/golden/v3/, kept forever; tests/golden/README-v2v3.md).
// SIGNTS_UPDATE_GOLDEN=1 rewrites them; review the diff and say why in the commit.
// Input: tests/golden/v1/generated_1s.baf (kept, so no golden depends on the generator).
#include <gtest/gtest.h>

#include "golden.hpp"
#include "signts/codec/baf.hpp"
#include "signts/codec/codec.hpp"
#include "signts/codec/evaluate.hpp"
#include "signts/codec/v2_tables.hpp"

namespace signts::codec {
namespace {

Clip golden_clip() {
  auto clip = read_baf(test::golden_path("v1/generated_1s.baf"));
  SIGNTS_ASSERT(clip.ok(), "tests/golden/v1/generated_1s.baf");
  return *clip;
}

TEST(V3Golden, ClipTablesFourGroupsTheLastOfOneFrame) {
  const Clip clip = golden_clip();
  EncoderConfig config;
  config.codec = CodecId::V3;
  auto s = encode_clip(clip, config);
  ASSERT_TRUE(s);
  test::expect_matches_golden("v3/generated_1s.sgn", serialize_stream(*s, 25));
  auto d = decode_stream(test::read_bytes(test::golden_path("v3/generated_1s.sgn")));
  ASSERT_TRUE(d) << d.error().message();
  EXPECT_EQ(d->header.codec, CodecId::V3);
  EXPECT_EQ(d->header.frames_per_au, 8);
  EXPECT_EQ(d->access_units, 4u);  // 25 frames: 8 + 8 + 8 + 1
  ASSERT_EQ(d->frames.size(), clip.frames.size());
  // v3 is lossless over v2: the v2 golden decodes to the same frames.
  auto v2 = decode_stream(test::read_bytes(test::golden_path("v2/generated_1s.sgn")));
  ASSERT_TRUE(v2) << v2.error().message();
  EXPECT_EQ(d->frames, v2->frames);
}

TEST(V3Golden, TrainedTables) {
  const Clip clip = golden_clip();
  auto tables = read_tables_file(test::golden_path("v2/generated_1s_mean.tables"));
  ASSERT_TRUE(tables) << tables.error().message();
  EncoderConfig config;
  config.codec = CodecId::V3;
  config.tables = *tables;
  config.tables_trained = true;
  config.stddev_threshold = 0.03f;
  auto s = encode_clip(clip, config);
  ASSERT_TRUE(s);
  test::expect_matches_golden("v3/generated_1s_trained.sgn", serialize_stream(*s, 25));
  auto d = decode_stream(test::read_bytes(test::golden_path("v3/generated_1s_trained.sgn")));
  ASSERT_TRUE(d) << d.error().message();
  auto v2 = decode_stream(test::read_bytes(test::golden_path("v2/generated_1s_trained.sgn")));
  ASSERT_TRUE(v2) << v2.error().message();
  EXPECT_EQ(d->frames, v2->frames);
}

}  // namespace
}  // namespace signts::codec
