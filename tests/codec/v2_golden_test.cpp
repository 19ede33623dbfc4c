// SPDX-License-Identifier: MIT
// Golden v2 streams (tests/golden/v2/, kept forever; tests/golden/README-v2v3.md).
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

/// Decodes a golden stream; it must still reproduce the clip it was made from.
void expect_decodes_close(const std::string& relative, const Clip& clip, CodecId codec) {
  auto d = decode_stream(test::read_bytes(test::golden_path(relative)));
  ASSERT_TRUE(d) << d.error().message();
  EXPECT_EQ(d->header.codec, codec);
  ASSERT_EQ(d->frames.size(), clip.frames.size());
  const ErrorReport e = compare_clips(clip, clip_from_stream(*d));
  EXPECT_LT(e.overall.orient_deg.max, 60.0);  // dead zones: docs/format/v2.md §7
  EXPECT_GT(e.frames_compared, 0u);
}

TEST(V2Golden, ClipTables) {
  const Clip clip = golden_clip();
  EncoderConfig config;
  config.codec = CodecId::V2;
  auto s = encode_clip(clip, config);
  ASSERT_TRUE(s);
  test::expect_matches_golden("v2/generated_1s.sgn", serialize_stream(*s, 25));
  expect_decodes_close("v2/generated_1s.sgn", clip, CodecId::V2);
}

TEST(V2Golden, TablesFileAndTrainedStream) {
  const Clip clip = golden_clip();
  const std::vector<CodecTable> tables = {make_table(train_statistics({clip}, DefaultSource::Mean))};
  test::expect_matches_golden("v2/generated_1s_mean.tables", serialize_tables_file(tables));
  auto kept = read_tables_file(test::golden_path("v2/generated_1s_mean.tables"));
  ASSERT_TRUE(kept) << kept.error().message();
  EncoderConfig config;
  config.codec = CodecId::V2;
  config.tables = *kept;
  config.tables_trained = true;
  config.stddev_threshold = 0.03f;  // thresholds apply at encode time
  auto s = encode_clip(clip, config);
  ASSERT_TRUE(s);
  EXPECT_NE(s->header.flags & kHeaderTablesTrained, 0);
  test::expect_matches_golden("v2/generated_1s_trained.sgn", serialize_stream(*s, 25));
  expect_decodes_close("v2/generated_1s_trained.sgn", clip, CodecId::V2);
}

}  // namespace
}  // namespace signts::codec
