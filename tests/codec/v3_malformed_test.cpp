// SPDX-License-Identifier: MIT
// Malformed v3 groups: specific errors with AU byte offsets, never a crash,
// bounded output (docs/format/v3.md §5).
#include <gtest/gtest.h>

#include "signts/codec/codec.hpp"
#include "signts/codec/generator.hpp"
#include "v3/lzfg.hpp"

namespace signts::codec {
namespace {
using core::ErrorCode;
using Bytes = std::vector<std::uint8_t>;

struct Fixture {
  EncodedStream v2;  // the same frames one per AU: raw group material
  EncodedStream v3;
  std::unique_ptr<Decoder> decoder;
};

Fixture make_fixture() {
  const Clip clip = generate_motion({2, {25, 1}, 6});
  EncoderConfig config;
  config.codec = CodecId::V2;
  auto s2 = encode_clip(clip, config);
  config.codec = CodecId::V3;
  auto s3 = encode_clip(clip, config);
  SIGNTS_ASSERT(s2.ok() && s3.ok(), "encode");
  auto d = create_decoder(s3->header);
  SIGNTS_ASSERT(d.ok(), "decoder");
  return {std::move(*s2), std::move(*s3), std::move(*d)};
}

/// A V3Group claiming `count` frames over the concatenation of v2 frames [first, first + n).
Bytes make_group(const Fixture& f, std::size_t count, std::size_t first, std::size_t n,
                 std::size_t drop_tail = 0) {
  Bytes raw;
  for (std::size_t i = first; i < first + n; ++i)
    raw.insert(raw.end(), f.v2.units[i].begin(), f.v2.units[i].end());
  raw.resize(raw.size() - drop_tail);
  Bytes au = {static_cast<std::uint8_t>(count), static_cast<std::uint8_t>(raw.size() >> 8),
              static_cast<std::uint8_t>(raw.size())};
  v3::LzfgCompressor lz;
  lz.compress(raw, au);
  return au;
}

core::Result<void> decode(Fixture& f, const Bytes& au, std::vector<Frame>& out) {
  return f.decoder->decode(au, out);
}

TEST(V3Malformed, HandMadeGroupsDecodeAsTheEncodersDo) {
  Fixture f = make_fixture();
  std::vector<Frame> out;
  ASSERT_TRUE(decode(f, make_group(f, 8, 0, 8), out));
  EXPECT_EQ(out.size(), 8u);
  EXPECT_EQ(make_group(f, 8, 0, 8), f.v3.units[0]);
}

struct GroupCase {
  const char* name;
  Bytes au;
  ErrorCode code;
};

TEST(V3Malformed, CorruptGroupsGiveSpecificErrors) {
  Fixture f = make_fixture();
  const Bytes good = f.v3.units[0];
  Bytes count0 = good, count9 = good, huge = good, odd = good;
  count0[0] = 0;
  count9[0] = 9;
  huge[1] = 0xFF;
  odd.push_back(0x00);
  const GroupCase cases[] = {
      {"shorter than its header", {8, 0}, ErrorCode::Truncated},
      {"frame_count 0", count0, ErrorCode::BadValue},
      {"frame_count 9: more than 8 frames", count9, ErrorCode::BadValue},
      {"group_bytes more than 8 frames can hold", huge, ErrorCode::BadValue},
      {"odd token byte", odd, ErrorCode::Truncated},
      {"first token a match", {1, 0, 3, 0x30, 0x00}, ErrorCode::BadMatch},
      {"nine frames of data for eight", make_group(f, 8, 0, 9), ErrorCode::BadCount},
      {"seven frames claimed, eight sent", make_group(f, 7, 0, 8), ErrorCode::BadCount},
      {"partial last frame", make_group(f, 8, 0, 8, 5), ErrorCode::CorruptPrefixCode},
  };
  for (const auto& k : cases) {
    std::vector<Frame> out;
    auto r = decode(f, k.au, out);
    ASSERT_FALSE(r) << k.name;
    EXPECT_TRUE(r.error().code == k.code ||
                (k.code == ErrorCode::CorruptPrefixCode && r.error().code == ErrorCode::Truncated))
        << k.name << ": " << r.error().message();
    EXPECT_LE(r.error().where.byte_offset, k.au.size()) << k.name;
    EXPECT_TRUE(out.empty()) << k.name;
  }
}

TEST(V3Malformed, ErrorsInsideAFrameNameTheFrameAndAToken) {
  Fixture f = make_fixture();
  const Bytes au = make_group(f, 8, 0, 8, 5);
  std::vector<Frame> out;
  auto r = decode(f, au, out);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().detail.find("frame 7 of the group"), std::string::npos) << r.error().detail;
  EXPECT_GE(r.error().where.byte_offset, 3u);
  EXPECT_LE(r.error().where.byte_offset, au.size());
}

TEST(V3Malformed, TruncationAtEveryByteIsRejected) {
  Fixture f = make_fixture();
  const Bytes& au = f.v3.units[1];
  std::size_t accepted = 0, wrong_code = 0;
  for (std::size_t n = 0; n < au.size(); ++n) {
    std::vector<Frame> out;
    auto r = f.decoder->decode(core::ByteSpan(au).first(n), out);
    if (r) {
      ++accepted;
      continue;
    }
    wrong_code += r.error().code != ErrorCode::Truncated;  // tokens end before group_bytes
    EXPECT_LE(r.error().where.byte_offset, n);
  }
  EXPECT_EQ(accepted, 0u);
  EXPECT_EQ(wrong_code, 0u);
}

TEST(V3Malformed, RandomBitFlipsNeverCrash) {
  Fixture f = make_fixture();
  std::uint32_t s = 777;
  auto next = [&] {
    s ^= s << 13;
    s ^= s >> 17;
    s ^= s << 5;
    return s;
  };
  std::size_t bad = 0, accepted = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    Bytes au = f.v3.units[next() % f.v3.units.size()];
    const int flips = 1 + static_cast<int>(next() % 3);
    for (int k = 0; k < flips; ++k) au[next() % au.size()] ^= static_cast<std::uint8_t>(1u << (next() % 8));
    if (next() % 5 == 0) au.resize(next() % (au.size() + 1));
    std::vector<Frame> out;
    auto r = f.decoder->decode(au, out);
    if (r) {
      ++accepted;
      bad += out.empty() || out.size() > 8;
    } else {
      bad += r.error().where.byte_offset > au.size() || !out.empty();
    }
  }
  EXPECT_EQ(bad, 0u);
  EXPECT_GT(accepted, 0u);
}

TEST(V3Malformed, HeaderMustSayEightFramesPerAccessUnit) {
  Fixture f = make_fixture();
  StreamHeader h = f.v3.header;
  h.frames_per_au = 1;
  auto d = create_decoder(h);
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().code, ErrorCode::BadValue);
}

}  // namespace
}  // namespace signts::codec
