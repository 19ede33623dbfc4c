// SPDX-License-Identifier: MIT
// Malformed v2 access units and headers: specific errors, never a crash
// (docs/format/v2.md §6).
#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>

#include "signts/codec/codec.hpp"
#include "signts/codec/generator.hpp"
#include "signts/codec/quantize.hpp"
#include "v1/v1_frame.hpp"
#include "v2/v2_codec.hpp"

namespace signts::codec {
namespace {
using core::ErrorCode;

struct Fixture {
  EncodedStream stream;
  std::unique_ptr<Decoder> decoder;
};

Fixture make_fixture() {
  EncoderConfig config;
  config.codec = CodecId::V2;
  auto s = encode_clip(generate_motion({2, {25, 1}, 3}), config);
  SIGNTS_ASSERT(s.ok(), "encode");
  auto d = create_decoder(s->header);
  SIGNTS_ASSERT(d.ok(), "decoder");
  return {std::move(*s), std::move(*d)};
}

bool is_unit_rotation(const Bone& b) {
  const float d = glm::dot(glm::cross(b.x_axis, b.y_axis), b.z_axis);
  return std::fabs(glm::length(b.x_axis) - 1) < 1e-4f && std::fabs(d - 1) < 1e-3f;
}

TEST(V2Malformed, TruncationAtEveryByteIsACodeWordOrTruncatedError) {
  Fixture f = make_fixture();
  const AccessUnit& au = f.stream.units[7];
  std::size_t accepted = 0, wrong_code = 0, bad_offset = 0;
  for (std::size_t n = 0; n < au.size(); ++n) {
    std::vector<Frame> out;
    auto r = f.decoder->decode(core::ByteSpan(au).first(n), out);
    if (r) {
      ++accepted;
      continue;
    }
    wrong_code += r.error().code != ErrorCode::CorruptPrefixCode && r.error().code != ErrorCode::Truncated;
    bad_offset += r.error().where.byte_offset > n;
    EXPECT_TRUE(out.empty());
  }
  EXPECT_EQ(accepted, 0u);
  EXPECT_EQ(wrong_code, 0u);
  EXPECT_EQ(bad_offset, 0u);
}

TEST(V2Malformed, TrailingBytesAreBadCount) {
  Fixture f = make_fixture();
  AccessUnit au = f.stream.units[0];
  au.push_back(0);
  std::vector<Frame> out;
  auto r = f.decoder->decode(au, out);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::BadCount);
  EXPECT_EQ(r.error().where.byte_offset, au.size() - 1);
}

TEST(V2Malformed, RandomBitFlipsNeverCrashAndDecodeToRotations) {
  Fixture f = make_fixture();
  std::uint32_t s = 12345;
  auto next = [&] {
    s ^= s << 13;
    s ^= s >> 17;
    s ^= s << 5;
    return s;
  };
  std::size_t accepted = 0, bad = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    AccessUnit au = f.stream.units[next() % f.stream.units.size()];
    const int flips = 1 + static_cast<int>(next() % 4);
    for (int k = 0; k < flips; ++k) au[next() % au.size()] ^= static_cast<std::uint8_t>(1u << (next() % 8));
    if (next() % 4 == 0) au.resize(next() % (au.size() + 1));
    std::vector<Frame> out;
    auto r = f.decoder->decode(au, out);
    if (!r) {
      bad += r.error().where.byte_offset > au.size();
      continue;
    }
    ++accepted;
    ASSERT_EQ(out.size(), 1u);
    for (const Bone& b : out[0].bones) bad += !is_unit_rotation(b);
  }
  EXPECT_EQ(bad, 0u);
  EXPECT_GT(accepted, 0u);  // most flips land in literals and still parse
}

/// A header whose v2_components table sends only bone 0's four components.
StreamHeader header_sending_bone0(const Fixture& f) {
  StreamHeader h = f.stream.header;
  V2ComponentTable t = *parse_v2_components(*h.table(kTableV2Components));
  for (std::size_t b = 0; b < kBoneCount; ++b)
    for (std::size_t c = 0; c < 4; ++c) {
      t.transmitted[b][c] = b == 0;
      t.default_code[b][c] =
          static_cast<std::uint16_t>(c == 3 ? quat_max_code(v1::quat_bits(b)) : quat_scale(v1::quat_bits(b)));
    }
  for (auto& table : h.tables)
    if (table.tag == kTableV2Components) table = make_table(t);
  return h;
}

std::vector<std::uint8_t> frame_with_bone0(std::initializer_list<v2::CodedComponent> bone0) {
  core::BitWriter w;
  for (const auto& c : bone0) v2::write_component(w, c, v1::quat_bits(0));
  for (std::size_t i = 0; i < kFaceBones * 3; ++i) w.write_bits(kFacePositionBias, kFacePositionBits);
  return w.finish();
}

TEST(V2Malformed, ReservedLiteralAndZeroQuaternionAreBadValues) {
  Fixture f = make_fixture();
  auto dec = create_decoder(header_sending_bone0(f));
  ASSERT_TRUE(dec) << dec.error().message();
  using v2::Symbol;
  std::vector<Frame> out;
  EXPECT_TRUE((*dec)->decode(
      frame_with_bone0({{Symbol::Zero}, {Symbol::Zero}, {Symbol::Zero}, {Symbol::PlusOne}}), out));
  auto reserved = (*dec)->decode(
      frame_with_bone0({{Symbol::Literal, 0x3FF}, {Symbol::Zero}, {Symbol::Zero}, {Symbol::PlusOne}}), out);
  ASSERT_FALSE(reserved);
  EXPECT_EQ(reserved.error().code, ErrorCode::BadValue);
  EXPECT_EQ(reserved.error().where.byte_offset, 0u);
  auto zero = (*dec)->decode(
      frame_with_bone0({{Symbol::Zero}, {Symbol::Zero}, {Symbol::Zero}, {Symbol::Literal, 511}}), out);
  ASSERT_FALSE(zero);
  EXPECT_EQ(zero.error().code, ErrorCode::BadValue);
  EXPECT_NE(zero.error().detail.find("all-zero quaternion"), std::string::npos);
  EXPECT_EQ(out.size(), 1u);  // failed decodes leave `out` as it was
}

TEST(V2Malformed, BadTablesInTheHeaderAreRejected) {
  Fixture f = make_fixture();
  struct Case {
    const char* name;
    void (*mutate)(StreamHeader&);
    ErrorCode code;
  };
  const Case cases[] = {
      {"no tables", [](StreamHeader& h) { h.tables.clear(); }, ErrorCode::NotFound},
      {"components truncated", [](StreamHeader& h) { h.tables[1].data.resize(40); }, ErrorCode::Truncated},
      {"bone count", [](StreamHeader& h) { h.tables[1].data[1] = 79; }, ErrorCode::BadCount},
      {"parameters version", [](StreamHeader& h) { h.tables[0].data[0] = 7; }, ErrorCode::UnsupportedVersion},
      {"parameters NaN", [](StreamHeader& h) { h.tables[0].data[5] = 0x7F, h.tables[0].data[6] = 0xC0; },
       ErrorCode::BadValue},
      {"frames_per_au", [](StreamHeader& h) { h.frames_per_au = 8; }, ErrorCode::BadValue},
  };
  ASSERT_EQ(f.stream.header.tables[0].tag, kTableV2Parameters);
  ASSERT_EQ(f.stream.header.tables[1].tag, kTableV2Components);
  for (const auto& k : cases) {
    StreamHeader h = f.stream.header;
    k.mutate(h);
    auto d = create_decoder(h);
    ASSERT_FALSE(d) << k.name;
    EXPECT_EQ(d.error().code, k.code) << k.name << ": " << d.error().message();
  }
}

TEST(V2Malformed, RandomHeaderTableBytesGiveLocatedErrorsOrSaneFrames) {
  Fixture f = make_fixture();
  std::uint32_t s = 99;
  auto next = [&] {
    s ^= s << 13;
    s ^= s >> 17;
    s ^= s << 5;
    return s;
  };
  int refused = 0, decoded = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    StreamHeader h = f.stream.header;
    auto& data = h.tables[next() % 2].data;
    data[next() % data.size()] ^= static_cast<std::uint8_t>(1u << (next() % 8));
    auto d = create_decoder(h);
    if (!d) {
      ++refused;
      EXPECT_FALSE(d.error().detail.empty()) << "trial " << trial;
      continue;
    }
    std::vector<Frame> out;
    auto r = (*d)->decode(f.stream.units[next() % f.stream.units.size()], out);
    if (!r) {
      EXPECT_FALSE(r.error().detail.empty()) << "trial " << trial;
      continue;
    }
    // A decoder built from damaged tables still yields whole frames of the
    // 78-bone avatar with finite values and unit quaternion axes.
    ++decoded;
    for (const Frame& fr : out) {
      ASSERT_EQ(fr.bones.size(), 78u) << "trial " << trial;
      for (const auto& b : fr.bones) {
        EXPECT_TRUE(std::isfinite(b.length) && std::isfinite(b.position.x) && std::isfinite(b.position.y) &&
                    std::isfinite(b.position.z))
            << "trial " << trial;
        EXPECT_NEAR(b.x_axis.x * b.x_axis.x + b.x_axis.y * b.x_axis.y + b.x_axis.z * b.x_axis.z, 1.0f, 1e-3f)
            << "trial " << trial;
      }
    }
  }
  EXPECT_GT(refused, 0);  // some flips hit checked fields
  EXPECT_GT(decoded, 0);  // and some only change values
}

}  // namespace
}  // namespace signts::codec
