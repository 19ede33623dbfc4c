// SPDX-License-Identifier: MIT
// ts/io.hpp: udp:// URLs, and UdpOutput -> UdpSource in one process over real
// sockets on 127.0.0.1 (bounded: every read times out within 2 s).
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <vector>

#include "free_port.hpp"
#include "signts/ts/io.hpp"
#include "signts/ts/packet.hpp"

namespace signts::ts {
namespace {

TEST(UdpUrl, ListenForms) {
  for (const char* text : {"udp://@:1234", "udp://:1234", "udp://0.0.0.0:1234", "udp://@:1234/"}) {
    auto u = parse_udp_url(text);
    ASSERT_TRUE(u) << text << ": " << u.error().message();
    EXPECT_EQ(u->address, "0.0.0.0") << text;
    EXPECT_EQ(u->port, 1234) << text;
    EXPECT_FALSE(u->multicast());
  }
}

TEST(UdpUrl, GroupSourceInterfaceAndKeys) {
  auto u = parse_udp_url(
      "udp://"
      "@239.1.2.3:5000?sources=10.0.0.1&localaddr=127.0.0.1&ttl=4&pkt_size=1316&timeout=2.5&fifo_size=9");
  ASSERT_TRUE(u) << u.error().message();
  EXPECT_TRUE(u->multicast());
  EXPECT_EQ(u->address, "239.1.2.3");
  EXPECT_EQ(u->source, "10.0.0.1");
  EXPECT_EQ(u->localaddr, "127.0.0.1");
  EXPECT_EQ(u->ttl, 4);
  EXPECT_EQ(u->packets_per_datagram, 7u);
  EXPECT_EQ(u->timeout_s, 2.5);
  EXPECT_EQ(u->ignored, std::vector<std::string>{"fifo_size"});
  auto l = parse_udp_url("udp://localhost:9");
  ASSERT_TRUE(l);
  EXPECT_EQ(l->address, "127.0.0.1");
  EXPECT_FALSE(is_udp_url("rtp://1.2.3.4:5"));
}

TEST(UdpUrl, BadOnesNameTheProblem) {
  for (const char* text : {"udp://1.2.3.4", "udp://:0", "udp://:65536", "udp://:x", "udp://999.1.1.1:5",
                           "udp://:5?ttl=300", "udp://:5?pkt_size=200", "udp://:5?source=nope",
                           "udp://:5?sources=1.1.1.1,2.2.2.2", "udp://:5?timeout=-1", "file.ts"}) {
    auto u = parse_udp_url(text);
    ASSERT_FALSE(u) << text;
    EXPECT_EQ(u.error().code, core::ErrorCode::InvalidArgument);
    EXPECT_NE(u.error().message().find(text), std::string::npos) << u.error().message();
  }
}

std::vector<std::uint8_t> packets(std::size_t n, std::size_t record = 188, std::size_t prefix = 0) {
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i < n; ++i) {
    PacketFields f;
    f.pid = 0x100;
    f.cc = static_cast<std::uint8_t>(i & 0x0F);
    std::vector<std::uint8_t> payload(184, static_cast<std::uint8_t>(i));
    std::size_t taken = 0;
    const Packet p = build_packet(f, payload, taken);
    out.insert(out.end(), prefix, 0xEE);
    out.insert(out.end(), p.bytes.begin(), p.bytes.end());
    out.insert(out.end(), record - prefix - 188, 0xDD);
  }
  return out;
}

std::uint16_t free_port() { return signts::test::free_udp_port(); }

struct Loopback {
  std::unique_ptr<UdpSource> in;
  std::unique_ptr<UdpOutput> out;
  explicit Loopback(UdpOutputOptions o) {
    auto u = parse_udp_url("udp://127.0.0.1:" + std::to_string(free_port()));
    UdpInputOptions io;
    io.timeout_s = 1;
    auto s = UdpSource::open(*u, io);
    EXPECT_TRUE(s) << s.error().message();
    in = std::move(*s);
    auto dest = parse_udp_url("udp://127.0.0.1:" + std::to_string(in->local_port()));
    auto w = UdpOutput::open(*dest, o);
    EXPECT_TRUE(w) << w.error().message();
    out = std::move(*w);
  }
  std::vector<std::uint8_t> drain() {
    std::vector<std::uint8_t> got, buf(1 << 16);
    for (int i = 0; i < 100000; ++i) {
      auto n = in->read(buf);
      EXPECT_TRUE(n);
      if (!n || *n == 0) break;
      got.insert(got.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(*n));
    }
    return got;
  }
};

// 100 packets in writes of 1, 3 and 13: datagrams of 7, the rest at flush.
TEST(UdpIo, SevenPacketsPerDatagramAndTheRestAtFlush) {
  Loopback lb(UdpOutputOptions{});
  const auto ts = packets(100);
  std::size_t at = 0;
  for (std::size_t step : {1u, 3u, 13u}) {
    for (int k = 0; k < 3 && at < ts.size(); ++k) {
      const std::size_t n = std::min(step * 188, ts.size() - at);
      ASSERT_TRUE(lb.out->write(std::span<const std::uint8_t>(ts.data() + at, n)));
      at += n;
    }
  }
  ASSERT_TRUE(lb.out->write(std::span<const std::uint8_t>(ts.data() + at, ts.size() - at)));
  EXPECT_EQ(lb.out->stats().datagrams, 14u);  // 98 packets so far
  ASSERT_TRUE(lb.out->finish());
  EXPECT_EQ(lb.out->stats().datagrams, 15u);
  EXPECT_EQ(lb.out->stats().short_datagrams, 1u);
  EXPECT_EQ(lb.drain(), ts);
  const UdpInputStats& s = lb.in->stats();
  EXPECT_EQ(s.datagrams, 15u);
  EXPECT_EQ(s.max_datagram, 1316u);
  EXPECT_EQ(s.packets, 100u);
  EXPECT_EQ(s.cc_errors, 0u);
  EXPECT_TRUE(s.timed_out);
  EXPECT_NE(lb.in->end_reason().find("the TS source stopped"), std::string::npos);
  // A write that is not whole records is refused.
  EXPECT_FALSE(lb.out->write(std::span<const std::uint8_t>(ts.data(), 100)));
}

// 192-byte M2TS records go out as 188-byte packets.
TEST(UdpIo, M2tsRecordsLeaveAs188BytePackets) {
  UdpOutputOptions o;
  o.format = kFormat192;
  Loopback lb(o);
  ASSERT_TRUE(lb.out->write(packets(21, 192, 4)));
  ASSERT_TRUE(lb.out->finish());
  EXPECT_EQ(lb.drain(), packets(21));
}

// A datagram missing on the way: the input counts the continuity error and goes on.
TEST(UdpIo, LossIsCountedNotFatal) {
  Loopback lb(UdpOutputOptions{});
  const auto ts = packets(70);
  for (std::size_t d = 0; d < 10; ++d) {
    if (d == 4) continue;
    ASSERT_TRUE(lb.out->write(std::span<const std::uint8_t>(ts.data() + d * 1316, 1316)));
  }
  const auto got = lb.drain();
  EXPECT_EQ(got.size(), 63u * 188);
  EXPECT_EQ(lb.in->stats().cc_errors, 1u);
}

// A stop predicate ends a silent input at once (SIGINT in the tools).
TEST(UdpIo, StopEndsASilentInput) {
  auto u = parse_udp_url("udp://127.0.0.1:" + std::to_string(free_port()));
  UdpInputOptions o;
  o.timeout_s = 0;  // for ever, but for the stop
  int polls = 0;
  o.stop = [&] { return ++polls > 3; };
  o.poll_interval = std::chrono::milliseconds(10);
  auto s = UdpSource::open(*u, o);
  ASSERT_TRUE(s) << s.error().message();
  std::vector<std::uint8_t> buf(4096);
  auto n = (*s)->read(buf);
  ASSERT_TRUE(n);
  EXPECT_EQ(*n, 0u);
  EXPECT_TRUE((*s)->stats().stopped);
}

}  // namespace
}  // namespace signts::ts
