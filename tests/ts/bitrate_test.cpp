// SPDX-License-Identifier: MIT
#include "signts/ts/bitrate.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "signts/core/file.hpp"
#include "ts_test_util.hpp"

using namespace signts::ts;
using namespace signts::ts::test;

namespace {
constexpr double kTsRate = 10'000'000;  // bit/s

// A CBR stream built in periods of 100 packets: PAT, PMT, 60 video (PCR on
// the first), 10 audio, `motion` packets on 0x102, nulls for the rest.
struct Synth {
  std::vector<std::uint8_t> bytes;
  std::int64_t pcr_start = 0;
  std::int64_t pcr_jump_at_period = -1;      // adds 1 h to the PCR from this period on
  std::vector<std::size_t> corrupt_periods;  // the PCR of these periods is garbage
  std::int64_t pcr_for(std::size_t index, std::size_t period) const {
    for (std::size_t c : corrupt_periods)
      if (c == period) return wrap_mod(static_cast<std::int64_t>(period) * 987'654'321'987, kPcrWrap);
    double t = static_cast<double>(index) * 1504.0 * kPcrHz / kTsRate;
    std::int64_t v = pcr_start + static_cast<std::int64_t>(std::llround(t));
    if (pcr_jump_at_period >= 0 && static_cast<std::int64_t>(period) >= pcr_jump_at_period)
      v += kPcrHz * 3600;
    return wrap_mod(v, kPcrWrap);
  }
};

Synth make_synth(std::size_t periods, std::int64_t pcr_start = 0, std::function<int(std::size_t)> motion = {},
                 bool pcr = true, std::int64_t jump_at = -1, std::vector<std::size_t> corrupt = {},
                 std::uint16_t declared_pcr_pid = 0x100, std::size_t pcr_every = 1) {
  Synth s;
  s.corrupt_periods = std::move(corrupt);
  s.pcr_start = pcr_start;
  s.pcr_jump_at_period = jump_at;
  std::uint8_t cc_pat = 0, cc_pmt = 0, cc[3] = {0, 0, 0};
  const auto pat = *generate_pat(synth_pat());
  PmtTable table = synth_pmt();
  table.pcr_pid = declared_pcr_pid;
  const auto pmt = *generate_pmt(table);
  std::size_t index = 0;
  for (std::size_t p = 0; p < periods; ++p) {
    const int m = motion ? motion(p) : 5;
    append(s.bytes, section_packets(0, pat, cc_pat)[0]);
    append(s.bytes, section_packets(0x1000, pmt, cc_pmt)[0]);
    index += 2;
    for (int k = 0; k < 60; ++k, ++index) {
      PacketFields f{.pid = 0x100, .cc = cc[0]};
      cc[0] = (cc[0] + 1) & 15;
      if (k == 0 && pcr && p % pcr_every == 0) f.pcr = Pcr27M{s.pcr_for(index, p)};
      std::vector<std::uint8_t> pl(170, 0x11);
      std::size_t taken = 0;
      append(s.bytes, build_packet(f, pl, taken));
    }
    for (int k = 0; k < 10; ++k, ++index) append(s.bytes, make_packet(0x101, cc[1]++ & 15));
    for (int k = 0; k < m; ++k, ++index) append(s.bytes, make_packet(0x102, cc[2]++ & 15));
    for (int k = 0; k < 28 - m; ++k, ++index) append(s.bytes, null_packet());
  }
  return s;
}

BitrateReport analyze(const std::vector<std::uint8_t>& bytes, BitrateConfig cfg = {}, WindowSink sink = {}) {
  MemorySource src(bytes);
  auto reader = PacketReader::open(src);
  EXPECT_TRUE(reader);
  auto r = analyze_bitrate(*reader, cfg, std::move(sink));
  EXPECT_TRUE(r);
  return *r;
}

void expect_rate(const BitrateReport& r, std::uint16_t pid, double want, const char* what) {
  const PidStats* p = r.find(pid);
  ASSERT_NE(p, nullptr) << what;
  EXPECT_NEAR(p->avg_bps, want, want * 0.001) << what;
}
}  // namespace

TEST(Bitrate, SyntheticCbrRatesAreExactToOneInAThousand) {
  const auto s = make_synth(400);  // 40000 packets, 6 s
  const auto r = analyze(s.bytes);
  EXPECT_EQ(r.time_base, TimeBase::Pcr);
  EXPECT_EQ(r.pcr_pid, 0x100);
  EXPECT_NEAR(r.ts_bps, kTsRate, kTsRate * 0.001);
  expect_rate(r, 0x0000, 100'000, "PAT");
  expect_rate(r, 0x1000, 100'000, "PMT");
  expect_rate(r, 0x100, 6'000'000, "video");
  expect_rate(r, 0x101, 1'000'000, "audio");
  expect_rate(r, 0x102, 500'000, "motion");
  expect_rate(r, kNullPid, 2'300'000, "null");
  EXPECT_NEAR(r.duration_s, 399 * 100 * 1504 / kTsRate, 1e-6);
  EXPECT_NEAR(r.null_share, 0.23, 1e-9);
  const PidStats* v = r.find(0x100);
  EXPECT_NEAR(v->min_bps, 6e6, 6e3);
  EXPECT_NEAR(v->max_bps, 6e6, 6e3);
  EXPECT_GT(r.windows, 0u);
}

// Packets after the last PCR (an M2TS pads its end with nulls there) are in
// `packets` and the shares, not in the rates: the report counts them, and a
// PID with no packet on the timeline is named (its rate reads 0).
TEST(Bitrate, PacketsOutsideTheTimelineAreCountedAndAPidWithNoneInsideIsNamed) {
  auto s = make_synth(50);  // 5000 packets, the last PCR at packet 4902
  const auto plain = analyze(s.bytes);
  std::uint8_t cc = 0;
  for (int k = 0; k < 40; ++k) append(s.bytes, make_packet(0x1FF0, cc++ & 15));
  const auto r = analyze(s.bytes);
  EXPECT_EQ(r.untimed_packets, plain.untimed_packets + 40);
  EXPECT_EQ(r.packets, plain.packets + 40);
  const PidStats* tail = r.find(0x1FF0);
  ASSERT_NE(tail, nullptr);
  EXPECT_EQ(tail->avg_bps, 0.0);
  EXPECT_GT(tail->share, 0.0);
  EXPECT_EQ(std::count_if(r.warnings.begin(), r.warnings.end(),
                          [](const std::string& w) {
                            return w.find("0x1FF0") != std::string::npos &&
                                   w.find("outside the PCR timeline") != std::string::npos;
                          }),
            1);
  EXPECT_EQ(std::count_if(
                plain.warnings.begin(), plain.warnings.end(),
                [](const std::string& w) { return w.find("outside the PCR timeline") != std::string::npos; }),
            0);
  EXPECT_EQ(r.ts_bps, plain.ts_bps);
}

TEST(Bitrate, NamesEachPidFromPsi) {
  const auto r = analyze(make_synth(50).bytes);
  EXPECT_EQ(r.find(0x0000)->kind, PidKind::Pat);
  EXPECT_EQ(r.find(0x1000)->kind, PidKind::Pmt);
  EXPECT_EQ(r.find(0x100)->kind, PidKind::Video);
  EXPECT_EQ(r.find(0x101)->kind, PidKind::Audio);
  EXPECT_EQ(r.find(0x102)->kind, PidKind::Motion);
  EXPECT_EQ(r.find(kNullPid)->kind, PidKind::Null);
  EXPECT_EQ(r.find(0x100)->program, 1);
}

TEST(Bitrate, WindowsSeeABurstThatTheAverageHides) {
  // motion: 20 packets per period for the first second (67 periods), then 0
  const auto s = make_synth(400, 0, [](std::size_t p) { return p < 67 ? 20 : 0; });
  const auto r = analyze(s.bytes);
  const PidStats* m = r.find(0x102);
  EXPECT_NEAR(m->max_bps, 2'000'000, 2'000'000 * 0.02);
  EXPECT_EQ(m->min_bps, 0.0);
  EXPECT_LT(m->avg_bps, 400'000);
  EXPECT_NEAR(m->max_window.start_s, 0.0, 0.02);  // windows are exactly 1 s, on the PCR timeline
}

TEST(Bitrate, PcrWrapDoesNotBreakTheTimeline) {
  const auto s = make_synth(400, kPcrWrap - 2 * kPcrHz);  // wraps after 2 s
  const auto r = analyze(s.bytes);
  EXPECT_EQ(r.pcr_wraps, 1u);
  EXPECT_EQ(r.segments, 1u);
  EXPECT_NEAR(r.ts_bps, kTsRate, kTsRate * 0.001);
}

TEST(Bitrate, PcrJumpStartsNewSegmentAndRatesStayRight) {
  const auto s = make_synth(400, 0, {}, true, 200);
  const auto r = analyze(s.bytes);
  EXPECT_EQ(r.segments, 2u);
  EXPECT_EQ(r.pcr_discontinuities, 1u);
  EXPECT_NEAR(r.ts_bps, kTsRate, kTsRate * 0.001);
  expect_rate(r, 0x101, 1'000'000, "audio across the jump");
  EXPECT_NEAR(r.duration_s, 398 * 100 * 1504 / kTsRate, 1e-6);  // the interval across the jump is dropped
}

TEST(Bitrate, IsolatedCorruptPcrsAreRejectedAndTheRatesStayExact) {
  // A damaged capture: PCRs of a few packets are garbage (bit errors); the
  // timeline that the PCRs around them agree on goes on, as without them.
  const auto clean = analyze(make_synth(400).bytes);
  const auto s = make_synth(400, 0, {}, true, -1, {30, 31, 150, 333});
  const auto r = analyze(s.bytes);
  EXPECT_EQ(r.pcr_outliers, 4u);
  EXPECT_EQ(r.segments, 1u);
  EXPECT_EQ(r.pcr_discontinuities, 0u);
  EXPECT_NEAR(r.duration_s, clean.duration_s, 1e-9);
  EXPECT_NEAR(r.ts_bps, kTsRate, kTsRate * 0.001);
  expect_rate(r, 0x101, 1'000'000, "audio across the outliers");
  EXPECT_NEAR(r.find(0x100)->max_bps, clean.find(0x100)->max_bps, 1e-6 * clean.find(0x100)->max_bps);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings.back().find("4 PCR(s) on PID 0x0100 rejected as isolated outliers"), std::string::npos)
      << r.warnings.back();
}

TEST(Bitrate, APcrPidThatCarriesNoPcrGivesWayToThePidThatDoes) {
  // The muxer's rule (choose_pcr_pid): PCR_PID 0x1FFF, or one naming the
  // audio PID, which carries no PCR; the PCRs are on the video PID.
  for (const std::uint16_t declared : {std::uint16_t{0x1FFF}, std::uint16_t{0x101}}) {
    const auto r = analyze(make_synth(100, 0, {}, true, -1, {}, declared).bytes);
    EXPECT_EQ(r.time_base, TimeBase::Pcr);
    EXPECT_EQ(r.pcr_pid, 0x100);
    EXPECT_EQ(r.pcr_pid_reason, std::string("the PID of programme 1 with most PCRs (its PCR_PID ") +
                                    (declared == 0x1FFF ? "is 0x1FFF)" : "carries no PCR)"));
    EXPECT_NEAR(r.ts_bps, kTsRate, kTsRate * 0.001);
  }
}

TEST(Bitrate, SparsePcrIntervalsAreTimedPacketByPacket) {
  // A PCR every 2 s (133 periods of 15 ms): the motion PID sends 20 packets
  // per period in the first 1.2 s of each interval, none in the rest. Timed
  // by index, as the muxer's clock does, the busiest second is the burst
  // (2 Mbit/s); spread evenly over each 2 s interval it would be 1.2 Mbit/s.
  auto motion = [](std::size_t p) { return p % 133 < 80 ? 20 : 0; };
  const auto r = analyze(make_synth(800, 0, motion, true, -1, {}, 0x100, 133).bytes);
  EXPECT_EQ(r.segments, 1u);
  EXPECT_GT(r.pcr_intervals_over_100ms, 0u);
  EXPECT_NEAR(r.ts_bps, kTsRate, kTsRate * 0.001);
  const PidStats* m = r.find(0x102);
  ASSERT_NE(m, nullptr);
  EXPECT_NEAR(m->max_bps, 2'000'000, 2'000'000 * 0.03);
  EXPECT_NEAR(m->min_bps, 400'000, 400'000 * 0.05);  // 0.8 s quiet: a 1 s window holds 0.2 s of burst
  expect_rate(r, 0x101, 1'000'000, "audio");
}

TEST(Bitrate, NoPcrMeansNoRateUnlessOneIsAssumed) {
  const auto s = make_synth(100, 0, {}, false);
  auto r = analyze(s.bytes);
  EXPECT_EQ(r.time_base, TimeBase::None);
  EXPECT_EQ(r.ts_bps, 0.0);
  EXPECT_EQ(r.find(0x100)->avg_bps, 0.0);
  BitrateConfig cfg;
  cfg.assumed_ts_bps = kTsRate;
  r = analyze(s.bytes, cfg);
  EXPECT_EQ(r.time_base, TimeBase::AssumedRate);
  expect_rate(r, 0x100, 6'000'000, "video at the assumed rate");
}

TEST(Bitrate, TumblingWindowsReachTheSinkInOrder) {
  const auto s = make_synth(400);
  std::vector<WindowSample> got;
  analyze(s.bytes, {}, [&](const WindowSample& w) { got.push_back(w); });
  ASSERT_GE(got.size(), 6u);
  for (std::size_t i = 1; i < got.size(); ++i) EXPECT_DOUBLE_EQ(got[i].span.start_s, got[i - 1].span.end_s);
  EXPECT_NEAR(got[0].span.bps, kTsRate, kTsRate * 0.001);
}

TEST(BitrateCheck, ReportsWorstWindowAndAverageViolations) {
  const auto s = make_synth(400, 0, [](std::size_t p) { return p < 67 ? 20 : 0; });
  BitrateConfig cfg;
  cfg.budgets = {Budget{kNullPid, true, 1'000'000}};
  const auto r = analyze(s.bytes, cfg);
  auto v = check(r, Limits{cfg.budgets, false});
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].pid, 0x102);
  EXPECT_GT(v[0].measured_bps, 1'900'000);
  EXPECT_GT(v[0].windows_over, 0u);
  EXPECT_TRUE(check(r, Limits{cfg.budgets, true}).empty());  // the average holds
}

// A window position counts once, whichever of its two alignments is over: with
// every window over, windows_over was about twice the windows count.
TEST(BitrateCheck, EveryWindowOverCountsEachWindowOnce) {
  const auto s = make_synth(400, 0, [](std::size_t) { return 20; });
  BitrateConfig cfg;
  cfg.budgets = {Budget{kNullPid, true, 1'000}};
  const auto r = analyze(s.bytes, cfg);
  auto v = check(r, Limits{cfg.budgets, false});
  ASSERT_EQ(v.size(), 1u);
  ASSERT_GT(r.windows, 0u);
  EXPECT_EQ(v[0].windows_over, r.windows);
  EXPECT_TRUE(check(r, Limits{{Budget{0x101, false, 1'100'000}}, false}).empty());
}

TEST(BitrateCheck, ParsesBudgetsAndBudgetFiles) {
  EXPECT_EQ(*parse_budget("0x101=200k"), (Budget{0x101, false, 200'000}));
  EXPECT_EQ(*parse_budget("257=1.5M"), (Budget{257, false, 1'500'000}));
  EXPECT_EQ(*parse_budget("motion=64000"), (Budget{kNullPid, true, 64'000}));
  EXPECT_FALSE(parse_budget("0x2000=1k"));
  EXPECT_FALSE(parse_budget("0x100"));
  EXPECT_FALSE(parse_budget("0x100=fast"));
  auto f = parse_budget_file("# budgets\nmotion = 100k\n\n0x100=8M  # video\n");
  ASSERT_TRUE(f);
  EXPECT_EQ(f->size(), 2u);
  auto bad = parse_budget_file("motion=1k\nnonsense\n");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().where.line, 2u);
}

TEST(MotionCost, CountsPesAndTsOverhead) {
  std::vector<std::size_t> sizes(600, 400);  // the ts-carriage.md example: 60 fps x 400 B
  auto c = predict_motion_cost(sizes, 60);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->payload_bps, 192'000, 1e-6);
  EXPECT_NEAR(c->ts_bps, 270'720, 1e-6);       // 3 packets x 1504 bit x 60
  EXPECT_NEAR(c->peak_ts_bps, 298'000, 1e-6);  // 180 packets in any 1 s, + 10 %, in 400 bit/s units
  EXPECT_FALSE(predict_motion_cost(sizes, 0));
}

// The mean rates over the time the units cover, when the caller knows it: a
// 5-frame clip packed into two PES (frames 0-1 and 2-4 at 25 fps) lasts 0.2 s,
// where the span of the PES PTS plus the first one's spacing says 0.16 s.
TEST(MotionCost, MeanRatesOverTheGivenDuration) {
  const std::vector<UnitCost> units = {{300, 0}, {400, 7200}};  // 2 + 3 packets
  auto by_pts = predict_motion_cost(units);
  auto given = predict_motion_cost(units, 0.2);
  ASSERT_TRUE(by_pts && given);
  EXPECT_NEAR(by_pts->ts_bps, 5 * 1504 / 0.16, 1e-6);
  EXPECT_NEAR(given->ts_bps, 5 * 1504 / 0.2, 1e-6);
  EXPECT_NEAR(given->payload_bps, 700 * 8 / 0.2, 1e-6);
  EXPECT_EQ(given->peak_ts_bps, by_pts->peak_ts_bps);  // the 1 s peak does not depend on it
}

TEST(BitrateReal, CbrContributionFeedMatchesAnalyticCount) {
  const std::string path = shared_ts("libltntstools__demo.ts");
  if (path.empty()) GTEST_SKIP() << "shared data not present";
  auto bytes = *signts::core::read_file(path);
  // Independent figure: packets between the first and last PCR of the PCR PID over their distance.
  std::int64_t first = -1, last = -1, i_first = 0, i_last = 0;
  for (std::size_t i = 0; i + 188 <= bytes.size(); i += 188) {
    auto v = PacketView::parse(std::span<const std::uint8_t>(bytes).subspan(i, 188));
    if (!v || v->pid() != 0x31 || !v->pcr()) continue;
    if (first < 0) {
      first = v->pcr()->ticks;
      i_first = static_cast<std::int64_t>(i / 188);
    }
    last = v->pcr()->ticks;
    i_last = static_cast<std::int64_t>(i / 188);
  }
  const double analytic =
      static_cast<double>(i_last - i_first) * 1504.0 * kPcrHz / static_cast<double>(last - first);
  const auto r = analyze(bytes);
  EXPECT_EQ(r.pcr_pid, 0x31);
  EXPECT_NEAR(r.ts_bps, analytic, analytic * 1e-6);
  EXPECT_NEAR(r.ts_bps, 30e6, 30e6 * 0.001);  // SOURCES.md: CBR 30.00 Mb/s
  double sum = 0;
  for (const auto& p : r.pids) sum += p.avg_bps;
  EXPECT_NEAR(sum, r.ts_bps, r.ts_bps * 1e-9);
  EXPECT_EQ(r.find(0x1FFF)->kind, PidKind::Null);
}

TEST(BitrateReal, EveryRealFileGivesRatesThatAddUpOrSaysThereIsNoClock) {
  const auto files = shared_ts_files();
  if (files.empty()) GTEST_SKIP() << "shared data not present";
  for (const auto& f : files) {
    auto src = FileSource::open(f);
    ASSERT_TRUE(src);
    auto reader = PacketReader::open(**src);
    ASSERT_TRUE(reader) << f;
    auto r = analyze_bitrate(*reader, {});
    ASSERT_TRUE(r) << f;
    if (r->time_base == TimeBase::None) {
      EXPECT_EQ(r->ts_bps, 0.0) << f;
      continue;
    }
    double sum = 0;
    for (const auto& p : r->pids) sum += p.avg_bps;
    EXPECT_NEAR(sum, r->ts_bps, r->ts_bps * 1e-9) << f;
    EXPECT_GT(r->duration_s, 0.0) << f;
  }
}

// The one rate parser (options of mux and bitrate, budget files) knows k, M and G.
TEST(Bitrate, RateParserTakesKMAndGSuffixes) {
  EXPECT_EQ(signts::ts::parse_rate_text("64000").value(), 64000);
  EXPECT_EQ(signts::ts::parse_rate_text("200k").value(), 200e3);
  EXPECT_EQ(signts::ts::parse_rate_text("1.5M").value(), 1.5e6);
  EXPECT_EQ(signts::ts::parse_rate_text("1G").value(), 1e9);
  EXPECT_EQ(signts::ts::parse_rate_text("2g").value(), 2e9);
  EXPECT_FALSE(signts::ts::parse_rate_text("1T"));
  EXPECT_FALSE(signts::ts::parse_rate_text("-5k"));
  EXPECT_FALSE(signts::ts::parse_rate_text(""));
}

namespace {
// The report of feeding every packet alone (feed(): no fast path), to hold
// the block path (analyze_bitrate: BitrateAnalyzer::feed_block) against.
BitrateReport analyze_packet_by_packet(const std::vector<std::uint8_t>& bytes, WindowSink sink = {}) {
  BitrateAnalyzer a(BitrateConfig{}, std::move(sink));
  MemorySource src(bytes);
  auto reader = PacketReader::open(src);
  EXPECT_TRUE(reader);
  for (;;) {  // the reader's packets, resynchronised after a broken sync byte as in analyze_bitrate
    auto p = reader->next();
    EXPECT_TRUE(p);
    if (!p || *p == nullptr) break;
    a.feed((*p)->packet(), (*p)->index);
  }
  return a.report();
}

void expect_same_report(const BitrateReport& a, const BitrateReport& b, const std::string& what) {
  EXPECT_EQ(a.time_base, b.time_base) << what;
  EXPECT_EQ(a.pcr_pid, b.pcr_pid) << what;
  EXPECT_EQ(a.packets, b.packets) << what;
  EXPECT_EQ(a.duration_s, b.duration_s) << what;
  EXPECT_EQ(a.ts_bps, b.ts_bps) << what;
  EXPECT_EQ(a.pcr_count, b.pcr_count) << what;
  EXPECT_EQ(a.pcr_discontinuities, b.pcr_discontinuities) << what;
  EXPECT_EQ(a.pcr_outliers, b.pcr_outliers) << what;
  EXPECT_EQ(a.segments, b.segments) << what;
  EXPECT_EQ(a.windows, b.windows) << what;
  EXPECT_EQ(a.pcr_intervals, b.pcr_intervals) << what;
  ASSERT_EQ(a.pids.size(), b.pids.size()) << what;
  for (std::size_t i = 0; i < a.pids.size(); ++i) {
    const PidStats &p = a.pids[i], &q = b.pids[i];
    const std::string pid = what + ", PID " + std::to_string(p.pid);
    EXPECT_EQ(p.pid, q.pid) << pid;
    EXPECT_EQ(p.kind, q.kind) << pid;
    EXPECT_EQ(p.packets, q.packets) << pid;
    EXPECT_EQ(p.timed_packets, q.timed_packets) << pid;
    EXPECT_EQ(p.cc_errors, q.cc_errors) << pid;
    EXPECT_EQ(p.pcr_count, q.pcr_count) << pid;
    EXPECT_EQ(p.avg_bps, q.avg_bps) << pid;
    EXPECT_EQ(p.min_bps, q.min_bps) << pid;
    EXPECT_EQ(p.max_bps, q.max_bps) << pid;
    EXPECT_EQ(p.max_window.first_packet, q.max_window.first_packet) << pid;
  }
}

// Damage a stream as a bad link does: drop, repeat, flip the adaptation
// field control, turn a packet into another PID, break the sync byte.
std::vector<std::uint8_t> damage(const std::vector<std::uint8_t>& in, unsigned seed) {
  std::vector<std::uint8_t> out;
  std::uint32_t x = seed;
  const auto next = [&x] { return x = x * 1664525u + 1013904223u; };
  for (std::size_t i = 0; i + kPacketSize <= in.size(); i += kPacketSize) {
    std::vector<std::uint8_t> pk(in.begin() + static_cast<std::ptrdiff_t>(i),
                                 in.begin() + static_cast<std::ptrdiff_t>(i + kPacketSize));
    const std::uint32_t r = (next() >> 8) % 1000;
    if (r < 10) continue;
    if (r < 20) out.insert(out.end(), pk.begin(), pk.end());
    if (r >= 20 && r < 30) pk[3] ^= 0x20;
    if (r >= 30 && r < 35) pk[2] ^= 0x05;
    if (r >= 35 && r < 38) pk[0] = 0x48;
    out.insert(out.end(), pk.begin(), pk.end());
  }
  return out;
}
}  // namespace

// analyze_bitrate reads blocks and takes most packets through a fused loop
// (BitrateAnalyzer::feed_block); the report must be the one of the full path
// for every packet, on clean and damaged streams, with jumps and bad PCRs.
TEST(Bitrate, BlockFastPathGivesTheReportOfThePacketByPacketPath) {
  std::vector<std::pair<std::string, std::vector<std::uint8_t>>> cases;
  cases.emplace_back("clean", make_synth(400).bytes);
  cases.emplace_back("PCR jump, corrupt PCRs", make_synth(400, 0, {}, true, 150, {40, 41, 300}).bytes);
  cases.emplace_back("sparse PCRs", make_synth(400, 0, {}, true, -1, {}, 0x100, 30).bytes);
  cases.emplace_back("no PCR", make_synth(100, 0, {}, false).bytes);
  for (unsigned seed : {1u, 2u, 3u})
    cases.emplace_back("damaged " + std::to_string(seed), damage(make_synth(400).bytes, seed));
  if (const std::string path = shared_ts("libltntstools__demo.ts"); !path.empty()) {
    cases.emplace_back("libltntstools__demo.ts", *signts::core::read_file(path));
    cases.emplace_back("libltntstools__demo.ts damaged", damage(cases.back().second, 9));
  }
  for (const auto& [what, bytes] : cases) {
    std::vector<std::uint64_t> block_windows, packet_windows;
    const BitrateReport block =
        analyze(bytes, {}, [&](const WindowSample& w) { block_windows.push_back(w.span.first_packet); });
    const BitrateReport packet = analyze_packet_by_packet(
        bytes, [&](const WindowSample& w) { packet_windows.push_back(w.span.first_packet); });
    expect_same_report(block, packet, what);
    EXPECT_EQ(block_windows, packet_windows) << what;
  }
  // The damage reaches the continuity check, so the fast path's fallbacks run.
  EXPECT_GT(analyze(cases[4].second).find(0x100)->cc_errors, 0u);
}
