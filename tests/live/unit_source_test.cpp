// SPDX-License-Identifier: MIT
// ReceiverUnitSource: the live Receiver as the mux engine's LiveUnitSource,
// over real sockets on 127.0.0.1 (every wait bounded).
#include "signts/live/unit_source.hpp"

#include <gtest/gtest.h>

#include "live_test_util.hpp"
#include "signts/codec/codec.hpp"
#include "signts/live/transmitter.hpp"

namespace signts::live {
namespace {
using namespace std::chrono_literals;
using test::clip_of;
using test::wait_for;

// A 4 s clip sent 20x faster than real time: polling the source yields every
// access unit of encode_clip, framed as stream units, in order, after a
// stream header, with arrival times that never go back.
TEST(ReceiverUnitSource, YieldsTheTransmittedUnitsInOrder) {
  const codec::Clip clip = clip_of(4, 11);
  Receiver rx;
  ReceiverSettings rs;
  rs.port = 0;
  rs.address = "127.0.0.1";
  ASSERT_TRUE(rx.set_settings(rs));
  ReceiverUnitSource source(rx);
  ASSERT_TRUE(rx.start());
  Transmitter tx;
  TransmitterSettings ts;
  ts.port = rx.local_port();
  ts.compressed = codec::EncoderConfig{};
  ts.compressed->codec = codec::CodecId::V2;
  ts.transition_frames = 0;
  ts.clock_rate = 20;
  ASSERT_TRUE(tx.set_settings(ts));
  std::atomic<int> sent{0};
  tx.on_animation_sent([&](std::size_t) { ++sent; });
  ASSERT_TRUE(tx.play_animation(clip));
  ASSERT_TRUE(tx.start());

  std::vector<ts::LiveUnit> got;
  ASSERT_TRUE(wait_for(
      [&] {
        while (auto u = source.poll()) got.push_back(std::move(*u));  // never blocks
        return sent == 1;
      },
      10s));
  tx.stop();
  const std::uint64_t datagrams = tx.stats().datagrams;
  ASSERT_TRUE(wait_for([&] { return rx.stats().datagrams >= datagrams; }, 2s));
  rx.stop();
  source.close();
  while (auto u = source.poll()) got.push_back(std::move(*u));
  EXPECT_TRUE(source.ended());
  EXPECT_EQ(source.dropped(), 0u);
  EXPECT_EQ(source.received(), got.size());

  codec::EncoderConfig config;
  config.codec = codec::CodecId::V2;
  auto enc = codec::encode_clip(clip, config);
  ASSERT_TRUE(enc);
  ASSERT_FALSE(got.empty());
  EXPECT_TRUE(got.front().is_header);
  EXPECT_TRUE(got.front().random_access);
  std::vector<std::vector<std::uint8_t>> aus;
  std::size_t headers = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    if (i > 0) {
      EXPECT_GE(got[i].arrival, got[i - 1].arrival);
    }
    auto units = codec::split_units(got[i].payload);
    ASSERT_TRUE(units) << units.error().message();
    ASSERT_EQ(units->size(), 1u);
    EXPECT_EQ((*units)[0].type == codec::UnitType::StreamHeader, got[i].is_header);
    if (got[i].is_header) {
      ++headers;
      continue;
    }
    aus.emplace_back((*units)[0].payload.begin(), (*units)[0].payload.end());
  }
  EXPECT_GE(headers, 4u);  // at least once a second of frames
  ASSERT_GE(aus.size(), enc->units.size());
  for (std::size_t k = 0; k < enc->units.size(); ++k) EXPECT_EQ(aus[k], enc->units[k]) << "access unit " << k;
}

// A muxer that stalls: the queue keeps its bound, drops the oldest, and the
// newest units survive.
TEST(ReceiverUnitSource, BoundedQueueDropsTheOldest) {
  Receiver rx;  // never started: units come through push()
  ReceiverUnitSource source(rx, 3);
  for (std::uint8_t i = 0; i < 5; ++i) {
    ReceivedUnit u;
    u.type = codec::UnitType::AccessUnit;
    u.payload = {i};
    source.push(u);
  }
  EXPECT_EQ(source.queued(), 3u);
  EXPECT_EQ(source.dropped(), 2u);
  EXPECT_EQ(source.received(), 5u);
  EXPECT_FALSE(source.ended());
  auto first = source.poll();
  ASSERT_TRUE(first);
  auto units = codec::split_units(first->payload);
  ASSERT_TRUE(units);
  ASSERT_EQ(units->size(), 1u);
  EXPECT_EQ((*units)[0].payload[0], 2);
  source.close();
  EXPECT_FALSE(source.ended());  // two still queued
  EXPECT_TRUE(source.poll());
  EXPECT_TRUE(source.poll());
  EXPECT_FALSE(source.poll());
  EXPECT_TRUE(source.ended());
}

}  // namespace
}  // namespace signts::live
