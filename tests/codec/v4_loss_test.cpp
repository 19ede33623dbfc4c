// SPDX-License-Identifier: MIT
// Codec v4 under loss (docs/format/v4.md §7): a unit that depends on a lost or
// damaged one is not decoded, the decoder holds the last pose until the next
// key frame and from there decodes exactly what a loss-free decoder does.
#include <gtest/gtest.h>

#include <set>

#include "signts/codec/codec.hpp"
#include "signts/codec/generator.hpp"
#include "signts/codec/stream_decoder.hpp"

namespace signts::codec {
namespace {
using Bytes = std::vector<std::uint8_t>;

struct Fixture {
  EncodedStream stream;
  std::vector<Frame> reference;  // loss-free decode, one frame per unit
};

const Fixture& fixture() {
  static const Fixture f = [] {
    EncoderConfig c;
    c.codec = CodecId::V4;
    Clip clip = generate_motion({4, {25, 1}, 11});  // 100 frames, keys at 0, 25, 50, 75
    // The signer walks (revision 3 codes the root position): recovery at a key
    // frame must be exact for the root too.
    for (std::size_t i = 0; i < clip.frames.size(); ++i)
      clip.frames[i].bones[0].position +=
          glm::vec3{0.5f * static_cast<float>(i), 0, 15.0f * static_cast<float>(i)};
    auto s = encode_clip(clip, c);
    SIGNTS_ASSERT(s.ok(), "encode");
    auto d = decode_stream(serialize_stream(*s, 25));
    SIGNTS_ASSERT(d.ok() && d->frames.size() == 100, "decode");
    return Fixture{std::move(*s), std::move(d->frames)};
  }();
  return f;
}

/// The stream with the units in `drop` left out (a header before every key frame).
Bytes stream_without(const std::set<std::size_t>& drop, std::size_t damaged = ~std::size_t{0}) {
  const Fixture& f = fixture();
  const Bytes header = write_stream_header(f.stream.header);
  Bytes out;
  for (std::size_t i = 0; i < f.stream.units.size(); ++i) {
    if (i % 25 == 0) append_unit(out, UnitType::StreamHeader, header);
    if (drop.count(i)) continue;
    Bytes au = f.stream.units[i];
    if (i == damaged) au = {0xFF, 0xFF, 0xFF, 0xFF, 0x12};
    append_unit(out, UnitType::AccessUnit, au);
  }
  return out;
}

/// What a receiver must output for each received unit: the reference frame, or
/// the last good frame while it waits for a key frame.
std::vector<Frame> expected_after_loss(const std::set<std::size_t>& lost) {
  const Fixture& f = fixture();
  std::vector<Frame> want;
  bool holding = false;
  const Frame* last = nullptr;
  for (std::size_t i = 0; i < f.reference.size(); ++i) {
    if (lost.count(i)) {
      holding = true;
      continue;
    }
    if (i % 25 == 0) holding = false;
    if (holding) {
      if (last) want.push_back(*last);
      continue;
    }
    want.push_back(f.reference[i]);
    last = &f.reference[i];
  }
  return want;
}

void expect_frames(const std::vector<Frame>& got, const std::vector<Frame>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i], want[i]) << "output frame " << i;
}

TEST(V4Loss, SingleDroppedUnitHoldsUntilTheNextKeyFrame) {
  for (std::size_t lost : {1u, 12u, 24u, 26u, 49u, 99u}) {
    auto d = decode_stream(stream_without({lost}));
    ASSERT_TRUE(d) << d.error().message();
    expect_frames(d->frames, expected_after_loss({lost}));
    // What was held is counted (decode said nothing): the units after the lost
    // one up to the next key frame (every 25th), none when a key frame follows.
    const std::size_t next_key = (lost / 25 + 1) * 25, held = std::min<std::size_t>(next_key, 100) - lost - 1;
    EXPECT_EQ(d->held_units, held) << lost;
    EXPECT_EQ(d->gaps, held > 0 ? 1u : 0u) << lost;
    if (held > 0) {
      EXPECT_EQ(d->first_held, lost) << lost;  // the unit after it, one index earlier
    }
  }
}

TEST(V4Loss, BurstsAndLostKeyFrames) {
  for (const std::set<std::size_t>& lost :
       {std::set<std::size_t>{30, 31, 32, 33, 34, 35, 36, 37, 38, 39, 40}, std::set<std::size_t>{50},
        std::set<std::size_t>{0}, std::set<std::size_t>{10, 60, 61, 75}}) {
    auto d = decode_stream(stream_without(lost));
    ASSERT_TRUE(d) << d.error().message();
    expect_frames(d->frames, expected_after_loss(lost));
  }
}

TEST(V4Loss, DamagedUnitIsDroppedAndTheDecoderResumesAtTheKeyFrame) {
  StreamDecoder sd;
  std::vector<Frame> out;
  sd.push(stream_without({}, 30), std::nullopt, out);
  EXPECT_EQ(sd.stats().damaged_units, 1u);
  expect_frames(out, expected_after_loss({30}));
}

TEST(V4Loss, JoiningAtAnyUnitDecodesExactlyFromTheNextKeyFrame) {
  const Fixture& f = fixture();
  const Bytes header = write_stream_header(f.stream.header);
  for (std::size_t join = 0; join < f.stream.units.size(); ++join) {
    StreamDecoder sd;
    std::vector<Frame> out;
    for (std::size_t i = join; i < f.stream.units.size(); ++i) {
      Bytes payload;
      if (i % 25 == 0) append_unit(payload, UnitType::StreamHeader, header);
      append_unit(payload, UnitType::AccessUnit, f.stream.units[i]);
      sd.push(payload, std::nullopt, out);
    }
    const std::size_t first_key = (join + 24) / 25 * 25;
    const std::size_t want = first_key >= 100 ? 0 : 100 - first_key;
    ASSERT_EQ(out.size(), want) << "join at " << join;
    for (std::size_t k = 0; k < out.size(); ++k)
      ASSERT_EQ(out[k], f.reference[first_key + k]) << "join at " << join << ", frame " << first_key + k;
    EXPECT_LE(first_key - join, 24u) << "decodes within one second";
  }
}

TEST(V4Loss, ReorderedUnitIsNotDecodedOutOfSequence) {
  const Fixture& f = fixture();
  Bytes s;
  append_unit(s, UnitType::StreamHeader, write_stream_header(f.stream.header));
  for (std::size_t i : {0u, 1u, 3u, 2u, 4u}) append_unit(s, UnitType::AccessUnit, f.stream.units[i]);
  auto d = decode_stream(s);
  ASSERT_TRUE(d);
  ASSERT_EQ(d->frames.size(), 5u);
  EXPECT_EQ(d->frames[1], f.reference[1]);
  for (std::size_t k = 2; k < 5; ++k) EXPECT_EQ(d->frames[k], f.reference[1]) << "held";
}

}  // namespace
}  // namespace signts::codec
