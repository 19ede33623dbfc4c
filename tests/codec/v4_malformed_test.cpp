// SPDX-License-Identifier: MIT
// Malformed v4 input (docs/format/v4.md §9): hostile headers, crafted access
// units, truncations and corrupted bytes. Specific errors, never a crash.
#include <gtest/gtest.h>

#include <array>
#include <random>

#include "signts/codec/codec.hpp"
#include "signts/codec/generator.hpp"
#include "signts/codec/stream_decoder.hpp"
#include "signts/codec/v4_params.hpp"
#include "signts/core/crc32.hpp"
#include "v4/v4_model.hpp"

namespace signts::codec {
namespace {
using core::ErrorCode;
using Bytes = std::vector<std::uint8_t>;

EncodedStream fixture() {
  EncoderConfig c;
  c.codec = CodecId::V4;
  auto s = encode_clip(generate_motion({2, {25, 1}, 8}), c);
  SIGNTS_ASSERT(s.ok(), "encode");
  return *s;
}

/// A key frame built symbol by symbol with the decoder's own contexts.
struct Crafted {
  StreamHeader header = fixture().header;
  v4::Model model{header, *v4_parameters(header)};
  v4::RangeEncoder rc;
  /// `moving`: the group_moves flags of the coded groups.
  Crafted(std::uint8_t valid, std::uint8_t moving) {
    model.reset_key();
    rc.encode_bypass(1, 1);
    rc.encode_bypass(0, v4::kSeqBits);
    for (unsigned g = 0; g < kGroupCount; ++g) rc.encode(model.contexts().valid[g][1], (valid >> g) & 1u);
    const std::uint8_t coded = v4::coded_groups(valid);
    for (unsigned g = 0; g < kGroupCount; ++g)
      if ((coded >> g) & 1u) rc.encode(model.contexts().group_moves[1][g][1], (moving >> g) & 1u);
  }
  std::array<unsigned, kBoneCount> before{};  // a component of the bone coded so far is non-zero
  /// bone_moves = 1; `parent_moves`: the parent's bone_moves in this unit (1 for the root).
  void bone_moves(std::size_t bone, unsigned parent_moves) {
    rc.encode(model.contexts().bone_moves[1][v4::bone_class(bone)][1][parent_moves], 1);
  }
  void residual(std::size_t bone, std::size_t comp, std::int32_t code) {
    v4::write_residual(rc, model.contexts(), true, bone, comp, model.track(bone).prev_state[comp], code,
                       before[bone]);
    before[bone] |= code != 0 ? 1u : 0u;
  }
  core::Result<void> decode() {
    const Bytes au = rc.finish();
    auto d = create_decoder(header);
    SIGNTS_ASSERT(d.ok(), "decoder");
    std::vector<Frame> out;
    auto r = (*d)->decode(au, out);
    if (!r) {
      EXPECT_TRUE(out.empty());
    }
    return r;
  }
};

ErrorCode header_error(Bytes h) {
  auto p = parse_stream_header(h);
  if (!p) return p.error().code;
  auto d = create_decoder(*p);
  return d ? ErrorCode::Ok : d.error().code;
}

/// The header with the v4_parameters data replaced (CRC recomputed).
Bytes header_with_params(const Bytes& params) {
  StreamHeader h = fixture().header;
  h.tables = {CodecTable{kTableV4Parameters, params}};
  return write_stream_header(h);
}

TEST(V4Malformed, HostileHeaders) {
  const Bytes good = make_v4_table(V4Parameters{}).data;
  EXPECT_EQ(header_error(header_with_params(good)), ErrorCode::Ok);
  Bytes p = good;
  p[0] = p[1] = 0;  // zero tolerance
  EXPECT_EQ(header_error(header_with_params(p)), ErrorCode::BadValue);
  p = good;
  p[2] = 0;  // key interval 0
  EXPECT_EQ(header_error(header_with_params(p)), ErrorCode::BadValue);
  p = good;
  p[5] = 0;  // a step scale 0
  EXPECT_EQ(header_error(header_with_params(p)), ErrorCode::BadValue);
  p = good;
  p[9] = 1;  // reserved flags
  EXPECT_EQ(header_error(header_with_params(p)), ErrorCode::BadValue);
  p = good;
  p[10] = 1;  // syntax revisions 1 and 2 (never released) or any other than 3 and 4
  EXPECT_EQ(header_error(header_with_params(p)), ErrorCode::UnsupportedVersion);
  p[10] = 2;
  EXPECT_EQ(header_error(header_with_params(p)), ErrorCode::UnsupportedVersion);
  p[10] = 5;
  EXPECT_EQ(header_error(header_with_params(p)), ErrorCode::UnsupportedVersion);
  p[10] = 0;
  EXPECT_EQ(header_error(header_with_params(p)), ErrorCode::UnsupportedVersion);
  p[10] = 3;  // revision 3 (every context at 1/2) is still read
  EXPECT_EQ(header_error(header_with_params(p)), ErrorCode::Ok);
  p = good;
  p[11] = 0;  // root position step 0
  EXPECT_EQ(header_error(header_with_params(p)), ErrorCode::BadValue);
  p = good;
  p.pop_back();  // the 11-byte table of revision 2
  EXPECT_EQ(header_error(header_with_params(p)), ErrorCode::UnsupportedVersion);
  p.pop_back();  // the 10-byte table of revision 1
  EXPECT_EQ(header_error(header_with_params(p)), ErrorCode::UnsupportedVersion);
  p.pop_back();
  EXPECT_EQ(header_error(header_with_params(p)), ErrorCode::BadCount);
  p = good;
  p.push_back(0);
  EXPECT_EQ(header_error(header_with_params(p)), ErrorCode::BadCount);
  StreamHeader h = fixture().header;
  h.tables.clear();
  EXPECT_EQ(header_error(write_stream_header(h)), ErrorCode::NotFound);
  h = fixture().header;
  h.frames_per_au = 2;
  EXPECT_EQ(header_error(write_stream_header(h)), ErrorCode::BadValue);
}

TEST(V4Malformed, HostileSkeletonDeltas) {
  const Bytes good = write_stream_header(fixture().header);
  ASSERT_EQ(good[13], 0) << "delta_count of the built-in skeleton";
  auto with_delta = [&](const Bytes& delta) {
    Bytes h(good.begin(), good.begin() + 13);
    h.insert(h.end(), delta.begin(), delta.end());
    h.insert(h.end(), good.begin() + 14, good.end() - 4);
    core::put_u32(h, core::crc32_mpeg2(h));
    return h;
  };
  EXPECT_EQ(header_error(with_delta({1, 7, 1, 0x43, 0x96, 0, 0})), ErrorCode::Ok);  // bone 7 length 300
  EXPECT_EQ(header_error(with_delta({79})), ErrorCode::BadCount);                   // hostile count
  EXPECT_EQ(header_error(with_delta({1, 78, 1, 0x43, 0x96, 0, 0})), ErrorCode::BadValue);  // bone past 77
  EXPECT_EQ(header_error(with_delta({1, 7, 0})), ErrorCode::BadValue);                     // empty mask
  EXPECT_EQ(header_error(with_delta({1, 7, 0x11, 0x43, 0x96, 0, 0})), ErrorCode::BadValue);
  EXPECT_EQ(header_error(with_delta({1, 7, 1, 0x7F, 0xC0, 0, 0})), ErrorCode::BadValue);  // NaN
  EXPECT_EQ(header_error(with_delta({1, 7, 1, 0xC3, 0x96, 0, 0})), ErrorCode::BadValue);  // negative length
  EXPECT_EQ(header_error(with_delta({2, 7, 1, 0x43, 0x96, 0, 0, 7, 1, 0x43, 0x96, 0, 0})),
            ErrorCode::BadValue);                                  // not increasing
  EXPECT_NE(header_error(with_delta({3, 7, 15})), ErrorCode::Ok);  // entries run into the table list
  for (std::size_t n = 0; n < good.size(); ++n)
    EXPECT_NE(header_error(Bytes(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n))), ErrorCode::Ok)
        << "header cut to " << n << " bytes";
}

TEST(V4Malformed, CraftedAccessUnits) {
  {
    Crafted c(0x01, 0x01);  // body only; bone 0 still in place, rotation x: the exponent runs to 24
    c.bone_moves(0, 1);
    for (std::size_t k = 3; k < 6; ++k) c.residual(0, k, 0);  // the root position (revision 3)
    c.rc.encode(c.model.contexts().zero[1][0][0][0][0], 1);
    c.rc.encode(c.model.contexts().sign[1][0][0][0], 0);
    for (unsigned e = 0; e < v4::kMaxExponent; ++e)
      c.rc.encode(e < v4::kBoneExpBins ? c.model.contexts().exp_bone[1][0][0][0][e]
                                       : c.model.contexts().exp_comp[1][0][e],
                  1);
    auto r = c.decode();
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::BadValue);
    EXPECT_NE(r.error().detail.find("too large"), std::string::npos) << r.error().detail;
  }
  {
    Crafted c(0x01, 0x01);  // a rotation residual far beyond a half turn
    c.bone_moves(0, 1);
    for (std::size_t k = 3; k < 6; ++k) c.residual(0, k, 0);
    c.residual(0, 0, 1 << 23);
    c.residual(0, 1, 0);
    c.residual(0, 2, 0);
    auto r = c.decode();
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().detail.find("half turn"), std::string::npos) << r.error().detail;
  }
  {
    Crafted c(0x01, 0x01);  // the root more than 1 km from the origin
    c.bone_moves(0, 1);
    c.residual(0, 3, 1 << 23);  // 2^23 root steps of T / 4
    c.residual(0, 4, 0);
    c.residual(0, 5, 0);
    for (std::size_t k = 0; k < 3; ++k) c.residual(0, k, 0);
    auto r = c.decode();
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::BadValue);
    EXPECT_NE(r.error().detail.find("1 km"), std::string::npos) << r.error().detail;
  }
  {
    Crafted c(0x03, 0x02);  // body still, then a face point kilometres away
    c.bone_moves(16, 0);
    c.residual(16, 3, 1 << 23);
    c.residual(16, 4, 0);
    c.residual(16, 5, 0);
    auto r = c.decode();
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().detail.find("10 m"), std::string::npos) << r.error().detail;
  }
  {
    // Revision 4: a finger segment's twist against rest coded past a half turn
    // (body still; left hand: the wrist still, the thumb's first segment moves).
    Crafted c(0x05, 0x04);
    auto& moves = c.model.contexts().bone_moves;
    c.rc.encode(moves[1][v4::bone_class(36)][1][0], 0);  // the wrist: still (its forearm is)
    c.rc.encode(moves[1][v4::bone_class(37)][1][0], 1);  // thumb segment 1: moves
    c.residual(37, 0, 0);
    c.residual(37, 1, 1 << 20);  // the twist code
    c.residual(37, 2, 0);
    auto r = c.decode();
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::BadValue);
    EXPECT_NE(r.error().detail.find("half turn"), std::string::npos) << r.error().detail;
  }
  {
    Crafted c(0x00, 0x00);  // nothing valid: a valid unit of one or two bytes
    EXPECT_TRUE(c.decode());
  }
}

TEST(V4Malformed, UnitsCutShortOrExtended) {
  const EncodedStream s = fixture();
  auto decode_units = [&](std::size_t index, const Bytes& au) {
    auto d = create_decoder(s.header);
    SIGNTS_ASSERT(d.ok(), "decoder");
    std::vector<Frame> out;
    for (std::size_t i = 0; i < index; ++i) SIGNTS_ASSERT((*d)->decode(s.units[i], out).ok(), "prefix");
    const std::size_t before = out.size();
    auto r = (*d)->decode(au, out);
    if (!r) {
      EXPECT_EQ(out.size(), before) << "no partial output";
    }
    return r;
  };
  std::size_t caught = 0, total = 0, extended_caught = 0;
  for (std::size_t i = 0; i < s.units.size(); ++i) {
    const Bytes& au = s.units[i];
    Bytes extended = au;
    extended.push_back(0x5A);
    extended_caught += !decode_units(i, extended);
    for (std::size_t cut = 1; cut <= std::min<std::size_t>(au.size(), 4); ++cut) {
      ++total;
      caught += !decode_units(i, Bytes(au.begin(), au.end() - static_cast<std::ptrdiff_t>(cut)));
    }
  }
  EXPECT_GE(caught * 100, total * 95) << caught << " of " << total << " truncations caught";
  EXPECT_GE(extended_caught * 100, s.units.size() * 95) << extended_caught << " of " << s.units.size();
  Bytes ff = {0xFF, 0xFF, 0xFF, 0xFF};
  auto r = decode_units(0, ff);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::CorruptPrefixCode);
}

TEST(V4Malformed, CorruptedBytesNeverCrash) {
  const EncodedStream s = fixture();
  const Bytes sgn = serialize_stream(s, 25);
  std::mt19937 rng(3);
  for (int t = 0; t < 3000; ++t) {
    Bytes b = sgn;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < flips; ++k) b[rng() % b.size()] ^= static_cast<std::uint8_t>(1 + rng() % 255);
    auto d = decode_stream(b);  // an error or frames, bounded
    if (d) {
      EXPECT_LE(d->frames.size(), s.units.size());
    } else {
      EXPECT_FALSE(d.error().message().empty());
      EXPECT_EQ(d.error().message().find('\n'), std::string::npos);
    }
    StreamDecoder sd;  // the lenient receiver drops what it cannot decode
    std::vector<Frame> out;
    sd.push(b, std::nullopt, out);
    EXPECT_LE(out.size(), s.units.size());
  }
  for (std::size_t n = 0; n < sgn.size(); n += 3) {  // every cut of the file is a located error or a prefix
    auto d = decode_stream(Bytes(sgn.begin(), sgn.begin() + static_cast<std::ptrdiff_t>(n)));
    if (!d) {
      EXPECT_NE(d.error().where.byte_offset, core::Location::kUnset) << n;
    }
  }
}

}  // namespace
}  // namespace signts::codec
