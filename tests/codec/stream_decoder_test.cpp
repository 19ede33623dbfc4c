// SPDX-License-Identifier: MIT
#include "signts/codec/stream_decoder.hpp"

#include <gtest/gtest.h>

#include "signts/codec/generator.hpp"

using namespace signts::codec;

namespace {
struct Carried {
  std::vector<std::vector<std::uint8_t>> payloads;  // one unit each, as PES payloads
  std::vector<std::int64_t> pts;
};
Carried carry(CodecId codec, double seconds) {
  GeneratorOptions o;
  o.seconds = seconds;
  EncoderConfig c;
  c.codec = codec;
  const auto s = encode_clip(generate_motion(o), c).value();
  Carried out;
  const auto header = write_stream_header(s.header);
  for (std::size_t i = 0; i < s.units.size(); ++i) {
    std::vector<std::uint8_t> p;
    if (s.first_frame[i] % 25 == 0) append_unit(p, UnitType::StreamHeader, header);
    append_unit(p, UnitType::AccessUnit, s.units[i]);
    out.payloads.push_back(std::move(p));
    out.pts.push_back(900000 + static_cast<std::int64_t>(s.first_frame[i]) * 3600);
  }
  return out;
}
}  // namespace

TEST(StreamDecoder, GivesEveryFrameItsPtsIncludingInsideV3Groups) {
  for (CodecId codec : {CodecId::V1, CodecId::V3}) {
    const Carried c = carry(codec, 2);
    StreamDecoder d;
    std::vector<Frame> frames;
    for (std::size_t i = 0; i < c.payloads.size(); ++i) d.push(c.payloads[i], c.pts[i], frames);
    ASSERT_EQ(frames.size(), 50u) << codec_name(codec);
    for (std::size_t f = 0; f < frames.size(); ++f)
      EXPECT_EQ(frames[f].pts_90k, 900000 + static_cast<std::int64_t>(f) * 3600);
    EXPECT_EQ(d.stats().damaged_units, 0u);
  }
}

TEST(StreamDecoder, WaitsForAHeaderAndDropsDamagedUnitsWithoutStopping) {
  Carried c = carry(CodecId::V1, 2);
  c.payloads[30][3 + 10] = 0xFF;  // frame 30: reserved quaternion code in the first bone...
  c.payloads[30][3 + 11] = 0xFF;
  c.payloads[31].resize(100);  // frame 31: cut short (broken framing)
  StreamDecoder d;
  std::vector<Frame> frames;
  for (std::size_t i = 10; i < c.payloads.size(); ++i) d.push(c.payloads[i], c.pts[i], frames);
  EXPECT_EQ(d.stats().skipped_before_header, 15u);  // frames 10..24 come before the header at 25
  EXPECT_EQ(d.stats().bad_framing, 1u);
  EXPECT_EQ(frames.size(), 25u - 1u - d.stats().damaged_units);
  EXPECT_FALSE(d.stats().first_problem.empty());
  EXPECT_EQ(frames.front().pts_90k, 900000 + 25 * 3600);
}

// check() (`signts demux --es`: the units are copied, not decoded into frames)
// counts what push() counts, with the same first problem, for every codec and
// every kind of damage: v1 tells without reconstructing, the others decode.
TEST(StreamDecoder, CheckGivesTheCountsOfPushWithoutMakingFrames) {
  for (CodecId codec : {CodecId::V1, CodecId::V2, CodecId::V3, CodecId::V4}) {
    Carried c = carry(codec, 3);
    const std::size_t n = c.payloads.size();
    c.payloads[n / 3][c.payloads[n / 3].size() / 2] ^= 0xFF;  // inside an access unit
    c.payloads[n / 2].resize(c.payloads[n / 2].size() - 7);   // cut short
    if (codec == CodecId::V1) {                               // reserved code, then all-zero quaternion
      c.payloads[n - 5][3 + 10] = c.payloads[n - 5][3 + 11] = 0xFF;
      const std::uint8_t zero[5] = {0x7F, 0xDF, 0xF7, 0xFD, 0xFF};  // 4 x code 511 of 10 bits: 0.0
      std::copy(zero, zero + 5, c.payloads[n - 3].begin() + 3);
    }
    StreamDecoder pushed, checked;
    std::vector<Frame> frames;
    for (std::size_t i = 3; i < n; ++i) {
      pushed.push(c.payloads[i], c.pts[i], frames);
      checked.check(c.payloads[i]);
    }
    const StreamDecoderStats &p = pushed.stats(), &k = checked.stats();
    const std::string what = codec_name(codec);
    EXPECT_EQ(k.access_units, p.access_units) << what;
    EXPECT_EQ(k.frames, p.frames) << what;
    EXPECT_EQ(k.frames, frames.size()) << what;
    EXPECT_EQ(k.damaged_units, p.damaged_units) << what;
    EXPECT_EQ(k.bad_framing, p.bad_framing) << what;
    EXPECT_EQ(k.skipped_before_header, p.skipped_before_header) << what;
    EXPECT_EQ(k.first_problem, p.first_problem) << what;
    EXPECT_EQ(p.bad_framing, 1u) << what;  // the unit cut short
    if (codec == CodecId::V1) {
      EXPECT_EQ(p.damaged_units, 2u) << what;  // reserved code, zero quaternion
    }
  }
}

// push_continued(): a payload whose first unit follows the last access unit
// fed (a unit a split PES finished, or a PES without PTS) is timed on from
// there, for every codec (v3: the frames of its groups); before any time, none.
TEST(StreamDecoder, ContinuedPayloadsAreTimedOnFromTheLastAccessUnit) {
  for (CodecId codec : {CodecId::V1, CodecId::V3, CodecId::V4}) {
    const Carried c = carry(codec, 2);
    StreamDecoder d;
    std::vector<Frame> frames;
    for (std::size_t i = 0; i < c.payloads.size(); ++i) {
      if (i % 3 == 0)
        d.push(c.payloads[i], c.pts[i], frames);
      else
        d.push_continued(c.payloads[i], frames);
    }
    ASSERT_EQ(frames.size(), 50u) << codec_name(codec);
    for (std::size_t f = 0; f < frames.size(); ++f)
      EXPECT_EQ(frames[f].pts_90k, 900000 + static_cast<std::int64_t>(f) * 3600)
          << codec_name(codec) << " " << f;
  }
  const Carried c = carry(CodecId::V4, 1);
  StreamDecoder d;
  std::vector<Frame> frames;
  d.push_continued(c.payloads[0], frames);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_FALSE(frames[0].pts_90k.has_value()) << "no time before a payload that had one";
}

// A packed PES begun before a stream header (a late start or a join, v4
// split mode: docs/format/ts-carriage.md §1.1): its PTS is that of its first
// unit, which the decoder skips. The frames after the header in it were given
// that PTS (two frames early; demux wrote frame 0 at the dropped unit's time).
TEST(StreamDecoder, AccessUnitsBeforeTheHeaderInOnePayloadKeepTheFramesAfterItOnTime) {
  const Carried c = carry(CodecId::V4, 2);
  std::vector<std::uint8_t> packed;  // the units of frames 23 .. 26, the header of frame 25 among them
  for (std::size_t i = 23; i < 27; ++i)
    packed.insert(packed.end(), c.payloads[i].begin(), c.payloads[i].end());
  StreamDecoder d;
  std::vector<Frame> frames;
  d.push(packed, c.pts[23], frames);
  EXPECT_EQ(d.stats().skipped_before_header, 2u);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].pts_90k, c.pts[25]);
  EXPECT_EQ(frames[1].pts_90k, c.pts[26]);
}

// Two recordings joined where the second one was cut mid-second: its v4 units
// before its first header reached the v1 decoder, which called them damaged
// ("v1 access unit is 52 bytes, expected 500"). A header that brings another
// codec makes them what they were: units before that stream's header.
TEST(StreamDecoder, UnitsOfAnotherCodecBeforeItsHeaderAreSkippedNotDamaged) {
  const Carried v1 = carry(CodecId::V1, 1);
  const Carried v4 = carry(CodecId::V4, 2);
  StreamDecoder d;
  std::vector<Frame> frames;
  for (std::size_t i = 0; i < v1.payloads.size(); ++i) d.push(v1.payloads[i], v1.pts[i], frames);
  for (std::size_t i = 20; i < v4.payloads.size(); ++i) d.push(v4.payloads[i], v4.pts[i], frames);
  EXPECT_EQ(d.stats().damaged_units, 0u) << d.stats().first_problem;
  EXPECT_EQ(d.stats().skipped_before_header, 5u);  // v4 frames 20..24, before its header at 25
  EXPECT_TRUE(d.stats().first_problem.empty()) << d.stats().first_problem;
  EXPECT_EQ(frames.size(), 25u + 25u);
  // Damage that a header of the same codec follows stays damage.
  Carried cut = carry(CodecId::V1, 2);
  cut.payloads[23][3 + 10] = 0xFF;
  cut.payloads[23][3 + 11] = 0xFF;
  StreamDecoder e;
  frames.clear();
  for (std::size_t i = 0; i < cut.payloads.size(); ++i) e.push(cut.payloads[i], cut.pts[i], frames);
  EXPECT_EQ(e.stats().damaged_units, 1u);
  EXPECT_EQ(e.stats().skipped_before_header, 0u);
}
