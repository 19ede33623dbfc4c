// SPDX-License-Identifier: MIT
// Golden v4 streams (tests/golden/v4/, tests/golden/README.md).
// SIGNTS_UPDATE_GOLDEN=1 rewrites them; review the diff and say why in the commit.
#include <gtest/gtest.h>

#include "golden.hpp"
#include "signts/codec/baf.hpp"
#include "signts/codec/codec.hpp"
#include "signts/codec/v4_params.hpp"

namespace signts::codec {
namespace {

// Kept forever: the stream the reference encoder made in revision 3 (before
// session 10's encoder choices) decodes to the same frames, to the bit
// (docs/format/v4.md §6.4; the frames are kept as BAF text).
TEST(V4Golden, KeptStreamDecodesToTheSameFrames) {
  auto d = decode_stream(test::read_bytes(test::golden_path("v4/generated_1s.sgn")));
  ASSERT_TRUE(d) << d.error().message();
  EXPECT_EQ(d->header.codec, CodecId::V4);
  EXPECT_EQ(d->access_units, 25u);
  auto p = v4_parameters(d->header);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->max_error_um, 1000);
  const std::string baf = format_baf(clip_from_stream(*d));
  test::expect_matches_golden("v4/generated_1s_decoded.baf",
                              std::vector<std::uint8_t>(baf.begin(), baf.end()));
}

// Kept forever: the same second in syntax revision 4 (trained initial context
// probabilities, docs/format/v4.md §4.4), as the reference encoder first made
// it. It decodes to the frames kept beside it, and, since revision 3 and 4
// differ only in the range coder's probabilities, so does the same encoder's
// revision-3 stream of that second.
TEST(V4Golden, KeptRevision4StreamDecodesToTheSameFrames) {
  const auto bytes = test::read_bytes(test::golden_path("v4/generated_1s_rev4.sgn"));
  auto d = decode_stream(bytes);
  ASSERT_TRUE(d) << d.error().message();
  EXPECT_EQ(d->access_units, 25u);
  auto p = v4_parameters(d->header);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->revision, 4);
  const std::string baf = format_baf(clip_from_stream(*d));
  test::expect_matches_golden("v4/generated_1s_rev4_decoded.baf",
                              std::vector<std::uint8_t>(baf.begin(), baf.end()));
}

// What the reference encoder makes today of the same second (its choices are
// not normative: this file changes, on purpose, when they do; the stream above
// stays). It must decode, and it is the same on every platform.
TEST(V4Golden, ReferenceEncoderOutputIsStable) {
  auto clip = read_baf(test::golden_path("v1/generated_1s.baf"));
  ASSERT_TRUE(clip) << clip.error().message();
  EncoderConfig config;
  config.codec = CodecId::V4;
  auto s = encode_clip(*clip, config);
  ASSERT_TRUE(s);
  const auto bytes = serialize_stream(*s, header_interval_frames(s->header));
  test::expect_matches_golden("v4/encoded_1s.sgn", bytes);
  auto d = decode_stream(bytes);
  ASSERT_TRUE(d) << d.error().message();
  EXPECT_EQ(d->access_units, 25u);
  EXPECT_EQ(d->frames.size(), clip->frames.size());
}

}  // namespace
}  // namespace signts::codec
