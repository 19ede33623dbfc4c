// SPDX-License-Identifier: MIT
// Transmitter -> Receiver over real sockets on 127.0.0.1, no loss.
#include <gtest/gtest.h>

#include <algorithm>
#include <mutex>

#include "live_test_util.hpp"
#include "signts/codec/codec.hpp"
#include "signts/live/datagram.hpp"
#include "signts/live/receiver.hpp"
#include "signts/live/transmitter.hpp"

namespace signts::live {
namespace {
using namespace std::chrono_literals;
using test::clip_of;
using test::wait_for;

struct Collected {
  std::mutex mu;
  std::vector<DecodedPose> poses;
  std::vector<ReceivedUnit> units;
  std::vector<StreamStarted> starts;
  void attach(Receiver& rx) {
    rx.on_frame([this](const DecodedPose& p) {
      std::lock_guard l(mu);
      poses.push_back(p);
    });
    rx.on_unit([this](const ReceivedUnit& u) {
      std::lock_guard l(mu);
      units.push_back(u);
    });
    rx.on_stream_started([this](const StreamStarted& s) {
      std::lock_guard l(mu);
      starts.push_back(s);
    });
  }
  std::size_t frames() {
    std::lock_guard l(mu);
    return poses.size();
  }
};

TransmitterSettings fast_settings(std::uint16_t port, codec::CodecId id, double clock_rate) {
  TransmitterSettings s;
  s.port = port;
  s.compressed = codec::EncoderConfig{};
  s.compressed->codec = id;
  s.transition_frames = 0;
  s.clock_rate = clock_rate;
  return s;
}

std::unique_ptr<Receiver> start_receiver(Collected& c, std::uint16_t port = 0) {
  auto rx = std::make_unique<Receiver>();
  ReceiverSettings rs;
  rs.port = port;
  rs.address = "127.0.0.1";
  EXPECT_TRUE(rx->set_settings(rs));
  c.attach(*rx);
  auto r = rx->start();
  EXPECT_TRUE(r) << r.error().message();
  return rx;
}

// A 10 s clip sent (20 times faster than real time) and received equals
// encode + decode of the same clip frame by frame; every datagram <= 512 bytes.
void round_trip(codec::CodecId id) {
  const codec::Clip clip = clip_of(10, 7);
  Collected c;
  auto rx = start_receiver(c);
  Transmitter tx;
  ASSERT_TRUE(tx.set_settings(fast_settings(rx->local_port(), id, 20)));
  std::atomic<int> sent{0};
  tx.on_animation_sent([&](std::size_t remaining) {
    EXPECT_EQ(remaining, 0u);
    ++sent;
  });
  ASSERT_TRUE(tx.play_animation(clip));
  auto r = tx.start();
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_TRUE(tx.streaming());
  ASSERT_TRUE(wait_for([&] { return sent == 1; }, 5s));
  ASSERT_TRUE(wait_for([&] { return tx.stats().frames >= clip.frames.size() + 10; }, 2s));
  tx.stop();
  EXPECT_FALSE(tx.streaming());
  const auto ts = tx.stats();
  ASSERT_TRUE(wait_for([&] { return rx->stats().datagrams >= ts.datagrams; }, 2s));
  rx->stop();

  codec::EncoderConfig config;
  config.codec = id;
  auto enc = codec::encode_clip(clip, config);
  ASSERT_TRUE(enc);
  auto ref = codec::decode_stream(codec::serialize_stream(*enc, 25));
  ASSERT_TRUE(ref);
  ASSERT_GE(c.poses.size(), clip.frames.size());
  for (std::size_t k = 0; k < clip.frames.size(); ++k) {
    ASSERT_EQ(c.poses[k].frame_number, static_cast<std::int64_t>(k));
    ASSERT_EQ(c.poses[k].frame.bones, ref->frames[k].bones) << "frame " << k;
    ASSERT_EQ(c.poses[k].frame.valid, ref->frames[k].valid) << "frame " << k;
    ASSERT_EQ(c.poses[k].frame.pts_90k, static_cast<std::int64_t>(k) * 3600);
  }
  const auto rs = rx->stats();
  EXPECT_EQ(rs.datagrams, ts.datagrams);
  EXPECT_EQ(rs.datagrams_lost, 0u);
  EXPECT_EQ(rs.frames_lost, 0u);
  EXPECT_EQ(rs.bad + rs.oversize + rs.duplicates + rs.incomplete_units, 0u);
  EXPECT_EQ(rs.frames, ts.frames);
  EXPECT_LE(rs.max_datagram, kMaxDatagram);
  EXPECT_LE(ts.max_datagram, kMaxDatagram);
  EXPECT_EQ(ts.clip_frames, clip.frames.size());
  // The header went out at least once per second of frames.
  EXPECT_GE(ts.headers, (ts.frames + 24) / 25);
  EXPECT_EQ(rs.headers, ts.headers);
  // Timed units for a muxer: access units in order, with their PTS.
  std::int64_t next = 0;
  for (const auto& u : c.units) {
    if (u.type != codec::UnitType::AccessUnit) continue;
    EXPECT_EQ(u.frame_number, next);
    EXPECT_EQ(u.pts_90k, next * 3600);
    next += static_cast<std::int64_t>(u.frames);
  }
  EXPECT_EQ(next, static_cast<std::int64_t>(ts.frames));
}

TEST(LiveLoopback, RoundTripV1EqualsEncodeDecode) { round_trip(codec::CodecId::V1); }
TEST(LiveLoopback, RoundTripV2EqualsEncodeDecode) { round_trip(codec::CodecId::V2); }
TEST(LiveLoopback, RoundTripV3EqualsEncodeDecode) { round_trip(codec::CodecId::V3); }

// Real time: frames leave on their deadlines (t0 + n/25), the rest pose follows the clip.
TEST(LiveLoopback, RealTimePacingFollowsTheMonotonicSchedule) {
  Collected c;
  auto rx = start_receiver(c);
  Transmitter tx;
  ASSERT_TRUE(tx.set_settings(fast_settings(rx->local_port(), codec::CodecId::V1, 1.0)));
  ASSERT_TRUE(tx.play_animation(clip_of(0.4, 3)));
  ASSERT_TRUE(tx.start());
  ASSERT_TRUE(wait_for([&] { return c.frames() >= 25; }, 3s));
  tx.stop();
  rx->stop();
  std::lock_guard l(c.mu);
  std::vector<double> late_ms;
  for (std::size_t k = 0; k < 25; ++k) {
    late_ms.push_back(
        std::chrono::duration<double, std::milli>(c.poses[k].arrival - tx.deadline(c.poses[k].frame_number))
            .count());
    EXPECT_GE(late_ms.back(), 0.0) << "frame " << k << " arrived before its deadline";
  }
  // Deadlines are t0 + n/25 exactly; arrivals follow them (the median is robust to
  // the odd scheduling hiccup of a loaded machine).
  EXPECT_EQ(tx.deadline(25) - tx.deadline(0), std::chrono::milliseconds(1000));
  std::sort(late_ms.begin(), late_ms.end());
  EXPECT_LT(late_ms[12], 5.0);
  EXPECT_LT(late_ms[20], 40.0);
  // After the 10-frame clip the avatar holds the (decoded) rest pose, not the clip's last frame.
  EXPECT_EQ(c.poses[24].frame.bones, c.poses[15].frame.bones);
  EXPECT_NE(c.poses[24].frame.bones, c.poses[9].frame.bones);
}

// A receiver that joins late decodes within 1 s (the header repeats every second).
void late_join(codec::CodecId id, double allowed_s) {
  const std::uint16_t port = test::free_port();
  Transmitter tx;
  auto s = fast_settings(port, id, 1.0);
  ASSERT_TRUE(tx.set_settings(s));
  ASSERT_TRUE(tx.play_animation(clip_of(4, 9)));
  ASSERT_TRUE(tx.start());
  std::this_thread::sleep_for(300ms);
  Collected c;
  auto rx = start_receiver(c, port);
  const auto joined = Clock::now();
  ASSERT_TRUE(wait_for([&] { return c.frames() > 0; }, 2s));
  const double waited = std::chrono::duration<double>(Clock::now() - joined).count();
  tx.stop();
  rx->stop();
  EXPECT_LE(waited, allowed_s);
  EXPECT_GT(rx->stats().skipped_units + rx->stats().incomplete_units, 0u);  // it did join mid-stream
}

// The schedule guarantees 1 s; 0.25 s is left for thread scheduling on a loaded machine.
TEST(LiveLoopback, LateJoinerDecodesWithinOneSecondV1) { late_join(codec::CodecId::V1, 1.25); }
TEST(LiveLoopback, LateJoinerDecodesWithinOneSecondPlusAGroupV3) {
  late_join(codec::CodecId::V3, 1.1 + 8 / 25.0);
}

// A restart is a new session: the receiver says so and starts over.
TEST(LiveLoopback, TransmitterRestartIsANewSession) {
  Collected c;
  auto rx = start_receiver(c);
  Transmitter tx;
  ASSERT_TRUE(tx.set_settings(fast_settings(rx->local_port(), codec::CodecId::V1, 20)));
  for (int round = 0; round < 2; ++round) {
    ASSERT_TRUE(tx.start());
    ASSERT_TRUE(wait_for([&] { return c.frames() >= 30u * (round + 1); }, 3s));
    tx.stop();
    ASSERT_TRUE(wait_for([&] { return rx->stats().datagrams >= 1; }, 1s));
  }
  rx->stop();
  EXPECT_EQ(rx->stats().sessions, 2u);
  std::lock_guard l(c.mu);
  ASSERT_EQ(c.starts.size(), 2u);
  EXPECT_TRUE(c.starts[0].new_session && c.starts[1].new_session);
  EXPECT_NE(c.starts[0].session_id, c.starts[1].session_id);
  EXPECT_EQ(rx->stats().datagrams_lost, 0u);
}

// Hostile datagrams are counted and dropped; the stream after them decodes.
TEST(LiveLoopback, MalformedDatagramsAreCountedNotFatal) {
  Collected c;
  auto rx = start_receiver(c);
  test::RawSocket raw;
  std::vector<std::vector<std::uint8_t>> junk = {
      {},
      {0xB5},
      {0x00, 1, 2, 3, 4, 5, 6, 7},
      {0xB5, 0x10, 0, 0, 0, 0, 0, 0xFF, 0, 0},        // unknown unit type
      {0xB5, 0x10, 0, 0, 1, 0, 0, 2, 0xFF, 0xFF, 0},  // unit longer than the datagram
      {0xB5, 0x18, 0, 0, 2, 0, 0, 9, 3, 1},           // fragment index past its count
  };
  for (const auto& j : junk) raw.send_to(rx->local_port(), j);
  raw.send_to(rx->local_port(), std::vector<std::uint8_t>(900, 0xB5));  // oversize
  ASSERT_TRUE(wait_for([&] { return rx->stats().datagrams == junk.size() + 1; }, 2s));
  // Stop the junk "session" so the real transmitter's session starts cleanly.
  Transmitter tx;
  ASSERT_TRUE(tx.set_settings(fast_settings(rx->local_port(), codec::CodecId::V1, 20)));
  ASSERT_TRUE(tx.start());
  ASSERT_TRUE(wait_for([&] { return c.frames() >= 20; }, 3s));
  tx.stop();
  rx->stop();
  const auto s = rx->stats();
  EXPECT_EQ(s.bad, junk.size());
  EXPECT_EQ(s.oversize, 1u);
  EXPECT_FALSE(s.first_problem.empty());
  EXPECT_NE(s.first_problem.find("datagram 0 from 127.0.0.1"), std::string::npos) << s.first_problem;
}

TEST(LiveLoopback, ForeignSendersAreIgnored) {
  Collected c;
  auto rx = std::make_unique<Receiver>();
  ReceiverSettings rs;
  rs.port = 0;
  rs.address = "127.0.0.2";  // only this server; ours is 127.0.0.1
  ASSERT_TRUE(rx->set_settings(rs));
  c.attach(*rx);
  ASSERT_TRUE(rx->start());
  Transmitter tx;
  ASSERT_TRUE(tx.set_settings(fast_settings(rx->local_port(), codec::CodecId::V1, 20)));
  ASSERT_TRUE(tx.start());
  ASSERT_TRUE(wait_for([&] { return rx->stats().foreign >= 20; }, 3s));
  tx.stop();
  rx->stop();
  EXPECT_EQ(c.frames(), 0u);
  EXPECT_EQ(rx->stats().foreign, rx->stats().datagrams);
}

// A second receiver on the same unicast port is refused (as a plain socket
// is) instead of sharing the port and taking the first one's datagrams.
TEST(LiveLoopback, ASecondReceiverOnAUnicastPortIsRefused) {
  Collected c1, c2;
  auto first = start_receiver(c1);
  Receiver second;
  ReceiverSettings rs;
  rs.port = first->local_port();
  rs.bind_address = "127.0.0.1";
  ASSERT_TRUE(second.set_settings(rs));
  auto r = second.start();
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, core::ErrorCode::Io);
  EXPECT_NE(r.error().message().find("already in use"), std::string::npos) << r.error().message();
  first->stop();
}

// Two transmitters to one port: the receiver keeps to the first (address and
// port) and counts the other's datagrams as foreign, naming it; one session.
TEST(LiveLoopback, ASecondSenderIsIgnoredAndNamed) {
  Collected c;
  auto rx = start_receiver(c);
  Transmitter first, second;
  ASSERT_TRUE(first.set_settings(fast_settings(rx->local_port(), codec::CodecId::V1, 20)));
  ASSERT_TRUE(second.set_settings(fast_settings(rx->local_port(), codec::CodecId::V1, 20)));
  ASSERT_TRUE(first.start());
  ASSERT_TRUE(wait_for([&] { return c.frames() >= 10; }, 3s));
  auto started = second.start();
  ASSERT_TRUE(started) << started.error().message();
  ASSERT_TRUE(wait_for([&] { return rx->stats().foreign >= 50 && c.frames() >= 200; }, 5s));
  second.stop();
  first.stop();
  rx->stop();
  const auto s = rx->stats();
  EXPECT_EQ(s.sessions, 1u);
  EXPECT_EQ(s.stream_starts, 1u);
  EXPECT_EQ(s.frames_lost, 0u);
  EXPECT_EQ(s.skipped_units, 0u);
  ASSERT_EQ(s.other_senders.size(), 1u);
  EXPECT_EQ(s.other_senders[0].datagrams, s.foreign);
  EXPECT_EQ(s.other_senders[0].endpoint.rfind("127.0.0.1:", 0), 0u) << s.other_senders[0].endpoint;
  std::lock_guard l(c.mu);
  for (std::size_t k = 1; k < c.poses.size(); ++k)
    ASSERT_EQ(c.poses[k].frame_number, c.poses[k - 1].frame_number + 1) << k;
}

// Multicast with TTL 1 over the local host (IP_MULTICAST_LOOP). Skips where the
// machine has no multicast route (the join or the first send fails).
TEST(LiveLoopback, MulticastGroupReachesAJoinedReceiver) {
  Collected c;
  Receiver rx;
  ReceiverSettings rs;
  rs.port = 0;
  rs.group = "239.255.42.99";
  ASSERT_TRUE(rx.set_settings(rs));
  c.attach(rx);
  if (auto r = rx.start(); !r) GTEST_SKIP() << "cannot join a multicast group here: " << r.error().message();
  Transmitter tx;
  auto ts = fast_settings(rx.local_port(), codec::CodecId::V1, 20);
  ts.broadcast = BroadcastMode::Multicast;
  ts.address = rs.group;
  ts.ttl = 1;
  ASSERT_TRUE(tx.set_settings(ts));
  ASSERT_TRUE(tx.start());
  const bool got = wait_for([&] { return c.frames() >= 20 || tx.stats().send_errors > 0; }, 3s);
  tx.stop();
  rx.stop();
  if (tx.stats().send_errors > 0 && c.frames() == 0)
    GTEST_SKIP() << "no multicast route here: " << tx.stats().first_problem;
  EXPECT_TRUE(got);
  EXPECT_GE(c.frames(), 20u);
}

TEST(LiveTransmitter, SettingsAreValidated) {
  Transmitter tx;
  TransmitterSettings s;
  s.compressed.reset();
  EXPECT_EQ(tx.set_settings(s).error().code, core::ErrorCode::Unsupported);
  s = {};
  s.address = "300.1.1.1";
  EXPECT_FALSE(tx.set_settings(s));
  s = {};
  s.broadcast = BroadcastMode::Multicast;
  s.address = "10.0.0.1";
  EXPECT_EQ(tx.set_settings(s).error().code, core::ErrorCode::InvalidConfig);
  s = {};
  s.avatar = "someone-else";
  EXPECT_EQ(tx.set_settings(s).error().code, core::ErrorCode::Unsupported);
  s = {};
  s.compressed->codec = codec::CodecId::V2;
  ASSERT_TRUE(tx.set_settings(s));
  EXPECT_EQ(tx.start().error().code, core::ErrorCode::InvalidConfig);  // v2 needs tables or a clip
  EXPECT_FALSE(tx.play_animation(clip_of(1, 1), 0.0));
  EXPECT_FALSE(tx.play_animation("/nonexistent/clip.baf"));
}

}  // namespace
}  // namespace signts::live
