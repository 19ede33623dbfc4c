// SPDX-License-Identifier: MIT
// Loss resilience (issue 12 §6): Transmitter -> loss-injecting relay -> Receiver,
// all on 127.0.0.1. The relay, written here, drops (random, fixed seed, and
// 200 ms bursts), reorders and duplicates datagrams, and keeps its own record
// of what it forwarded; the receiver's counts must match that record exactly.
#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <mutex>
#include <set>
#include <utility>

#include "live_test_util.hpp"
#include "signts/codec/codec.hpp"
#include "signts/live/receiver.hpp"
#include "signts/live/transmitter.hpp"

namespace signts::live {
namespace {
using namespace std::chrono_literals;
using test::wait_for;

struct Policy {
  double loss = 0;
  std::vector<std::int64_t> bursts;  ///< first frames of 5-frame (200 ms at 25 Hz) bursts
  double reorder = 0;                ///< hold a datagram back behind the next one
  double duplicate = 0;
  std::int64_t from_frame = 50, to_frame = 400;  ///< damage only inside this range
  std::uint32_t seed = 12345;
  /// Before the first datagram of the access unit of these frames, a forged
  /// copy: sequence number 30000 ahead / frame number 20000 ahead (and
  /// sequence 1000 ahead, past the clip's last datagram).
  std::vector<std::int64_t> forge_sequence_at, forge_frame_at;
  std::int64_t corrupt_header_at = -1;  ///< a byte of the header datagram of this frame flipped
};

/// What the relay saw of one unit.
struct UnitSeen {
  bool access_unit = false;
  std::int64_t frame = 0;
  std::int64_t frames = 0;
  int parts = 1;
  int forwarded = 0;  ///< distinct parts forwarded
};

class Relay {
 public:
  Relay(std::uint16_t to_port, Policy p, codec::CodecId codec)
      : to_(to_port), p_(std::move(p)), v3_(codec == codec::CodecId::V3), rng_(p_.seed) {
    thread_ = std::thread([this] { run(); });
  }
  ~Relay() { finish(); }
  std::uint16_t port() const { return in_.port(); }
  void finish() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  // Results, valid after finish().
  std::map<std::int64_t, int> copies;      ///< sequence -> copies forwarded (0: dropped)
  std::map<std::int64_t, UnitSeen> units;  ///< by sequence of the unit's first datagram
  std::uint64_t reorders = 0;

 private:
  double uniform() {  // xorshift32: the same numbers on every platform
    rng_ ^= rng_ << 13;
    rng_ ^= rng_ >> 17;
    rng_ ^= rng_ << 5;
    return static_cast<double>(rng_) / 4294967296.0;
  }
  void forward(const std::vector<std::uint8_t>& d) {
    const std::int64_t seq = (d[3] << 8) | d[4];
    if (copies[seq]++ == 0) {
      const bool frag = (d[1] & 0x08) != 0;
      ++units[seq - (frag ? d[7] : 0)].forwarded;
    }
    out_.send_to(to_, d);
  }
  void take(const std::vector<std::uint8_t>& d) {
    const std::int64_t seq = (d[3] << 8) | d[4];
    const std::int64_t frame = (d[5] << 8) | d[6];
    const bool frag = (d[1] & 0x08) != 0;
    const int index = frag ? d[7] : 0;
    UnitSeen& u = units[seq - index];
    if (index == 0) {
      const std::size_t at = frag ? 9 : 7;  // unit_type
      u.access_unit = d[at] == 2;
      u.frame = frame;
      u.frames = u.access_unit ? (v3_ ? d[at + 3] : 1) : 0;
      u.parts = frag ? d[8] : 1;
    }
    copies.emplace(seq, 0);
    if (index == 0 && u.access_unit) {
      const auto forged = [&](int seq_ahead, int frame_ahead) {
        std::vector<std::uint8_t> f = d;
        const auto s2 = static_cast<std::uint16_t>(seq + seq_ahead),
                   f2 = static_cast<std::uint16_t>(frame + frame_ahead);
        f[3] = static_cast<std::uint8_t>(s2 >> 8), f[4] = static_cast<std::uint8_t>(s2);
        f[5] = static_cast<std::uint8_t>(f2 >> 8), f[6] = static_cast<std::uint8_t>(f2);
        out_.send_to(to_, f);
      };
      for (auto at : p_.forge_sequence_at)
        if (frame == at) forged(30000, 0);
      for (auto at : p_.forge_frame_at)
        if (frame == at) forged(1000, 20000);
    }
    if (!u.access_unit && frame == p_.corrupt_header_at && index == 0) {
      std::vector<std::uint8_t> bad = d;
      bad.back() ^= 0x5A;
      forward(bad);
      return;
    }
    const bool damage = frame >= p_.from_frame && frame < p_.to_frame;
    bool drop = damage && uniform() < p_.loss;
    for (auto b : p_.bursts) drop = drop || (frame >= b && frame < b + 5);
    if (drop) return;
    if (damage && !held_ && uniform() < p_.reorder) {
      held_ = d;
      ++reorders;
      return;
    }
    forward(d);
    if (damage && uniform() < p_.duplicate) forward(d);
    if (held_) {
      forward(*held_);
      held_.reset();
    }
  }
  void run() {
    const auto end = std::chrono::steady_clock::now() + 20s;
    for (int n = 0; n < 200000 && !stop_ && std::chrono::steady_clock::now() < end;) {
      auto d = in_.receive(10ms);
      if (!d) continue;
      ++n;
      if (d->size() >= 9) take(*d);
    }
    if (held_) forward(*held_);
  }
  test::RawSocket in_, out_;
  std::uint16_t to_;
  Policy p_;
  bool v3_;
  std::uint32_t rng_;
  std::optional<std::vector<std::uint8_t>> held_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// Sends `clip` to `port`, 20 times faster than real time, and waits until
// the transmitter is through it; `sent` is its count then.
void send_clip(const codec::Clip& clip, const codec::EncoderConfig& config, std::uint16_t port,
               TransmitterStats& sent) {
  Transmitter tx;
  TransmitterSettings ts;
  ts.port = port;
  ts.compressed = config;
  ts.transition_frames = 0;
  ts.clock_rate = 20;
  ASSERT_TRUE(tx.set_settings(ts));
  ASSERT_TRUE(tx.play_animation(clip));
  ASSERT_TRUE(tx.start());
  ASSERT_TRUE(wait_for([&] { return tx.stats().clip_frames == clip.frames.size(); }, 5s));
  tx.stop();
  sent = tx.stats();
}

void run_lossy(codec::CodecId id, const Policy& policy) {
  const codec::Clip clip = test::clip_of(20, 11);  // 500 frames
  codec::EncoderConfig config;
  config.codec = id;
  auto ref = codec::decode_stream(codec::serialize_stream(*codec::encode_clip(clip, config), 25));
  ASSERT_TRUE(ref);

  Receiver rx;
  ReceiverSettings rs;
  rs.port = 0;
  ASSERT_TRUE(rx.set_settings(rs));
  std::mutex mu;
  std::map<std::int64_t, codec::Frame> decoded;
  std::int64_t loss_event_frames = 0;
  rx.on_frame([&](const DecodedPose& p) {
    std::lock_guard l(mu);
    EXPECT_TRUE(decoded.emplace(p.frame_number, p.frame).second) << "frame " << p.frame_number << " twice";
  });
  rx.on_loss([&](const LossEvent& e) {
    std::lock_guard l(mu);
    EXPECT_GT(e.frames, 0);
    loss_event_frames += e.frames;
  });
  ASSERT_TRUE(rx.start());
  Relay relay(rx.local_port(), policy, id);

  TransmitterStats sent;
  ASSERT_NO_FATAL_FAILURE(send_clip(clip, config, relay.port(), sent));
  // Let the last datagrams through, then stop the relay and the receiver.
  wait_for([&] { return rx.stats().datagrams + 1 >= sent.datagrams; }, 500ms);
  std::this_thread::sleep_for(50ms);
  relay.finish();
  std::this_thread::sleep_for(20ms);
  rx.stop();
  EXPECT_TRUE(rx.latest().has_value());

  // Datagrams: what the relay never forwarded, between the first and last it did.
  std::uint64_t lost = 0, dups = 0;
  std::int64_t first = -1, last = -1;
  for (auto [seq, n] : relay.copies)
    if (n > 0) {
      if (first < 0) first = seq;
      last = seq;
      dups += static_cast<std::uint64_t>(n - 1);
    }
  for (auto [seq, n] : relay.copies)
    if (n == 0 && seq > first && seq < last) ++lost;
  ASSERT_EQ(relay.copies.size(), sent.datagrams);
  const ReceiverStats s = rx.stats();
  EXPECT_EQ(s.datagrams_lost, lost);
  EXPECT_EQ(s.duplicates, dups);
  EXPECT_EQ(s.bad + s.damaged_units + s.late_datagrams, 0u);
  if (policy.loss > 0 || !policy.bursts.empty()) {
    EXPECT_GT(lost, 0u);
  }

  // Frames: lost = frames of access units that lost a part; the rest decode
  // (or came too late, behind a later unit); nothing decodes twice or wrong.
  std::int64_t incomplete_frames = 0, complete_frames = 0;
  std::set<std::int64_t> complete;
  for (const auto& [base, u] : relay.units) {
    if (!u.access_unit) continue;
    if (u.forwarded < u.parts) {
      incomplete_frames += u.frames;
      continue;
    }
    complete_frames += u.frames;
    for (std::int64_t k = 0; k < u.frames; ++k) complete.insert(u.frame + k);
  }
  EXPECT_EQ(static_cast<std::int64_t>(s.frames_lost), incomplete_frames);
  EXPECT_EQ(static_cast<std::int64_t>(s.frames + s.late_frames), complete_frames);
  EXPECT_LE(s.late_frames, relay.reorders * (id == codec::CodecId::V3 ? 8 : 1));
  EXPECT_EQ(loss_event_frames, static_cast<std::int64_t>(s.frames_lost + s.late_frames));
  std::lock_guard l(mu);
  EXPECT_EQ(decoded.size(), s.frames);
  std::uint64_t held = 0;  // v4 §7: units after a lost one repeat the last pose until a key frame
  const codec::Frame* previous = nullptr;
  for (const auto& [n, f] : decoded) {
    ASSERT_TRUE(complete.count(n)) << "frame " << n << " decoded from an incomplete unit";
    const codec::Frame* before = std::exchange(previous, &f);
    if (n < static_cast<std::int64_t>(ref->frames.size())) {
      if (id == codec::CodecId::V4 && f.bones != ref->frames[static_cast<std::size_t>(n)].bones) {
        ASSERT_TRUE(before && before->bones == f.bones) << "frame " << n << " is wrong, not held";
        ++held;
        continue;
      }
      ASSERT_EQ(f.bones, ref->frames[static_cast<std::size_t>(n)].bones) << n;
    }
  }
  EXPECT_EQ(s.held_frames, held);
  if (id == codec::CodecId::V4 && s.frames_lost > 0) {
    EXPECT_GT(held, 0u);
  }
  // Decoding resumed right after every burst, at the next complete unit.
  for (auto b : policy.bursts) {
    auto next = complete.lower_bound(b + 5);
    ASSERT_NE(next, complete.end());
    EXPECT_TRUE(decoded.count(*next) || s.late_frames > 0) << "no decoding right after the burst at " << b;
  }
}

// One forged datagram far ahead, in sequence or in frame number (a bit error
// or a spoofed source): the first moved the sequence window there, so every
// later datagram was "late" (18 of 136 frames written); the second made the
// receiver expect frame 20 000 (a 20 000-frame BAF, every later unit "late").
// Both are now held until a second datagram follows them, and dropped. A
// header that fails its CRC is not passed on.
TEST(LiveLoss, AForgedNumberFarAheadDoesNotEndTheSession) {
  const codec::Clip clip = test::clip_of(20, 11);  // 500 frames
  codec::EncoderConfig config;
  config.codec = codec::CodecId::V1;
  Receiver rx;
  ReceiverSettings rs;
  rs.port = 0;
  ASSERT_TRUE(rx.set_settings(rs));
  std::atomic<std::int64_t> highest{-1};
  std::atomic<std::uint64_t> headers_out{0};
  rx.on_frame([&](const DecodedPose& p) { highest = std::max<std::int64_t>(highest, p.frame_number); });
  rx.on_unit([&](const ReceivedUnit& u) {
    if (u.type == codec::UnitType::StreamHeader) ++headers_out;
  });
  ASSERT_TRUE(rx.start());
  Policy forge;
  forge.forge_sequence_at = {100};
  forge.forge_frame_at = {200};
  // And a header under a bit error: `receive --es` and the live mux wrote it
  // on (decode of the .sgn then failed on its CRC).
  forge.corrupt_header_at = 250;
  Relay relay(rx.local_port(), forge, config.codec);
  TransmitterStats sent;
  ASSERT_NO_FATAL_FAILURE(send_clip(clip, config, relay.port(), sent));
  wait_for([&] { return rx.stats().datagrams >= sent.datagrams + 2; }, 500ms);
  std::this_thread::sleep_for(50ms);
  relay.finish();
  std::this_thread::sleep_for(20ms);
  rx.stop();
  const ReceiverStats s = rx.stats();
  EXPECT_EQ(s.bad, 2u) << s.first_problem;
  EXPECT_EQ(s.late_datagrams, 0u);
  EXPECT_EQ(s.late_frames, 0u);
  EXPECT_EQ(s.frames_lost, 0u);
  // Every frame sent, the clip's and the rest frames a loaded machine lets the
  // transmitter send before send_clip() stops it (1 or 2 in 25 runs under
  // load: the test compared with the clip's 500 and failed).
  EXPECT_GE(sent.frames, clip.frames.size());
  EXPECT_EQ(s.frames, sent.frames);
  EXPECT_EQ(highest.load(), static_cast<std::int64_t>(sent.frames) - 1);
  EXPECT_EQ(s.damaged_units, 1u) << "the header of frame 250";
  EXPECT_EQ(s.headers + 1, sent.headers);
  EXPECT_EQ(headers_out.load(), s.headers) << "only headers that parse are passed on";
}

const Policy kRandom1{0.01, {}, 0.02, 0.02, 50, 400, 99};
const Policy kRandom5{0.05, {}, 0, 0};
const Policy kBursts{0, {100, 200, 301}, 0.05, 0.05};

TEST(LiveLoss, V1Random1PercentReorderDuplicates) { run_lossy(codec::CodecId::V1, kRandom1); }
TEST(LiveLoss, V1Random5Percent) { run_lossy(codec::CodecId::V1, kRandom5); }
TEST(LiveLoss, V1Bursts200ms) { run_lossy(codec::CodecId::V1, kBursts); }
TEST(LiveLoss, V2Random1PercentReorderDuplicates) { run_lossy(codec::CodecId::V2, kRandom1); }
TEST(LiveLoss, V2Random5Percent) { run_lossy(codec::CodecId::V2, kRandom5); }
TEST(LiveLoss, V2Bursts200ms) { run_lossy(codec::CodecId::V2, kBursts); }
TEST(LiveLoss, V3Random1PercentReorderDuplicates) { run_lossy(codec::CodecId::V3, kRandom1); }
TEST(LiveLoss, V3Random5Percent) { run_lossy(codec::CodecId::V3, kRandom5); }
TEST(LiveLoss, V3Bursts200ms) { run_lossy(codec::CodecId::V3, kBursts); }
TEST(LiveLoss, V4Random5PercentCountsTheFramesHeldUntilAKeyFrame) { run_lossy(codec::CodecId::V4, kRandom5); }

}  // namespace
}  // namespace signts::live
