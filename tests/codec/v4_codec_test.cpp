// SPDX-License-Identifier: MIT
// Codec v4 round trips, the object-space error bound, header size, static and
// invalid groups, key frames, the rate target (docs/format/v4.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <glm/gtc/quaternion.hpp>

#include "signts/codec/codec.hpp"
#include "signts/codec/evaluate.hpp"
#include "signts/codec/generator.hpp"
#include "signts/codec/v4_params.hpp"
#include "v4/v4_model.hpp"

namespace signts::codec {
namespace {

EncoderConfig v4_config(float max_error_mm = 1.0f) {
  EncoderConfig c;
  c.codec = CodecId::V4;
  c.max_error_mm = max_error_mm;
  return c;
}

struct RoundTrip {
  EncodedStream stream;
  DecodedStream decoded;
};

RoundTrip round_trip(const Clip& clip, const EncoderConfig& config) {
  auto s = encode_clip(clip, config);
  SIGNTS_ASSERT(s.ok(), "encode");
  const auto bytes = serialize_stream(*s, header_interval_frames(s->header));
  auto d = decode_stream(bytes);
  SIGNTS_ASSERT(d.ok(), "decode");
  return {std::move(*s), std::move(*d)};
}

double kbps(const EncodedStream& s, const Clip& clip) {
  return static_cast<double>(stream_payload_bytes(s, header_interval_frames(s.header))) * 8 /
         clip.duration_s() / 1000;
}

TEST(V4Codec, RoundTripStaysWithinTheTolerance) {
  const Clip clip = generate_motion({8, {25, 1}, 3});
  for (float tol : {0.5f, 1.0f, 2.0f}) {
    const RoundTrip rt = round_trip(clip, v4_config(tol));
    ASSERT_EQ(rt.decoded.frames.size(), clip.frames.size());
    Clip decoded = clip;
    decoded.frames = rt.decoded.frames;
    const ErrorReport e = compare_clips(clip, decoded);
    EXPECT_LE(e.overall.tip_mm.p99, tol) << tol;
    EXPECT_LE(e.overall.tip_mm.max, 2 * tol) << tol;
    EXPECT_LE(e.overall.shell_mm.p99, tol) << tol;
    EXPECT_LE(e.overall.face_mm.max, tol) << tol;
  }
}

// A limb that swings by 135-180 degrees in one frame (a tracker's glitch: an
// arm flipped for a few frames) leaves a residual so large that the rounded
// code and its six face neighbours miss the budget, and the encoder used to
// send the best of those: end points 1.14-1.48 mm off at T = 1 mm. It now
// searches on until a code passes.
TEST(V4Codec, ALimbSwungByAHalfTurnInOneFrameStaysWithinTheTolerance) {
  const Clip base = generate_motion({4, {25, 1}, 1});
  auto turn = [](Bone& bone, glm::vec3 axis, float deg) {
    const glm::mat3 r = glm::mat3_cast(glm::angleAxis(glm::radians(deg), glm::normalize(axis)));
    bone.x_axis = r * bone.x_axis;
    bone.y_axis = r * bone.y_axis;
    bone.z_axis = r * bone.z_axis;
  };
  for (float deg : {135.0f, 170.0f, 180.0f}) {
    Clip clip = base;
    for (std::size_t i : {10u, 11u, 12u, 40u}) {
      turn(clip.frames[i].bones[7], {0, 0, 1}, deg);   // left upper arm
      turn(clip.frames[i].bones[10], {1, 0, 0}, deg);  // right upper arm
    }
    const RoundTrip rt = round_trip(clip, v4_config(1.0f));
    Clip decoded = clip;
    decoded.frames = rt.decoded.frames;
    const ErrorReport e = compare_clips(clip, decoded);
    EXPECT_LE(e.overall.end_mm.max, 1.0) << deg;
    EXPECT_LE(e.overall.tip_mm.max, 1.0) << deg;
    EXPECT_LE(e.overall.shell_mm.p99, 1.0) << deg;
  }
}

// A decoder refuses a root over 1 km from the origin and a face point over
// 10 m from the head (docs/format/v4.md §5.3). The encoder wrote such streams
// from a wild input (exit 0), which then failed to decode; it now aims at the
// limit, and the stream decodes.
TEST(V4Codec, EveryStreamTheEncoderWritesDecodesEvenFromAWildInput) {
  Clip clip = generate_motion({2, {25, 1}, 1});
  for (std::size_t i = 30; i < clip.frames.size(); ++i) {
    clip.frames[i].bones[0].position.x += 1.2e6f;   // the root 1.2 km away
    clip.frames[i].bones[17].position.z += 2.0e4f;  // a face point 20 m from the head
  }
  auto s = encode_clip(clip, v4_config(1.0f));
  ASSERT_TRUE(s.ok());
  auto d = decode_stream(serialize_stream(*s, header_interval_frames(s->header)));
  ASSERT_TRUE(d.ok()) << d.error().message();
  ASSERT_EQ(d->frames.size(), clip.frames.size());
  EXPECT_LE(std::fabs(d->frames.back().bones[0].position.x), 1.0e6f);
  EXPECT_LE(std::fabs(d->frames.back().bones[17].position.z), 1.0e4f);
}

TEST(V4Codec, FinerToleranceCostsMore) {
  const Clip clip = generate_motion({4, {25, 1}, 5});
  double last = 1e9;
  for (float tol : {0.25f, 0.5f, 1.0f, 2.0f, 4.0f}) {
    const double r = kbps(round_trip(clip, v4_config(tol)).stream, clip);
    EXPECT_LT(r, last) << tol;
    last = r;
  }
}

TEST(V4Codec, DeterministicAndDecoderMatchesEncoderReconstruction) {
  const Clip clip = generate_motion({3, {25, 1}, 9});
  auto a = encode_clip(clip, v4_config());
  auto b = encode_clip(clip, v4_config());
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->units, b->units);
  // Decoding twice with fresh decoders gives identical frames (no hidden state).
  const auto bytes = serialize_stream(*a, 25);
  auto d1 = decode_stream(bytes), d2 = decode_stream(bytes);
  ASSERT_TRUE(d1 && d2);
  EXPECT_EQ(d1->frames, d2->frames);
}

TEST(V4Codec, CompactHeaderRepeatedBeforeEveryKeyFrame) {
  const Clip clip = generate_motion({3, {25, 1}, 1});
  auto s = encode_clip(clip, v4_config());
  ASSERT_TRUE(s);
  const auto header = write_stream_header(s->header);
  EXPECT_EQ(header.size(), 34u);
  EXPECT_EQ(header_interval_frames(s->header), 25u);
  auto p = v4_parameters(s->header);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->max_error_um, 1000);
  EXPECT_EQ(p->key_interval, 25);
  EXPECT_EQ(p->revision, kV4Revision);
  const auto bytes = serialize_stream(*s, header_interval_frames(s->header));
  auto d = decode_stream(bytes);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->headers, 3u);  // frames 0, 25, 50
}

TEST(V4Codec, SkeletonDeltaRoundTripsAndStaysSmall) {
  Clip clip = generate_motion({1, {25, 1}, 1});
  clip.skeleton.rest[7].length = 301.5f;
  clip.skeleton.rest[44].position.y = 21.25f;
  for (auto& f : clip.frames) {
    f.bones[7].length = 301.5f;
    f.bones[44].position.y = 21.25f;
  }
  auto s = encode_clip(clip, v4_config());
  ASSERT_TRUE(s);
  const auto header = write_stream_header(s->header);
  EXPECT_EQ(header.size(), 34u + 2 * 6);  // two bones: index, mask, one f32 each
  auto h = parse_stream_header(header);
  ASSERT_TRUE(h) << h.error().message();
  EXPECT_EQ(*h, s->header);
  EXPECT_EQ(h->lengths[7], 301.5f);
  EXPECT_EQ(h->positions[44].y, 21.25f);
}

TEST(V4Codec, StaticBonesCostAlmostNothing) {
  Clip clip;
  clip.frames.assign(100, rest_frame(clip.skeleton));
  auto s = encode_clip(clip, v4_config());
  ASSERT_TRUE(s);
  std::size_t inter = 0;
  for (std::size_t i = 0; i < s->units.size(); ++i)
    if (i % 25 != 0) inter += s->units[i].size();
  EXPECT_LE(static_cast<double>(inter) / 96, 1.5) << "bytes per inter frame of a still avatar";
}

// Revision 3 carries the root bone's position: a signer who walks 2 m and leans
// decodes with the root within its share of T (a quarter-T step) and the fingertips within 2 T.
TEST(V4Codec, WalkingRootIsCarried) {
  Clip clip = generate_motion({6, {25, 1}, 7});
  const std::size_t n = clip.frames.size();
  const glm::vec3 start = clip.frames[0].bones[0].position;
  for (std::size_t i = 0; i < n; ++i) {
    const float t = static_cast<float>(i) / static_cast<float>(n - 1);
    glm::vec3& p = clip.frames[i].bones[0].position;
    // 2 m forward with an easing start and stop, a sway and a bob.
    p = start + glm::vec3{40.0f * std::sin(12.0f * t), 15.0f * std::sin(25.0f * t),
                          2000.0f * (t - std::sin(6.2831853f * t) / 6.2831853f)};
  }
  for (float tol : {0.5f, 1.0f}) {
    const RoundTrip rt = round_trip(clip, v4_config(tol));
    ASSERT_EQ(rt.decoded.frames.size(), n);
    double root_max = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const glm::vec3 d = rt.decoded.frames[i].bones[0].position - clip.frames[i].bones[0].position;
      root_max = std::max(root_max, static_cast<double>(std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z)));
    }
    EXPECT_LE(root_max, 0.22 * tol) << tol;  // rounding to T / 4: at most sqrt(3) / 8 T
    Clip decoded = clip;
    decoded.frames = rt.decoded.frames;
    const ErrorReport e = compare_clips(clip, decoded);
    EXPECT_LE(e.overall.tip_mm.p99, tol) << tol;
    EXPECT_LE(e.overall.tip_mm.max, 2 * tol) << tol;
    EXPECT_LE(e.overall.face_mm.max, tol) << tol;
    // The walk costs bits, but far less than the motion itself.
    Clip still = clip;
    for (std::size_t i = 0; i < n; ++i) still.frames[i].bones[0].position = start;
    EXPECT_LT(kbps(rt.stream, clip), 1.5 * kbps(round_trip(still, v4_config(tol)).stream, clip)) << tol;
  }
}

// A root that does not move costs what it cost before revision 3: nothing per frame.
TEST(V4Codec, StillRootCostsNothingExtra) {
  Clip at_rest;
  at_rest.frames.assign(50, rest_frame(at_rest.skeleton));
  Clip moved = at_rest;  // the root stands still, away from its rest place
  for (auto& f : moved.frames) f.bones[0].position += glm::vec3{120.0f, -30.0f, 500.0f};
  auto a = encode_clip(at_rest, v4_config());
  auto s = encode_clip(moved, v4_config());
  ASSERT_TRUE(a && s);
  ASSERT_EQ(a->units.size(), s->units.size());
  for (std::size_t i = 0; i < s->units.size(); ++i)
    if (i % 25 != 0) {
      EXPECT_EQ(s->units[i].size(), a->units[i].size()) << "inter frame " << i;
    }
  auto d = decode_stream(serialize_stream(*s, 25));
  ASSERT_TRUE(d);
  for (const auto& f : d->frames) {
    const glm::vec3 e = f.bones[0].position - moved.frames[0].bones[0].position;
    EXPECT_LE(std::fabs(e.x) + std::fabs(e.y) + std::fabs(e.z), 0.3f);
  }
}

// Revision 4 (docs/format/v4.md §4.4, §6.2) starts the contexts from trained
// probabilities, lets the middle, ring and little finger use the innovation of
// the finger before, and codes a finger segment's twist against rest on its
// own. Both revisions meet the tolerance; revision 4 needs fewer bytes
// (tests/import/real_data_test.cpp: on real signing). A decoder still reads
// revision 3.
TEST(V4Codec, Revision4MeetsTheToleranceInFewerBytes) {
  const Clip clip = generate_motion({4, {25, 1}, 11});
  EncoderConfig r3 = v4_config();
  r3.v4_revision = 3;
  const RoundTrip a = round_trip(clip, r3);
  const RoundTrip b = round_trip(clip, v4_config());
  auto pa = v4_parameters(a.stream.header);
  auto pb = v4_parameters(b.stream.header);
  ASSERT_TRUE(pa && pb);
  EXPECT_EQ(pa->revision, 3);
  EXPECT_EQ(pb->revision, kV4Revision);
  ASSERT_EQ(a.decoded.frames.size(), clip.frames.size());
  ASSERT_EQ(b.decoded.frames.size(), clip.frames.size());
  for (const RoundTrip* rt : {&a, &b}) {
    Clip decoded = clip;
    decoded.frames = rt->decoded.frames;
    const ErrorReport e = compare_clips(clip, decoded);
    EXPECT_LE(e.overall.tip_mm.p99, 1.0);
    EXPECT_LE(e.overall.tip_mm.max, 2.0);
    EXPECT_LE(e.overall.shell_mm.p99, 1.0);
    EXPECT_LE(e.overall.face_mm.max, 1.0);
  }
  // Trained on real signing; this generated motion, which it never saw, is smaller too.
  EXPECT_LT(kbps(b.stream, clip), 0.99 * kbps(a.stream, clip));
  EncoderConfig bad = v4_config();
  bad.v4_revision = 2;
  EXPECT_FALSE(encode_clip(clip, bad).ok());
}

// Fingers that bend together: every finger but the thumb flexes, with a jitter
// from frame to frame as a keypoint tracker's (the body and face still), either
// the same for every finger or each its own. Revision 4 predicts the middle,
// ring and little finger from the innovation of the finger before, so the first
// clip costs it far less than the second, against revision 3.
TEST(V4Codec, FingersThatBendTogetherCostLessInRevision4) {
  const Clip base = generate_motion({4, {25, 1}, 11});
  auto flexing = [&](bool together) {
    Clip c = base;
    for (std::size_t i = 0; i < c.frames.size(); ++i) {
      Frame& f = c.frames[i];
      for (std::size_t b = 0; b < kBodyBones + kFaceBones; ++b) f.bones[b] = base.frames[0].bones[b];
      for (std::size_t hand = 0; hand < 2; ++hand) {
        const std::size_t wrist = kBodyBones + kFaceBones + hand * kHandBones;
        f.bones[wrist] = base.frames[0].bones[wrist];
        for (std::size_t finger = 1; finger < 5; ++finger)
          for (std::size_t seg = 0; seg < 4; ++seg) {
            const std::size_t b = wrist + 1 + finger * 4 + seg;
            const Bone& rest = base.frames[0].bones[b];
            // A jitter of up to 0.06 rad: one draw per frame and segment, or per finger too.
            std::uint32_t h =
                static_cast<std::uint32_t>(i * 131 + seg * 7 + (together ? 0 : finger * 1013)) + 1;
            h ^= h << 13;
            h ^= h >> 17;
            h ^= h << 5;
            const double jitter = 0.06 * (static_cast<double>(h % 2001) / 1000.0 - 1.0);
            const auto a = static_cast<float>(
                0.5 + 0.2 * std::sin(2 * 3.14159265 * static_cast<double>(i) / 37) + jitter);
            const float co = std::cos(a), si = std::sin(a);
            f.bones[b].x_axis = rest.x_axis;  // flexion about the segment's own x axis
            f.bones[b].y_axis = co * rest.y_axis + si * rest.z_axis;
            f.bones[b].z_axis = -si * rest.y_axis + co * rest.z_axis;
          }
      }
    }
    return c;
  };
  auto ratio = [](const Clip& c) {
    EncoderConfig r3 = v4_config();
    r3.v4_revision = 3;
    return kbps(round_trip(c, v4_config()).stream, c) / kbps(round_trip(c, r3).stream, c);
  };
  const double apart = ratio(flexing(false)), together = ratio(flexing(true));
  std::printf("revision 4 / revision 3: %.3f (each finger its own jitter), %.3f (together)\n", apart,
              together);
  EXPECT_LT(together, apart - 0.15);
  // Fingers whose jitter is each their own: the neighbour is rarely taken
  // (kNeighbourMargin), and this motion, unlike real signing, is not what the
  // table was trained on (and it turns each segment about its own x axis from
  // a generated pose, which against rest is part twist): revision 4 may cost a
  // little more here, not much.
  EXPECT_LT(apart, 1.05);
}

// The trained start (docs/format/v4.md §4.4): the listed contexts start at
// their p0 with a count of 8, every other one as in revision 3. The group flags
// (valid, group_moves: indices 0..23) are never trained, so that an absent or
// still signer costs what it cost in revision 3.
TEST(V4Codec, TrainedStartIsTheTable) {
  const auto table = v4::trained_contexts();
  ASSERT_GT(table.size(), 500u);
  v4::Contexts flat, trained;
  flat.reset(false);
  trained.reset(true);
  std::size_t listed = 0;
  for (std::size_t i = 0; i < v4::kContextCount; ++i) {
    const v4::BitModel& f = flat.all()[i];
    const v4::BitModel& t = trained.all()[i];
    EXPECT_EQ(f.p0, v4::kProbOne / 2);
    EXPECT_EQ(f.count, 0);
    if (listed < table.size() && table[listed].index == i) {
      EXPECT_GE(i, 24u) << "a group flag is trained";
      EXPECT_EQ(t.p0, table[listed].p0) << i;
      EXPECT_EQ(t.count, v4::kTrainedCount) << i;
      ++listed;
    } else {
      EXPECT_EQ(t.p0, f.p0) << i;
      EXPECT_EQ(t.count, 0) << i;
    }
  }
  EXPECT_EQ(listed, table.size()) << "indices ascending";
}

// Coarse tolerances (a --kbps search goes up to 65 mm): a step can carry a
// code past a half turn (a finger's twist near 180 degrees); the encoder then
// sends the prediction, never an invalid code, and the stream decodes.
TEST(V4Codec, CoarseTolerancesEncodeAndDecode) {
  const Clip clip = generate_motion({3, {25, 1}, 5});
  for (float tol : {8.0f, 30.0f, 65.0f}) {
    const RoundTrip rt = round_trip(clip, v4_config(tol));
    EXPECT_EQ(rt.decoded.frames.size(), clip.frames.size()) << tol;
  }
}

TEST(V4Codec, InvalidGroupsCostNothing) {
  Clip clip = generate_motion({2, {25, 1}, 4});
  Clip no_hands = clip;
  for (auto& f : no_hands.frames) f.valid = 0x03;  // body and face only
  Clip nothing = clip;
  for (auto& f : nothing.frames) f.valid = 0;
  auto all = encode_clip(clip, v4_config());
  auto partial = encode_clip(no_hands, v4_config());
  auto none = encode_clip(nothing, v4_config());
  ASSERT_TRUE(all && partial && none);
  EXPECT_LT(kbps(*partial, clip), kbps(*all, clip) * 0.6);
  for (const auto& u : none->units) EXPECT_LE(u.size(), 2u);
  auto d = decode_stream(serialize_stream(*partial, 25));
  ASSERT_TRUE(d);
  for (const auto& f : d->frames) EXPECT_EQ(f.valid, 0x03);
}

// With the body flagged invalid, its bones are coded only for the tracked
// groups that hang below them: the legs and the arm of an untracked hand cost
// nothing however they move, while the chain to the tracked hand and face keeps
// those within the tolerance.
TEST(V4Codec, InvalidBonesAboveNoValidGroupCostNothing) {
  Clip calm = generate_motion({2, {25, 1}, 4});
  for (auto& f : calm.frames) f.valid = 0b1010;  // face and right hand only
  Clip wild = calm;
  std::uint32_t seed = 7;
  auto noise = [&] {
    seed = seed * 1664525u + 1013904223u;
    return static_cast<float>(seed >> 8) / 16777216.0f - 0.5f;
  };
  for (auto& f : wild.frames)
    for (std::size_t b : {6, 7, 8, 12, 13, 14, 15}) {  // left arm, legs
      Bone& bone = f.bones[b];
      const glm::mat3 m = glm::mat3(bone.x_axis, bone.y_axis, bone.z_axis) *
                          glm::mat3_cast(glm::angleAxis(
                              1.5f * noise(), glm::normalize(glm::vec3(noise(), noise(), noise()))));
      bone.x_axis = m[0];
      bone.y_axis = m[1];
      bone.z_axis = m[2];
    }
  const RoundTrip c = round_trip(calm, v4_config()), w = round_trip(wild, v4_config());
  const double kc = kbps(c.stream, calm), kw = kbps(w.stream, wild);
  EXPECT_NEAR(kw, kc, 0.02 * kc) << "the untracked bones' motion is not sent";
  Clip got = wild;
  got.frames = w.decoded.frames;
  const auto e = compare_clips(wild, got);
  EXPECT_LE(e.groups[3].tip_mm.max, 1.0);
  EXPECT_LE(e.groups[1].face_mm.max, 1.0);
  EXPECT_EQ(e.groups[0].orient_deg.samples, 0u);  // the body is not measured
  // Flagged valid, the same wild bones cost a lot more.
  Clip wild_valid = wild;
  for (auto& f : wild_valid.frames) f.valid = 0b1011;
  EXPECT_GT(kbps(round_trip(wild_valid, v4_config()).stream, wild_valid), 1.5 * kc);
}

// Where the bits go (eval's es_kbps_split): every bit of the units is counted
// once, and the group that moves is the one that costs.
TEST(V4Codec, BitAccountAddsUpAndFollowsTheMotion) {
  const Clip moving = generate_motion({2, {25, 1}, 4});
  Clip right_hand = moving;  // only the right hand moves
  for (auto& f : right_hand.frames)
    for (std::size_t b = 0; b < 57; ++b) f.bones[b] = moving.frames[0].bones[b];
  for (const Clip* clip : std::initializer_list<const Clip*>{&moving, &right_hand}) {
    EncoderConfig config = v4_config();
    config.key_interval = 50;  // one key frame: the still groups cost little after it
    auto s = encode_clip(*clip, config);
    ASSERT_TRUE(s);
    auto dec = create_decoder(s->header);
    ASSERT_TRUE(dec);
    BitAccount account;
    ASSERT_TRUE((*dec)->account_bits(&account));
    std::vector<Frame> out;
    std::size_t bytes = 0;
    for (const auto& u : s->units) {
      ASSERT_TRUE((*dec)->decode(u, out));
      bytes += u.size();
    }
    double sum = account.frame_bits;
    for (double g : account.group_bits) sum += g;
    EXPECT_NEAR(sum, 8.0 * static_cast<double>(bytes), 1e-6);
    EXPECT_EQ(account.units, s->units.size());
    EXPECT_GT(account.frame_bits, 0);
    if (clip == &right_hand) {
      for (std::size_t g = 0; g < 3; ++g) EXPECT_GT(account.group_bits[3], 4 * account.group_bits[g]) << g;
    }
  }
  EncoderConfig v1;
  auto s1 = encode_clip(moving, v1);
  ASSERT_TRUE(s1);
  auto d1 = create_decoder(s1->header);
  ASSERT_TRUE(d1);
  BitAccount none;
  EXPECT_FALSE((*d1)->account_bits(&none));
}

TEST(V4Codec, KeyIntervalIsConfigurable) {
  const Clip clip = generate_motion({2, {25, 1}, 2});
  EncoderConfig c = v4_config();
  c.key_interval = 10;
  auto s = encode_clip(clip, c);
  ASSERT_TRUE(s);
  EXPECT_EQ(header_interval_frames(s->header), 10u);
  auto d = decode_stream(serialize_stream(*s, 10));
  ASSERT_TRUE(d);
  EXPECT_EQ(d->headers, 5u);
}

TEST(V4Codec, RateTargetIsMetAndRecorded) {
  const Clip clip = generate_motion({4, {25, 1}, 6});
  EncoderConfig c = v4_config();
  c.target_kbps = 6.0f;
  auto resolved = resolve_rate_target(clip, c);
  ASSERT_TRUE(resolved);
  auto s = encode_clip(clip, c);
  ASSERT_TRUE(s);
  EXPECT_LE(kbps(*s, clip), 6.0);
  EXPECT_GT(kbps(*s, clip), 5.0) << "the search should use most of the budget";
  auto p = v4_parameters(s->header);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->target_kbps_x10, 60);
  EXPECT_NEAR(p->max_error_mm(), resolved->max_error_mm, 0.001);
}

TEST(V4Codec, InvalidConfigsAreRejected) {
  EncoderConfig c = v4_config(0.0f);
  EXPECT_FALSE(c.validate());
  c = v4_config();
  c.key_interval = 300;
  EXPECT_FALSE(c.validate());
  c = v4_config();
  c.target_kbps = -1;
  EXPECT_FALSE(c.validate());
}

}  // namespace
}  // namespace signts::codec
