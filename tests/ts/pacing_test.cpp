// SPDX-License-Identifier: MIT
// PacedOutput (--realtime): the schedule it computes, checked without
// sleeping (PacingOptions::sleep_until records the deadlines instead).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <thread>
#include <vector>

#include "signts/ts/io.hpp"
#include "signts/ts/packet.hpp"

namespace signts::ts {
namespace {
using Clock = std::chrono::steady_clock;

// An in-memory TsOutput that keeps every write and when it came.
class MemoryOutput final : public TsOutput {
 public:
  core::Result<void> write(std::span<const std::uint8_t> r) override {
    bytes.insert(bytes.end(), r.begin(), r.end());
    writes.push_back(r.size() / kPacketSize);
    times.push_back(Clock::now());
    return {};
  }
  core::Result<void> flush() override {
    ++flushes;
    return {};
  }
  core::Result<void> finish() override {
    finished = true;
    return {};
  }
  std::vector<std::uint8_t> bytes;
  std::vector<std::size_t> writes;
  std::vector<Clock::time_point> times;  // when each write came
  int flushes = 0;
  bool finished = false;
};

// PID 0x100 carries a PCR every `every` packets, stepping `step_27m`; nulls between.
std::vector<std::uint8_t> stream(int intervals, int every, std::int64_t step_27m, int jump_at = -1,
                                 std::int64_t jump_27m = 0) {
  std::vector<std::uint8_t> out;
  std::int64_t pcr = 27'000'000;
  std::uint8_t cc = 0;
  for (int i = 0; i <= intervals; ++i) {
    if (i == jump_at) pcr += jump_27m;
    PacketFields f;
    f.pid = 0x100;
    f.cc = cc++ & 0x0F;
    f.pcr = Pcr27M{pcr};
    std::size_t taken = 0;
    const std::vector<std::uint8_t> payload(100, 0xAB);
    const Packet p = build_packet(f, payload, taken);
    out.insert(out.end(), p.bytes.begin(), p.bytes.end());
    if (i < intervals)
      for (int k = 1; k < every; ++k) {
        const Packet n = null_packet();
        out.insert(out.end(), n.bytes.begin(), n.bytes.end());
      }
    pcr += step_27m;
  }
  return out;
}

struct PaceRun {
  MemoryOutput inner;
  std::vector<Clock::time_point> deadlines;
  PacingStats stats;
  std::vector<std::string> warnings;
};

void pace(PaceRun& run, const std::vector<std::uint8_t>& ts, PacingOptions o, std::size_t chunk_packets) {
  o.sleep_until = [&run](Clock::time_point t) { run.deadlines.push_back(t); };
  PacedOutput paced(run.inner, o);
  for (std::size_t at = 0; at < ts.size(); at += chunk_packets * kPacketSize) {
    const std::size_t n = std::min(chunk_packets * kPacketSize, ts.size() - at);
    ASSERT_TRUE(paced.write(std::span<const std::uint8_t>(ts.data() + at, n)));
  }
  ASSERT_TRUE(paced.finish());
  run.stats = paced.stats();
  run.warnings = paced.warnings();
}

double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// 100 PCR intervals of 10 packets, 10 ms each (1.504 Mbit/s): every packet
// goes out unchanged, in groups of at most 7, each group once its last packet
// is due, the packets of an interval spread evenly, the PCR packet last.
TEST(PacedOutput, ReleasesPacketsOnThePcrSchedule) {
  const auto ts = stream(100, 10, 270'000);
  PaceRun run;
  pace(run, ts, PacingOptions{}, 13);  // writes of 13 records: not aligned with anything
  EXPECT_EQ(run.inner.bytes, ts);
  EXPECT_TRUE(run.inner.finished);
  for (std::size_t w : run.inner.writes) EXPECT_LE(w, 7u);
  EXPECT_EQ(run.stats.pcr_pid, 0x100);
  EXPECT_EQ(run.stats.pcrs, 101u);
  EXPECT_EQ(run.stats.discontinuities, 0u);
  EXPECT_NEAR(run.stats.paced_s, 1.0, 1e-9);
  // Per interval: 10 packets = groups of 7 and 3; the second group holds the PCR packet.
  ASSERT_EQ(run.deadlines.size(), 200u);
  for (std::size_t k = 0; k < 100; ++k) {
    const double pcr_due = seconds(run.deadlines[2 * k + 1] - run.deadlines[1]);
    EXPECT_NEAR(pcr_due, 0.010 * static_cast<double>(k), 1e-6) << "interval " << k;
    const double first = seconds(run.deadlines[2 * k] - run.deadlines[1]);
    EXPECT_NEAR(first, 0.010 * (static_cast<double>(k) - 1) + 0.007, 1e-6) << "interval " << k;
  }
}

// A PCR jump back by 5 s: one discontinuity, a new time base; the schedule
// keeps going forward at the last rate with no pause and no burst.
TEST(PacedOutput, PcrDiscontinuityStartsANewTimeBase) {
  const auto ts = stream(60, 10, 270'000, 30, -5 * 27'000'000);
  PaceRun run;
  pace(run, ts, PacingOptions{}, 7);
  EXPECT_EQ(run.inner.bytes, ts);
  EXPECT_EQ(run.stats.discontinuities, 1u);
  EXPECT_EQ(run.warnings.size(), 1u);
  for (std::size_t i = 1; i < run.deadlines.size(); ++i) {
    const double gap = seconds(run.deadlines[i] - run.deadlines[i - 1]);
    EXPECT_GT(gap, 0.002);
    EXPECT_LT(gap, 0.008);
  }
  EXPECT_NEAR(seconds(run.deadlines.back() - run.deadlines.front()), 0.6 - 0.007, 1e-6);
}

// One PCR off the timeline (damaged or stray, flagged as a discontinuity or
// not), the next back on it: each restarted the pacing twice, with two
// warnings (a real capture had six, tsduck-test__test-143.ts). They are now
// outliers, skipped: the schedule goes on as if they were not there.
TEST(PacedOutput, AStrayPcrIsAnOutlierNotTwoNewTimeBases) {
  for (const bool flagged : {false, true}) {
    auto ts = stream(60, 10, 270'000);
    // The PCR packet of interval 30: its PCR 5 s back (and the discontinuity flag).
    std::uint8_t* p = ts.data() + 30 * 10 * kPacketSize;
    ASSERT_EQ(p[0], 0x47);
    const std::int64_t base = (27'000'000 + 30 * 270'000 - 5 * 27'000'000) / 300;
    p[6] = static_cast<std::uint8_t>(base >> 25);
    p[7] = static_cast<std::uint8_t>(base >> 17);
    p[8] = static_cast<std::uint8_t>(base >> 9);
    p[9] = static_cast<std::uint8_t>(base >> 1);
    p[10] = static_cast<std::uint8_t>(((base & 1) << 7) | (p[10] & 0x7F));
    if (flagged) p[5] |= 0x80;
    PaceRun run;
    pace(run, ts, PacingOptions{}, 7);
    EXPECT_EQ(run.inner.bytes, ts);
    EXPECT_EQ(run.stats.discontinuities, 0u) << flagged;
    EXPECT_EQ(run.stats.pcr_outliers, 1u) << flagged;
    EXPECT_TRUE(run.warnings.empty()) << run.warnings.front();
    EXPECT_NEAR(run.stats.paced_s, 0.6, 1e-9) << flagged;
    EXPECT_NEAR(seconds(run.deadlines.back() - run.deadlines.front()), 0.6 - 0.007, 1e-6) << flagged;
  }
}

// `n` null packets: a stream without PCR.
std::vector<std::uint8_t> null_packets(int n) {
  std::vector<std::uint8_t> ts;
  for (int i = 0; i < n; ++i) {
    const Packet p = null_packet();
    ts.insert(ts.end(), p.bytes.begin(), p.bytes.end());
  }
  return ts;
}
// A queue of 1000 packets before the fallback rate, 1000 packets a second.
PacingOptions no_pcr_options() {
  PacingOptions o;
  o.max_pending = 1000;
  o.fallback_bps = 1000 * 188 * 8;
  return o;
}

// No PCR at all: after max_pending packets the fallback rate, with a warning.
TEST(PacedOutput, WithoutPcrFallsBackToTheNominalRate) {
  const std::vector<std::uint8_t> ts = null_packets(5000);
  const PacingOptions o = no_pcr_options();
  PaceRun run;
  pace(run, ts, o, 100);
  EXPECT_EQ(run.inner.bytes, ts);
  EXPECT_EQ(run.stats.pcr_pid, kNullPid);
  EXPECT_EQ(run.stats.fallback_packets, 5000u);
  ASSERT_EQ(run.warnings.size(), 1u);
  EXPECT_NE(run.warnings[0].find("no PCR"), std::string::npos);
  ASSERT_FALSE(run.deadlines.empty());
  EXPECT_NEAR(seconds(run.deadlines.back() - run.deadlines.front()), 5.0 - 0.007, 1e-6);
  EXPECT_EQ(run.stats.packets_sent, 5000u);
}

// An input without PCR that is shorter than max_pending went out at the
// fallback rate without the warning.
TEST(PacedOutput, AShortInputWithoutPcrIsWarnedOfToo) {
  const std::vector<std::uint8_t> ts = null_packets(500);
  const PacingOptions o = no_pcr_options();
  PaceRun run;
  pace(run, ts, o, 100);
  EXPECT_EQ(run.inner.bytes, ts);
  ASSERT_EQ(run.warnings.size(), 1u);
  EXPECT_NE(run.warnings[0].find("no PCR in the input"), std::string::npos) << run.warnings[0];
}

TEST(PacedOutput, RefusesPartialRecords) {
  MemoryOutput inner;
  PacedOutput paced(inner, PacingOptions{});
  const std::vector<std::uint8_t> half(100, 0x47);
  EXPECT_FALSE(paced.write(half));
}

// A stall of the sender (the VM lost its CPU for 200 ms, simulated in the
// sleep hook): the groups that fell behind go at 4 times the stream's rate,
// not in one burst. 14 packets per 10 ms PCR interval: a group of 7 every
// 5 ms, so catching up sends one every 1.25 ms. Real sleeps, 1.2 s; the bound
// allows for the test itself being descheduled (each such pause lets one
// more group go at once, and pauses only spread the rest further).
TEST(PacedOutput, CatchesUpAfterAStallWithoutABurst) {
  const auto ts = stream(100, 14, 270'000);
  MemoryOutput inner;
  PacingOptions o;
  int calls = 0;
  Clock::time_point stall_end{};
  o.sleep_until = [&](Clock::time_point t) {
    std::this_thread::sleep_until(t);
    if (++calls == 40) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      stall_end = Clock::now();
    }
  };
  PacedOutput paced(inner, o);
  for (std::size_t at = 0; at < ts.size(); at += 7 * kPacketSize)
    ASSERT_TRUE(paced.write(
        std::span<const std::uint8_t>(ts.data() + at, std::min(7 * kPacketSize, ts.size() - at))));
  ASSERT_TRUE(paced.finish());
  EXPECT_EQ(inner.bytes, ts);
  ASSERT_NE(stall_end, Clock::time_point{});
  EXPECT_GE(paced.stats().late_groups, 10u);
  EXPECT_GE(paced.stats().catchup_groups, 10u);
  // After the stall: no 10 ms holds more than 12 groups (on time: 2, catching up: 8).
  std::size_t most = 0;
  for (std::size_t i = 0, j = 0; i < inner.times.size(); ++i) {
    if (inner.times[i] < stall_end) {
      j = i + 1;
      continue;
    }
    while (inner.times[i] - inner.times[j] > std::chrono::milliseconds(10)) ++j;
    most = std::max(most, i - j + 1);
  }
  EXPECT_LE(most, 12u) << "groups within 10 ms after the stall";
}

}  // namespace
}  // namespace signts::ts
