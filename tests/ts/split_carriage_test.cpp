// SPDX-License-Identifier: MIT
// Split payloads (docs/format/ts-carriage.md §1.2): the packer keeps the unit
// stream and its times and fills whole TS packets within the delay; the
// demuxer gives back whole units, also after a lost packet and when it joins
// in the middle of a unit.
#include <gtest/gtest.h>

#include "mux_check.hpp"
#include "signts/ts/carriage.hpp"
#include "ts_edit.hpp"

using namespace signts::ts;
using namespace signts::ts::test;

namespace {
const std::vector<std::uint8_t> kHeader = {1, 0, 4, 'S', 'G', 'N', 'T'};

// Framed access units (type 2, length, payload) of irregular sizes, frame i at i / 25 s.
std::vector<std::vector<std::uint8_t>> framed_aus(std::size_t n) {
  std::vector<std::vector<std::uint8_t>> v;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t len = 12 + (i * 53) % 170 + (i % 25 == 0 ? 150 : 0);  // key frames larger
    std::vector<std::uint8_t> u{2, static_cast<std::uint8_t>(len >> 8), static_cast<std::uint8_t>(len)};
    for (std::size_t k = 0; k < len; ++k) u.push_back(static_cast<std::uint8_t>(i * 7 + k));
    v.push_back(std::move(u));
  }
  return v;
}

std::vector<std::size_t> frames(std::size_t n) {
  std::vector<std::size_t> f(n);
  for (std::size_t i = 0; i < n; ++i) f[i] = i;
  return f;
}

std::vector<MotionUnit> carried(std::size_t n, PackMode mode, double pack_ms = 120) {
  return carry_units(kHeader, framed_aus(n), frames(n), CarriageRules{25, 1, 25, pack_ms, mode});
}

std::vector<std::uint8_t> stream_of(const std::vector<MotionUnit>& units) {
  std::vector<std::uint8_t> s;
  for (const MotionUnit& u : units) s.insert(s.end(), u.payload.begin(), u.payload.end());
  return s;
}

std::size_t packets_of(const std::vector<MotionUnit>& units) {
  std::size_t n = 0;
  for (const MotionUnit& u : units) n += pes_packet_count(u.payload.size());
  return n;
}

std::size_t first_unit_offset(const MotionUnit& u) {
  return (static_cast<std::size_t>(u.payload[0] & 0x7F) << 8) | u.payload[1];
}
}  // namespace

TEST(SplitCarriage, PackingKeepsTheStreamItsTimesAndTheDelay) {
  const auto whole = carried(300, PackMode::Whole, 0);  // one unit each: the stream and its times
  const auto split = carried(300, PackMode::Split);
  std::vector<std::size_t> start;  // of each unit in the stream
  std::vector<std::uint8_t> in;
  for (const MotionUnit& u : whole) {
    start.push_back(in.size());
    in.insert(in.end(), u.payload.begin(), u.payload.end());
  }
  std::vector<std::uint8_t> out;
  std::size_t unit = 0, filled = 0;
  for (std::size_t i = 0; i < split.size(); ++i) {
    const MotionUnit& p = split[i];
    ASSERT_GE(p.payload.size(), kSplitPrefix);
    EXPECT_FALSE(p.aligned);
    EXPECT_NE(p.payload[0] & kSplitMarker, 0) << i;
    const std::size_t pos = out.size(), bytes = p.payload.size() - kSplitPrefix;
    out.insert(out.end(), p.payload.begin() + kSplitPrefix, p.payload.end());
    while (unit + 1 < start.size() && start[unit + 1] <= pos) ++unit;  // the unit holding pos
    EXPECT_EQ(p.pts_offset_90k, whole[unit].pts_offset_90k)
        << "PES " << i << ": the first unit with a byte in it";
    // The first unit starting in it, its PTS, and whether a header starts in it.
    std::size_t first = start[unit] == pos ? unit : unit + 1;
    bool header = false;
    for (std::size_t k = first; k < start.size() && start[k] < pos + bytes; ++k)
      header |= whole[k].random_access;
    EXPECT_EQ(p.random_access, header) << i;
    if (first < start.size() && start[first] < pos + bytes) {
      EXPECT_EQ(first_unit_offset(p), start[first] - pos) << i;
      EXPECT_EQ(p.pts_offset_90k + p.pes_pts_delta_90k, whole[first].pts_offset_90k) << i;
    } else {
      EXPECT_EQ(first_unit_offset(p), kSplitNoUnitStart) << i;
    }
    // The last unit with a byte in it is due at most 120 ms after the first.
    std::size_t last = unit;
    while (last + 1 < start.size() && start[last + 1] < pos + bytes) ++last;
    EXPECT_LE(whole[last].pts_offset_90k - p.pts_offset_90k, 120 * 90) << i;
    // Full packets, unless the next unit is beyond the delay.
    const bool full = (bytes + kPesHeaderWithPts + kSplitPrefix) % kMaxPayload == 0;
    const bool cut_by_delay = last + 1 == start.size() || start[last + 1] == pos + bytes;
    EXPECT_TRUE(full || cut_by_delay) << "PES " << i << " is neither full nor cut by the delay";
    filled += full;
  }
  EXPECT_EQ(out, in) << "the unit stream, byte for byte";
  EXPECT_GT(filled, split.size() / 2);
  EXPECT_LT(packets_of(split), packets_of(carried(300, PackMode::Whole)));
}

// The mux carries split PES (data_alignment_indicator 0) and the demuxer
// gives the units back whole, with the PTS of their first frame: the same
// stream as whole-unit packing gives.
TEST(SplitCarriage, DemuxGivesBackTheUnitsAfterALossAndWhenJoiningMidUnit) {
  auto ts = sample_cbr();
  if (ts.empty()) GTEST_SKIP() << "samples/broadcast_cbr.ts missing";
  MuxConfig cfg;
  cfg.truncate_at_end = true;
  cfg.max_bitrate_bps = 200'000;
  const auto split = carried(100, PackMode::Split);
  auto r = run_mux(ts, split, cfg);
  ASSERT_TRUE(r) << r.error().message();
  ASSERT_EQ(r->stats.units_skipped, 0u);
  const auto whole_units = carried(100, PackMode::Whole, 0);
  const std::vector<std::uint8_t> in = stream_of(whole_units);
  auto d = run_demux(r->bytes);
  ASSERT_TRUE(d) << d.error().message();
  EXPECT_EQ(d->stats.split_pes, split.size());
  EXPECT_EQ(d->stats.partial_units_dropped + d->stats.bad_split, 0u);
  std::vector<std::uint8_t> out;
  std::size_t continued = 0;
  for (const DemuxedUnit& u : d->units) {
    out.insert(out.end(), u.payload.begin(), u.payload.end());
    continued += u.continued;
    EXPECT_TRUE(u.payload[0] == 1 || u.payload[0] == 2) << "a payload of whole units";
  }
  EXPECT_EQ(out, in);
  EXPECT_GT(continued, 10u);
  // The PTS of each payload that is not continued is that of its first unit.
  std::size_t at = 0;
  for (const DemuxedUnit& u : d->units) {
    std::size_t pos = 0, k = 0;
    for (; k < whole_units.size() && pos < at; ++k) pos += whole_units[k].payload.size();
    ASSERT_EQ(pos, at);
    if (!u.continued) {
      EXPECT_EQ(wrap_mod(u.pts.ticks, kPtsWrap),
                wrap_mod(r->stats.start.ticks + whole_units[k].pts_offset_90k, kPtsWrap));
    }
    at += u.payload.size();
  }
  // A lost motion packet: the units it held are lost, the rest come back whole.
  std::vector<std::uint8_t> lossy = r->bytes;
  std::size_t seen = 0, dropped_at = 0;
  for (std::size_t i = 0; i < packet_count(lossy); ++i)
    if (pid_at(lossy, i) == r->stats.pid && ++seen == 12) {
      dropped_at = i;
      break;
    }
  ASSERT_GT(dropped_at, 0u);
  lossy.erase(lossy.begin() + static_cast<std::ptrdiff_t>(dropped_at * kPacketSize),
              lossy.begin() + static_cast<std::ptrdiff_t>((dropped_at + 1) * kPacketSize));
  auto l = run_demux(lossy);
  ASSERT_TRUE(l) << l.error().message();
  EXPECT_EQ(l->stats.cc_errors, 1u);
  EXPECT_EQ(l->stats.bad_split, 0u);
  std::vector<std::uint8_t> lout;
  for (const DemuxedUnit& u : l->units) {
    lout.insert(lout.end(), u.payload.begin(), u.payload.end());
    ASSERT_TRUE(u.payload[0] == 1 || u.payload[0] == 2);
  }
  EXPECT_LT(lout.size(), in.size());
  EXPECT_GT(lout.size(), in.size() - 3 * 184);
  // What is left is whole units of the stream, in order: a subsequence of them.
  auto units_of = [](const std::vector<std::uint8_t>& s) {
    std::vector<std::vector<std::uint8_t>> v;
    for (std::size_t p = 0; p + 3 <= s.size();) {
      const std::size_t n = 3 + ((static_cast<std::size_t>(s[p + 1]) << 8) | s[p + 2]);
      v.emplace_back(s.begin() + static_cast<std::ptrdiff_t>(p),
                     s.begin() + static_cast<std::ptrdiff_t>(p + n));
      p += n;
    }
    return v;
  };
  const auto all = units_of(in), left = units_of(lout);
  std::size_t k = 0;
  for (const auto& u : left) {
    while (k < all.size() && all[k] != u) ++k;
    ASSERT_LT(k, all.size()) << "a unit that was not sent, or out of order";
    ++k;
  }
  EXPECT_GE(left.size() + 4, all.size()) << "one packet loses at most a few units";
  // Joining after the start: from a packet of the motion PID that continues a
  // unit, the first units are skipped, the rest come back whole.
  for (std::size_t i = 0, pes = 0; i < packet_count(r->bytes); ++i) {
    if (pid_at(r->bytes, i) != r->stats.pid) continue;
    if (++pes < 20) continue;
    std::vector<std::uint8_t> joined(r->bytes.begin() + static_cast<std::ptrdiff_t>(i * kPacketSize),
                                     r->bytes.end());
    // The PAT and PMT come again later in the sample; give the PID so that
    // nothing waits for them.
    auto j = run_demux(joined, DemuxConfig{.pid = r->stats.pid});
    ASSERT_TRUE(j) << j.error().message();
    std::vector<std::uint8_t> jout;
    for (const DemuxedUnit& u : j->units) jout.insert(jout.end(), u.payload.begin(), u.payload.end());
    ASSERT_GT(jout.size(), 0u);
    ASSERT_LE(jout.size(), in.size());
    EXPECT_TRUE(std::equal(jout.begin(), jout.end(), in.end() - static_cast<std::ptrdiff_t>(jout.size())))
        << "the stream's tail, from a unit start on";
    EXPECT_EQ(j->stats.bad_split, 0u);
    break;
  }
}

// Content detection (no registration descriptor) finds a stream header at
// first_unit_offset of a split payload.
TEST(SplitCarriage, StreamHeaderIsFoundAtTheFirstUnitOffset) {
  std::vector<std::uint8_t> p{0x80, 0x02, 0xAA, 0xBB};
  p.insert(p.end(), kHeader.begin(), kHeader.end());
  EXPECT_TRUE(starts_with_stream_header(p));
  p[1] = 0x01;
  EXPECT_FALSE(starts_with_stream_header(p));
  const std::vector<std::uint8_t> none{0xFF, 0xFF, 1, 0, 4, 'S', 'G', 'N', 'T'};
  EXPECT_FALSE(starts_with_stream_header(none)) << "no unit starts here";
  EXPECT_FALSE(starts_with_stream_header(std::vector<std::uint8_t>{0x80}));
  const std::vector<std::uint8_t> past{0x80, 0x40, 1, 0};
  EXPECT_FALSE(starts_with_stream_header(past)) << "an offset past the end";
}

// Split payloads that contradict themselves are counted once as bad_split and
// cost only their own units: an offset that starts a unit before the pending
// one is complete, a payload too short for its offset, one past the end.
TEST(SplitCarriage, ContradictoryPayloadsAreCountedAndSkipped) {
  const std::uint16_t pid = 0x102;
  PesPacketizer pes(pid);
  std::vector<Packet> packets;
  auto put = [&](std::vector<std::uint8_t> payload, std::int64_t pts) {
    ASSERT_TRUE(pes.packetize(payload, Pts90k{pts}, packets, false));
  };
  const std::vector<std::uint8_t> unit{2, 0, 5, 'a', 'b', 'c', 'd', 'e'};  // 8 bytes
  // 1: a whole unit, then 4 bytes of the next.
  std::vector<std::uint8_t> p1{0x80, 0x00};
  p1.insert(p1.end(), unit.begin(), unit.end());
  p1.insert(p1.end(), unit.begin(), unit.begin() + 4);
  put(p1, 1000);
  // 2: says a unit starts after 2 bytes, but the pending one needs 4: bad.
  std::vector<std::uint8_t> p2{0x80, 0x02, 'd', 'e'};
  p2.insert(p2.end(), unit.begin(), unit.end());
  put(p2, 4600);
  put({0x80}, 8200);               // 3: too short for its offset
  put({0x80, 0x10, 1, 2}, 11800);  // 4: an offset past the end
  // 5: a whole unit again.
  std::vector<std::uint8_t> p5{0x80, 0x00};
  p5.insert(p5.end(), unit.begin(), unit.end());
  put(p5, 15400);
  MotionDemuxer d(DemuxConfig{.pid = pid});
  std::vector<DemuxedUnit> out;
  for (std::size_t i = 0; i < packets.size(); ++i) d.feed(packets[i].bytes, i, out);
  d.finish(out);
  EXPECT_EQ(d.stats().split_pes, 5u);
  EXPECT_EQ(d.stats().bad_split, 3u);
  ASSERT_TRUE(d.stats().first_bad_split_packet);
  EXPECT_EQ(*d.stats().first_bad_split_packet, 1u) << "PES 2 starts at packet 1";
  EXPECT_EQ(d.stats().partial_units_dropped, 0u);
  ASSERT_EQ(out.size(), 3u);  // the units of PES 1, 2 (after its offset) and 5
  for (const DemuxedUnit& u : out) {
    EXPECT_EQ(u.payload, unit);
    EXPECT_FALSE(u.continued);
  }
  EXPECT_EQ(out[0].pts.ticks, 1000);
  EXPECT_EQ(out[1].pts.ticks, 4600);
  EXPECT_EQ(out[2].pts.ticks, 15400);
}

// The input ends after a PES that began a unit: that unit is dropped and
// counted as cut at the end, not as a loss; a PES lost before another one
// still counts the unit it would have finished as a loss.
TEST(SplitCarriage, AUnitTheInputEndsInsideIsCutAtTheEndNotLost) {
  const std::uint16_t pid = 0x102;
  const std::vector<std::uint8_t> unit{2, 0, 5, 'a', 'b', 'c', 'd', 'e'};  // 8 bytes
  for (const bool lose_second : {false, true}) {
    PesPacketizer pes(pid);
    std::vector<Packet> packets;
    auto put = [&](std::vector<std::uint8_t> payload, std::int64_t pts) {
      ASSERT_TRUE(pes.packetize(payload, Pts90k{pts}, packets, false));
    };
    // 1: a whole unit and the first 4 bytes of the next; 2: its last 4 and the
    // first 4 of a third, which the input never finishes.
    std::vector<std::uint8_t> p1{0x80, 0x00};
    p1.insert(p1.end(), unit.begin(), unit.end());
    p1.insert(p1.end(), unit.begin(), unit.begin() + 4);
    put(p1, 1000);
    std::vector<std::uint8_t> p2{0x80, 0x04};
    p2.insert(p2.end(), unit.begin() + 4, unit.end());
    p2.insert(p2.end(), unit.begin(), unit.begin() + 4);
    put(p2, 4600);
    if (lose_second) {  // 3: a whole unit, whose packet shows the loss of PES 2
      std::vector<std::uint8_t> p3{0x80, 0x00};
      p3.insert(p3.end(), unit.begin(), unit.end());
      put(p3, 8200);
    }
    MotionDemuxer d(DemuxConfig{.pid = pid});
    std::vector<DemuxedUnit> out;
    for (std::size_t i = 0; i < packets.size(); ++i)
      if (!(lose_second && i == 1)) d.feed(packets[i].bytes, i, out);
    d.finish(out);
    const char* what = lose_second ? "second PES lost" : "whole";
    EXPECT_EQ(d.stats().bad_split, 0u) << what;
    if (lose_second) {  // the unit PES 1 began is lost with PES 2
      EXPECT_EQ(out.size(), 2u) << what;
      EXPECT_EQ(d.stats().partial_units_dropped, 1u) << what;
      EXPECT_EQ(d.stats().units_cut_at_end, 0u) << what;
    } else {
      ASSERT_EQ(out.size(), 2u) << what;
      EXPECT_EQ(out[1].payload, unit) << what;
      EXPECT_EQ(d.stats().partial_units_dropped, 0u) << what;
      EXPECT_EQ(d.stats().units_cut_at_end, 1u) << what;
    }
  }
}
