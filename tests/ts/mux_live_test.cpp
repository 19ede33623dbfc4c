// SPDX-License-Identifier: MIT
// Live mode of the mux (mux_live): a real TS (samples/broadcast_cbr.ts) read
// at twice real time through a MemorySource, motion units pushed by a feeder
// thread into a queue, the output demuxed and checked: units in order, PTS
// stamped on arrival plus the delay, header repeated during a quiet spell,
// every PES in its 1 s window, untouched packets identical. Every loop is
// bounded in count and the feeder in time.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <deque>
#include <mutex>
#include <thread>

#include "mux_check.hpp"
#include "signts/core/file.hpp"
#include "test_data.hpp"

using namespace signts::ts;
using namespace signts::ts::test;
using Clock = std::chrono::steady_clock;

namespace {

// A queue fed by the test's thread; poll() never blocks.
class QueueSource final : public LiveUnitSource {
 public:
  void push(LiveUnit u) {
    std::lock_guard<std::mutex> lock(m_);
    q_.push_back(std::move(u));
  }
  void close() { ended_ = true; }
  std::optional<LiveUnit> poll() override {
    std::lock_guard<std::mutex> lock(m_);
    if (q_.empty()) return std::nullopt;
    LiveUnit u = std::move(q_.front());
    q_.pop_front();
    return u;
  }
  bool ended() const override {
    std::lock_guard<std::mutex> lock(m_);
    return ended_ && q_.empty();
  }

 private:
  mutable std::mutex m_;
  std::deque<LiveUnit> q_;
  std::atomic<bool> ended_{false};
};

// Hands out the bytes of a MemorySource no faster than `speed` x the TS rate
// (1316 bytes per read), so that the engine sees the input arrive over time.
class PacedSource final : public ByteSource {
 public:
  PacedSource(std::span<const std::uint8_t> data, double bytes_per_s)
      : inner_(data), bytes_per_s_(bytes_per_s), start_(Clock::now()) {}
  signts::core::Result<std::size_t> read(std::span<std::uint8_t> out) override {
    const auto due = start_ + std::chrono::duration_cast<Clock::duration>(
                                  std::chrono::duration<double>(static_cast<double>(done_) / bytes_per_s_));
    std::this_thread::sleep_until(due);
    auto n = inner_.read(out.first(std::min<std::size_t>(out.size(), 1316)));
    if (n) done_ += *n;
    return n;
  }
  std::uint64_t bytes_read() const { return done_; }

 private:
  MemorySource inner_;
  double bytes_per_s_;
  Clock::time_point start_;
  std::uint64_t done_ = 0;
};

const std::vector<std::uint8_t>& sample() {
  static const auto b = signts::core::read_file(signts::test::sample_path("broadcast_cbr.ts")).value();
  return b;
}

constexpr double kSpeed = 2.0;           // the TS goes at twice real time
constexpr double kTsBps = 1.2e6;         // broadcast_cbr.ts
double g_unit_prog_s = 0.04;             // one unit per 40 ms of programme time (25 fps)
std::size_t g_burst = 1;                 // units pushed together (network jitter: bursts)
constexpr std::size_t kUnitBytes = 150;  // one TS packet per unit

// false: opaque units (no codec the engine knows: never packed); true: framed
// v4 units (docs/format/stream.md §2, §3: codec 4 at 25/1 fps), g_v4_bytes each.
bool g_v4 = false;
std::size_t g_v4_bytes = 20;

std::vector<std::uint8_t> header_payload() {
  if (g_v4) return {0x01, 0x00, 0x0D, 'S', 'G', 'N', 'T', 1, 4, 0, 0, 25, 0, 1, 1, 1};
  std::vector<std::uint8_t> h = {0x01, 0x00, 0x08, 'S', 'G', 'N', 'T', 0x04, 0x00, 0x19, 0x00};
  return h;
}
std::vector<std::uint8_t> unit_payload(std::uint32_t n) {
  if (g_v4) {
    std::vector<std::uint8_t> p = {0x02, 0x00, static_cast<std::uint8_t>(g_v4_bytes - 3),
                                   static_cast<std::uint8_t>(n >> 8), static_cast<std::uint8_t>(n)};
    for (std::uint8_t k = 0; p.size() < g_v4_bytes; ++k) p.push_back(static_cast<std::uint8_t>(n * 3 + k));
    return p;
  }
  std::vector<std::uint8_t> p(kUnitBytes);
  for (std::size_t k = 0; k < p.size(); ++k) p[k] = static_cast<std::uint8_t>(n * 7 + k);
  p[0] = 0x02;
  p[1] = static_cast<std::uint8_t>(n >> 8);
  p[2] = static_cast<std::uint8_t>(n);
  return p;
}

struct Fed {
  std::vector<std::vector<std::uint8_t>> units;  // access units pushed, in order
};

// Pushes a header then units every g_unit_prog_s of programme time (wall time
// divided by kSpeed); goes quiet for `quiet_prog_s` after `quiet_after`
// units; stops after `count` units or `max_wall` and closes the source.
void feed(QueueSource& q, Fed& fed, const std::atomic<bool>& mux_done, std::size_t count,
          std::size_t quiet_after, double quiet_prog_s, std::atomic<bool>* stop_after = nullptr,
          std::size_t stop_at = 0) {
  const auto t0 = Clock::now();
  const auto max_wall = std::chrono::seconds(20);
  auto wall = [](double prog_s) {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(prog_s / kSpeed));
  };
  q.push(LiveUnit{header_payload(), true, true, Clock::now()});
  double at = 0.3;  // the engine needs the PAT, PMT and two PCRs first
  for (std::size_t i = 0; i < count && !mux_done && Clock::now() - t0 < max_wall; ++i) {
    if (i == quiet_after) at += quiet_prog_s;
    if (i % g_burst == 0) std::this_thread::sleep_until(t0 + wall(at + (g_burst - 1) * g_unit_prog_s));
    fed.units.push_back(unit_payload(static_cast<std::uint32_t>(i)));
    q.push(LiveUnit{fed.units.back(), false, false, Clock::now()});
    if (stop_after != nullptr && i + 1 == stop_at) stop_after->store(true);
    at += g_unit_prog_s;
  }
  q.close();
}

MuxConfig live_cfg() {
  MuxConfig c;
  c.max_bitrate_bps = 120'000;
  return c;
}

// Records, whenever the engine flushes, how far the output is behind what
// the source has handed out (bytes): a live mux must not hold packets back.
class LagSink final : public PacketSink {
 public:
  explicit LagSink(const PacedSource* src) : src_(src) {}
  Result<void> write(std::span<const std::uint8_t> records) override {
    bytes.insert(bytes.end(), records.begin(), records.end());
    return {};
  }
  Result<void> flush() override {
    if (src_ != nullptr)
      max_lag = std::max<std::int64_t>(
          max_lag, static_cast<std::int64_t>(src_->bytes_read()) - static_cast<std::int64_t>(bytes.size()));
    ++flushes;
    return {};
  }
  std::vector<std::uint8_t> bytes;
  std::int64_t max_lag = 0;
  std::size_t flushes = 0;

 private:
  const PacedSource* src_;
};

struct LiveRun {
  std::vector<std::uint8_t> out;
  MuxStats stats;
  Fed fed;
  DemuxRun demux;
  std::int64_t max_lag = 0;  // with known_format: bytes read but not yet out, at a flush
  std::size_t flushes = 0;
};

// `known_format`: the reader is opened as 188-byte packets, as the live
// command does after its first datagram (PacketReader::open() would first
// read 64 KB to detect the format).
LiveRun run_live(std::size_t count, std::size_t quiet_after, double quiet_s, const LiveConfig& lc,
                 std::atomic<bool>* stop = nullptr, std::size_t stop_at = 0, bool known_format = false,
                 const std::vector<std::uint8_t>& input = sample()) {
  LiveRun r;
  PacedSource src(input, kTsBps / 8 * kSpeed);
  auto reader = known_format ? PacketReader::open(src, kFormat188) : PacketReader::open(src);
  EXPECT_TRUE(reader);
  QueueSource q;
  std::atomic<bool> done{false};
  std::thread feeder([&] { feed(q, r.fed, done, count, quiet_after, quiet_s, stop, stop_at); });
  LagSink sink(known_format ? &src : nullptr);
  auto st = mux_live(*reader, q, sink, live_cfg(), lc);
  done = true;
  feeder.join();
  r.max_lag = sink.max_lag;
  r.flushes = sink.flushes;
  EXPECT_TRUE(st) << (st ? "" : st.error().message());
  if (!st) return r;
  r.stats = *st;
  r.out = std::move(sink.bytes);
  auto d = run_demux(r.out);
  EXPECT_TRUE(d) << (d ? "" : d.error().message());
  if (d) r.demux = std::move(*d);
  return r;
}

bool is_header(const DemuxedUnit& u) { return u.payload == header_payload(); }

}  // namespace

TEST(MuxLive, StampsArrivingUnitsAndRepeatsTheHeaderWhileQuiet) {
  LiveConfig lc;  // delay 0.8 s, header every 1 s
  // 70 units at 40 ms = 2.8 s of programme, with a 1.6 s quiet spell after 30.
  auto r = run_live(70, 30, 1.6, lc);
  ASSERT_FALSE(r.out.empty());
  EXPECT_EQ(r.stats.ended_by, "input_end");
  EXPECT_EQ(r.stats.start_from, "live");
  expect_untouched(sample(), r.out, r.stats, false, "live");
  // The packets passed on before the plan carry the input's PMT (decision 0014).
  const auto passed = static_cast<std::ptrdiff_t>(r.stats.live_passed * 188);
  expect_new_pmt(std::vector<std::uint8_t>(r.out.begin() + passed, r.out.end()), r.stats, 0, "live");
  expect_arrival_window(r.out, r.stats, 0, "live");
  // Units come out in the order they were pushed, none invented; the ones
  // before the new PMT are dropped, at most those at the very end are left.
  std::vector<const DemuxedUnit*> aus, headers;
  for (const DemuxedUnit& u : r.demux.units) (is_header(u) ? headers : aus).push_back(&u);
  ASSERT_GE(aus.size(), 40u);
  ASSERT_FALSE(headers.empty());
  EXPECT_TRUE(is_header(r.demux.units.front())) << "the motion starts with a stream header";
  const auto first = std::find(r.fed.units.begin(), r.fed.units.end(), aus.front()->payload);
  ASSERT_NE(first, r.fed.units.end());
  const auto k0 = static_cast<std::size_t>(first - r.fed.units.begin());
  for (std::size_t i = 0; i < aus.size(); ++i) {
    ASSERT_LT(k0 + i, r.fed.units.size());
    EXPECT_EQ(aus[i]->payload, r.fed.units[k0 + i]) << "unit " << i;
  }
  EXPECT_LE(r.stats.live_units, r.fed.units.size() + 1);
  // live_units = 1 header + the access units; units_dropped may hold that
  // header, units_left repeated headers still queued at the end.
  const std::uint64_t aus_in = r.stats.live_units - 1;
  EXPECT_LE(aus.size(), aus_in);
  EXPECT_GE(aus.size() + r.stats.units_dropped + r.stats.units_left, aus_in)
      << "dropped " << r.stats.units_dropped << " left " << r.stats.units_left;
  // PTS follow the arrivals: increasing, spaced about 40 ms (the thread's
  // pace mapped onto the programme clock), with the quiet spell visible.
  std::vector<double> gaps;
  for (std::size_t i = 1; i < aus.size(); ++i)
    gaps.push_back(static_cast<double>(aus[i]->pts.ticks - aus[i - 1]->pts.ticks) / kPtsHz);
  EXPECT_GE(*std::min_element(gaps.begin(), gaps.end()), 0.0);
  const double longest = *std::max_element(gaps.begin(), gaps.end());
  EXPECT_GT(longest, 1.3);
  EXPECT_LT(longest, 1.9);
  std::vector<double> sorted = gaps;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_NEAR(sorted[sorted.size() / 2], g_unit_prog_s, 0.015) << "median PTS spacing";
  // The header keeps coming at least once a second (PTS), quiet spell included.
  for (std::size_t i = 1; i < headers.size(); ++i)
    EXPECT_LE(headers[i]->pts.ticks - headers[i - 1]->pts.ticks, kPtsHz * 102 / 100) << "header " << i;
  EXPECT_GE(headers.size(), 3u);
  EXPECT_GE(r.stats.header_repeats, 2u);
  // The delay: a unit's PTS is about 0.8 s after the programme time at which
  // its packets could first go (the output's own PCRs say when that was).
  EXPECT_LE(r.stats.max_lead_s, 0.81);
  EXPECT_GE(r.stats.min_margin_s, 0.0);
}

// A live input that has no null packet for most of each second: the units
// due in those stretches cannot go in time. The live mux stopped with "not
// enough null packets" (a live multiplex lost its signing for good); it now
// drops such a unit (the receiver holds the last pose), says how many, and
// goes on.
TEST(MuxLive, UnitsNoFreeSlotCameForInTimeAreDroppedAndTheRunGoesOn) {
  std::vector<std::uint8_t> starved = sample();
  const auto per_s = static_cast<std::size_t>(kTsBps / 1504);
  for (std::size_t i = 0; (i + 1) * 188 <= starved.size(); ++i) {
    std::uint8_t* p = starved.data() + i * 188;
    if ((((p[1] & 0x1F) << 8) | p[2]) == 0x1FFF && i % per_s < per_s * 9 / 10) {
      p[1] = static_cast<std::uint8_t>((p[1] & 0xE0) | 0x1F);  // PID 0x1FF0: listed nowhere, not free
      p[2] = 0xF0;
    }
  }
  LiveConfig lc;
  auto r = run_live(70, 70, 0, lc, nullptr, 0, false, starved);
  ASSERT_FALSE(r.out.empty());
  EXPECT_EQ(r.stats.ended_by, "input_end");
  EXPECT_GT(r.stats.units_late, 0u);
  EXPECT_GT(r.stats.pes_count, 0u);
  EXPECT_TRUE(std::any_of(r.stats.warnings.begin(), r.stats.warnings.end(),
                          [](const std::string& w) { return w.find("dropped") != std::string::npos; }));
  expect_arrival_window(r.out, r.stats, 0, "starved live");
}

// The motion's PID is chosen from the head of a live input; when the input
// later carries that PID itself, the live mux stopped ("already carries
// packets in the input", exit 3) and the multiplex lost its output. It now
// makes those packets null packets, says so and goes on.
TEST(MuxLive, APidTheInputTakesUpLaterIsNulledAndTheRunGoesOn) {
  LiveConfig lc;
  const auto first = run_live(70, 70, 0, lc);
  ASSERT_FALSE(first.out.empty());
  const std::uint16_t pid = first.stats.pid;
  std::vector<std::uint8_t> later = sample();
  const std::size_t packets = later.size() / 188;
  std::size_t taken = 0, at = 0;
  for (std::size_t i = packets * 2 / 3; i < packets && taken < 3; ++i) {
    std::uint8_t* p = later.data() + i * 188;
    if ((((p[1] & 0x1F) << 8) | p[2]) != 0x1FFF) continue;
    if (taken++ == 0) at = i;
    p[1] = static_cast<std::uint8_t>((p[1] & 0xE0) | (pid >> 8));
    p[2] = static_cast<std::uint8_t>(pid & 0xFF);
    p[3] = static_cast<std::uint8_t>(0x10 | taken);  // payload only, its own counter
  }
  ASSERT_EQ(taken, 3u);
  auto r = run_live(70, 70, 0, lc, nullptr, 0, false, later);
  ASSERT_FALSE(r.out.empty());
  EXPECT_EQ(r.stats.ended_by, "input_end");
  EXPECT_EQ(r.stats.pid, pid);
  EXPECT_EQ(r.out.size(), later.size());
  EXPECT_TRUE(std::any_of(r.stats.warnings.begin(), r.stats.warnings.end(), [&](const std::string& w) {
    return w.find("packet " + std::to_string(at) + ": the input began to carry PID") != std::string::npos;
  })) << (r.stats.warnings.empty() ? "" : r.stats.warnings.back());
  EXPECT_GE(r.stats.replaced_packets, 1u);
  EXPECT_EQ(r.demux.stats.cc_errors, 0u);
}

TEST(MuxLive, StopFlagEndsTheRunWithWhatIsInFlightWritten) {
  std::atomic<bool> stop{false};
  LiveConfig lc;
  lc.stop = &stop;
  auto r = run_live(200, 1000, 0, lc, &stop, 40);
  ASSERT_FALSE(r.out.empty());
  EXPECT_EQ(r.stats.ended_by, "stop");
  EXPECT_LT(r.out.size(), sample().size());
  EXPECT_EQ(r.out.size() % 188, 0u);
  EXPECT_GE(r.demux.units.size(), 10u);
}

TEST(MuxLive, DurationEndsTheRunOnTheProgrammeClock) {
  LiveConfig lc;
  lc.duration_s = 2.0;
  auto r = run_live(200, 1000, 0, lc);
  ASSERT_FALSE(r.out.empty());
  EXPECT_EQ(r.stats.ended_by, "duration");
  // 2 s of a 4.98 s file: between 35 % and 45 % of its packets.
  EXPECT_GT(r.out.size(), sample().size() * 35 / 100);
  EXPECT_LT(r.out.size(), sample().size() * 45 / 100);
  EXPECT_EQ(r.stats.packets_out * 188, r.out.size()) << "packets_out counts what was written, not the window";
}

TEST(MuxLive, RejectsADelayOutsideThePacingRoom) {
  MemorySource src(sample());
  auto reader = PacketReader::open(src);
  ASSERT_TRUE(reader);
  QueueSource q;
  VectorSink sink;
  LiveConfig lc;
  lc.delay_s = 0.1;
  auto st = mux_live(*reader, q, sink, live_cfg(), lc);
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().code, signts::core::ErrorCode::InvalidConfig);
}

// Issue 13 defect: the live mux held the head of the stream during its probe
// and let it go in one burst, and held packets until the next PCR. Now the
// packets before the probe pass unchanged and every block read goes out at
// once: at every flush the output has everything the source handed out
// (replace mode: one output packet per input packet). Not a timing assert:
// the lag is counted in bytes.
TEST(MuxLive, PassesPacketsOnAsTheyArriveFromTheFirstOn) {
  LiveConfig lc;
  auto r = run_live(60, 1000, 0, lc, nullptr, 0, true);
  ASSERT_FALSE(r.out.empty());
  EXPECT_EQ(r.out.size(), sample().size());
  EXPECT_GT(r.stats.live_passed, 0u) << "the first packets wait for no probe";
  EXPECT_LT(r.stats.live_passed, 800u) << "PAT, PMT and two PCRs are in the first second";
  EXPECT_EQ(r.max_lag, 0) << "bytes read but not yet written at a flush";
  EXPECT_GT(r.flushes, 100u) << "one flush per block read";
  expect_untouched(sample(), r.out, r.stats, false, "live");
  // The packets passed before the plan (their PMT without the motion PID
  // included) are the input's; from there on every PMT carries the PID.
  const auto passed = static_cast<std::ptrdiff_t>(r.stats.live_passed * 188);
  EXPECT_TRUE(std::equal(r.out.begin(), r.out.begin() + passed, sample().begin()));
  expect_new_pmt(std::vector<std::uint8_t>(r.out.begin() + passed, r.out.end()), r.stats, 0, "live");
  expect_arrival_window(r.out, r.stats, 0, "live");
  EXPECT_GE(r.stats.pes_count, 20u);
}

// Splits a PES payload of framed units (type, 16-bit length, payload).
std::vector<std::vector<std::uint8_t>> split(const std::vector<std::uint8_t>& p) {
  std::vector<std::vector<std::uint8_t>> out;
  for (std::size_t o = 0; o + 3 <= p.size() && out.size() < 1000;) {
    const std::size_t n = 3 + ((p[o + 1] << 8) | p[o + 2]);
    if (o + n > p.size()) break;
    out.emplace_back(p.begin() + static_cast<std::ptrdiff_t>(o),
                     p.begin() + static_cast<std::ptrdiff_t>(o + n));
    o += n;
  }
  return out;
}

// The access units demuxed are the ones fed, from the first one demuxed on, in order.
void expect_fed_in_order(const std::vector<std::vector<std::uint8_t>>& aus, const Fed& fed) {
  ASSERT_FALSE(aus.empty());
  const auto first = std::find(fed.units.begin(), fed.units.end(), aus.front());
  ASSERT_NE(first, fed.units.end());
  const auto k0 = static_cast<std::size_t>(first - fed.units.begin());
  for (std::size_t i = 0; i < aus.size(); ++i) {
    ASSERT_LT(k0 + i, fed.units.size());
    EXPECT_EQ(aus[i], fed.units[k0 + i]) << "unit " << i;
  }
}

// 100 framed v4 units fed every `unit_s` of programme time, `burst` at a time.
LiveRun run_live_v4(PackMode mode, double unit_s, std::size_t burst) {
  g_v4 = true;
  g_unit_prog_s = unit_s;
  g_burst = burst;
  LiveConfig lc;
  lc.pack_mode = mode;
  LiveRun r = run_live(100, 1000, 0, lc, nullptr, 0, true);
  g_v4 = false;
  g_unit_prog_s = 0.04;
  g_burst = 1;
  return r;
}

// The access units of a run's demuxed payloads (at least `at_least`) are the
// fed ones, in order.
void expect_fed_aus_in_order(const LiveRun& r, std::size_t at_least, const std::string& what) {
  std::vector<std::vector<std::uint8_t>> aus;
  for (const DemuxedUnit& u : r.demux.units)
    for (auto& unit : split(u.payload))
      if (unit[0] == 0x02) aus.push_back(std::move(unit));
  ASSERT_GE(aus.size(), at_least) << what;
  expect_fed_in_order(aus, r.fed);
}

// v4 on the live path (issue 14 item 5), whole units (decision 0017):
// consecutive units share a PES with the PTS of its first; the k-th access
// unit of a PES is presented k frames later, so a PES holds at most 4 access
// units at 25 fps (120 ms); a stream header starts a PES. The units come out
// whole and in order.
TEST(MuxLive, PacksV4UnitsIntoOnePesWithinThePackingDelay) {
  g_v4 = true;
  LiveConfig lc;  // pack_ms 120, delay 800 ms
  lc.pack_mode = PackMode::Whole;
  auto r = run_live(80, 1000, 0, lc, nullptr, 0, true);
  g_v4 = false;
  ASSERT_FALSE(r.out.empty());
  EXPECT_DOUBLE_EQ(r.stats.live_pack_ms, 120.0);
  EXPECT_GT(r.stats.live_packs, 0u);
  expect_untouched(sample(), r.out, r.stats, false, "live v4");
  expect_arrival_window(r.out, r.stats, 0, "live v4");
  std::vector<std::vector<std::uint8_t>> aus;
  std::size_t au_pes = 0, packed = 0;
  std::int64_t last_pts = 0;
  for (const DemuxedUnit& pes : r.demux.units) {
    const auto units = split(pes.payload);
    std::size_t n = 0;
    for (std::size_t k = 0; k < units.size(); ++k) {
      const bool header = units[k][0] == 0x01;
      EXPECT_TRUE(!header || k == 0) << "a stream header starts its PES";
      if (!header) {
        aus.push_back(units[k]);
        ++n;
      }
    }
    EXPECT_LE(n, 4u) << "at most 120 ms of frames in one PES";
    au_pes += n > 0;
    packed += n > 1;
    // A PES starts where the frames of the one before end (40 ms each, ±1 tick),
    // unless that was more than 0.5 s after its arrival (the engine then goes
    // back to the arrival stamp: only after a stall of the test of > 0.25 s).
    EXPECT_TRUE(pes.pts.ticks + 1 >= last_pts || last_pts - pes.pts.ticks > kPtsHz * 45 / 100)
        << "PES at PTS " << pes.pts.ticks << " overlaps the one before (" << last_pts << ")";
    last_pts = pes.pts.ticks + static_cast<std::int64_t>(n) * 3600;
  }
  ASSERT_GE(aus.size(), 40u);
  // Packed: far fewer PES than access units (4 a PES when the feeder keeps pace).
  EXPECT_LE(au_pes * 4, aus.size() * 3) << au_pes << " PES for " << aus.size() << " access units";
  EXPECT_GT(packed, 0u);
  expect_fed_in_order(aus, r.fed);
}

// Split payloads on the live path (the default, docs/format/ts-carriage.md
// §1.2): the unit stream flows across PES that fill whole TS packets; the
// demuxer gives back the access units that were fed, in order, none lost, each
// PES (and each unit a PES finished) inside its arrival window.
TEST(MuxLive, SplitPayloadsCarryTheV4UnitsWhole) {
  g_v4 = true;
  g_v4_bytes = 100;  // whole units: one a packet (two are more than a packet holds)
  LiveConfig lc;     // pack_ms 120, delay 800 ms, split
  auto r = run_live(120, 1000, 0, lc, nullptr, 0, true);
  g_v4 = false;
  g_v4_bytes = 20;
  ASSERT_FALSE(r.out.empty());
  EXPECT_GT(r.demux.stats.split_pes, 0u);
  EXPECT_EQ(r.demux.stats.bad_split, 0u);
  // The input ends with units still to send: the last PES may leave one unfinished.
  EXPECT_EQ(r.demux.stats.partial_units_dropped, 0u);
  EXPECT_LE(r.demux.stats.units_cut_at_end, r.stats.units_left > 0 ? 1u : 0u);
  expect_untouched(sample(), r.out, r.stats, false, "live v4 split");
  expect_arrival_window(r.out, r.stats, 0, "live v4 split");
  std::vector<std::vector<std::uint8_t>> aus;
  std::size_t continued = 0;
  for (const DemuxedUnit& u : r.demux.units) {
    continued += u.continued;
    for (auto& unit : split(u.payload))
      if (unit[0] == 0x02) aus.push_back(std::move(unit));
  }
  ASSERT_GE(aus.size(), 60u);
  EXPECT_GT(continued, 0u) << "units flow across PES";
  // 100-byte units, 25 a second: whole units would take a packet each (two do
  // not fit in 184 bytes); split, the 300 bytes that arrive in a 120 ms window
  // fill 1.8 packets, and a window cut by its deadline sends what it holds in
  // one: about 65 packets for 100 units on a quiet machine (16 a second). The
  // bound leaves room for the arrival jitter of a loaded machine (0.75).
  EXPECT_LT(r.stats.motion_packets * 4, aus.size() * 3)
      << r.stats.motion_packets << " packets for " << aus.size() << " access units";
  expect_fed_in_order(aus, r.fed);
}

// A transmitter whose clock runs fast (units every 25 ms for a 25 fps stream):
// each PES starts where the frames of the one before end, which runs ahead of
// the arrival stamps, until the engine goes back to the arrival stamp (0.5 s
// ahead: kMaxPackSlip). The PTS it then carries is never before one already
// queued (the scheduler refuses a unit that goes back in time), in both
// packings; the units come out whole and in order.
TEST(MuxLive, FastTransmitterClockNeverSendsPtsBackInTime) {
  for (const PackMode mode : {PackMode::Whole, PackMode::Split}) {
    const LiveRun r = run_live_v4(mode, 0.025, 1);
    const char* what = mode == PackMode::Whole ? "whole" : "split";
    ASSERT_FALSE(r.out.empty()) << what;
    expect_fed_aus_in_order(r, 50, what);
    std::int64_t last = INT64_MIN;
    for (const DemuxedUnit& u : r.demux.units) {
      if (!u.has_pts) continue;
      EXPECT_GE(u.pts.ticks, last) << what << ": a PES PTS before the one before";
      last = u.pts.ticks;
    }
  }
}

// Units that arrive in bursts (network jitter: five at once every 200 ms) keep
// the frame rate: every PES starts where the frames of the ones before end, not
// at the burst's shared arrival stamp; the units come out whole and in order,
// each in its arrival window, in both packings.
TEST(MuxLive, BurstsOfUnitsKeepTheFrameRateAndTheirOrder) {
  for (const PackMode mode : {PackMode::Whole, PackMode::Split}) {
    const LiveRun r = run_live_v4(mode, 0.04, 5);
    const char* what = mode == PackMode::Whole ? "whole" : "split";
    ASSERT_FALSE(r.out.empty()) << what;
    expect_arrival_window(r.out, r.stats, 0, what);
    expect_fed_aus_in_order(r, 50, what);
    // Each payload with a PTS starts where the frames of the payloads before end
    // (one frame a unit, within a tick): bursts keep the frame rate.
    std::int64_t expected = INT64_MIN;
    std::size_t early = 0;
    for (const DemuxedUnit& u : r.demux.units) {
      if (u.has_pts && !u.continued) {
        early += expected != INT64_MIN && u.pts.ticks + 1 < expected;
        expected = u.pts.ticks;
      }
      for (const auto& unit : split(u.payload)) expected += unit[0] == 0x02 ? 3600 : 0;
    }
    EXPECT_EQ(early, 0u) << what << ": a PES whose frames overlap the ones before";
  }
}

// The packing delay comes out of the live delay: at least 0.35 s stays for
// the delivery, so --delay 400 packs over at most 50 ms; pack_ms 0 packs none.
TEST(MuxLive, PackingDelayFitsTheLiveDelay) {
  g_v4 = true;
  LiveConfig lc;
  lc.delay_s = 0.4;
  lc.pack_mode = PackMode::Whole;
  auto r = run_live(30, 1000, 0, lc, nullptr, 0, true);
  LiveConfig none;
  none.pack_ms = 0;
  auto r0 = run_live(30, 1000, 0, none, nullptr, 0, true);
  g_v4 = false;
  EXPECT_NEAR(r.stats.live_pack_ms, 50.0, 1e-6);
  for (const DemuxedUnit& pes : r.demux.units)
    EXPECT_LE(split(pes.payload).size(), 3u) << "header + 2 frames";
  expect_arrival_window(r.out, r.stats, 0, "live v4, 400 ms");
  EXPECT_EQ(r0.stats.live_packs, 0u);
  EXPECT_DOUBLE_EQ(r0.stats.live_pack_ms, 0.0);
  for (const DemuxedUnit& pes : r0.demux.units) EXPECT_EQ(split(pes.payload).size(), 1u);
}
