// SPDX-License-Identifier: MIT
// Golden v4 stream (tests/golden/v4/, kept forever; tests/golden/README.md).
// SIGNTS_UPDATE_GOLDEN=1 rewrites it; review the diff and say why in the commit.
#include <gtest/gtest.h>

#include "golden.hpp"
#include "signts/codec/baf.hpp"
#include "signts/codec/codec.hpp"
#include "signts/codec/v4_params.hpp"

namespace signts::codec {
namespace {

TEST(V4Golden, GeneratedSecondDecodesToTheSameFrames) {
  auto clip = read_baf(test::golden_path("v1/generated_1s.baf"));
  ASSERT_TRUE(clip) << clip.error().message();
  EncoderConfig config;
  config.codec = CodecId::V4;
  auto s = encode_clip(*clip, config);
  ASSERT_TRUE(s);
  test::expect_matches_golden("v4/generated_1s.sgn", serialize_stream(*s, header_interval_frames(s->header)));
  auto d = decode_stream(test::read_bytes(test::golden_path("v4/generated_1s.sgn")));
  ASSERT_TRUE(d) << d.error().message();
  EXPECT_EQ(d->header.codec, CodecId::V4);
  EXPECT_EQ(d->access_units, 25u);
  auto p = v4_parameters(d->header);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->max_error_um, 1000);
  // The decoded frames are normative (docs/format/v4.md §6.4): kept as BAF text.
  const std::string baf = format_baf(clip_from_stream(*d));
  test::expect_matches_golden("v4/generated_1s_decoded.baf",
                              std::vector<std::uint8_t>(baf.begin(), baf.end()));
}

}  // namespace
}  // namespace signts::codec
