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

// A kept stream of `revision` decodes to the frames kept beside it, to the bit
// (docs/format/v4.md §6.4; the frames are kept as BAF text).
void expect_kept_stream(const char* sgn, const char* decoded_baf, unsigned revision) {
  auto d = decode_stream(test::read_bytes(test::golden_path(sgn)));
  ASSERT_TRUE(d) << d.error().message();
  EXPECT_EQ(d->header.codec, CodecId::V4);
  EXPECT_EQ(d->access_units, 25u);
  auto p = v4_parameters(d->header);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->max_error_um, 1000);
  EXPECT_EQ(p->revision, revision);
  const std::string baf = format_baf(clip_from_stream(*d));
  test::expect_matches_golden(decoded_baf, std::vector<std::uint8_t>(baf.begin(), baf.end()));
}

// Kept forever: the stream the reference encoder made in revision 3 (before
// session 10's encoder choices). Revision 3 is still read.
TEST(V4Golden, KeptStreamDecodesToTheSameFrames) {
  expect_kept_stream("v4/generated_1s.sgn", "v4/generated_1s_decoded.baf", 3);
}

// Kept forever: the same second in syntax revision 4 (trained initial context
// probabilities, the neighbouring finger's innovation; docs/format/v4.md §4.4,
// §6.2), as the reference encoder made it when revision 4 was introduced.
TEST(V4Golden, KeptRevision4StreamDecodesToTheSameFrames) {
  expect_kept_stream("v4/generated_1s_rev4.sgn", "v4/generated_1s_rev4_decoded.baf", 4);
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
