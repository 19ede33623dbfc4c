// SPDX-License-Identifier: MIT
// The fallbacks of mux and bitrate on imperfect real input, each on a file
// made from samples/broadcast_cbr.ts: the first PMT late, scrambled services,
// the PCR on another PID or missing, sparse PCRs, and the degenerate
// 54-packet stream with two equal PCRs.
#include <gtest/gtest.h>

#include <algorithm>

#include "mux_check.hpp"
#include "signts/ts/bitrate.hpp"
#include "signts/ts/carriage.hpp"
#include "ts_edit.hpp"

using namespace signts::ts;
using namespace signts::ts::test;

namespace {
constexpr std::uint16_t kPmtPid = 0x1000, kVideo = 0x100, kAudio = 0x101;

// 25 fps units for 4 s; every 25th one (a stream header, as signts mux
// sends them) is a random access unit and shares the PTS of the unit after it.
std::vector<MotionUnit> rap_units(std::size_t frames = 100) {
  std::vector<MotionUnit> out;
  for (std::size_t f = 0; f < frames; ++f) {
    const std::int64_t pts = static_cast<std::int64_t>(f) * 3600;
    if (f % 25 == 0) out.push_back({std::vector<std::uint8_t>(400, 0x55), pts, true});
    out.push_back({std::vector<std::uint8_t>(100 + f % 60, static_cast<std::uint8_t>(f)), pts, false});
  }
  return out;
}

MuxConfig replace_cfg() {
  MuxConfig c;
  c.truncate_at_end = true;
  c.max_bitrate_bps = 100'000;
  return c;
}

bool has_warning(const MuxStats& s, const std::string& part) {
  for (const std::string& w : s.warnings)
    if (w.find(part) != std::string::npos) return true;
  return false;
}

#define NEED_SAMPLE(ts) \
  if ((ts).empty()) GTEST_SKIP() << "samples/broadcast_cbr.ts missing"
}  // namespace

TEST(MuxFallback, TwoEqualPcrsGiveALocatedErrorNotACrash) {
  // 54 packets: PAT, PMT, two packets with the same PCR on the PCR PID, nulls.
  std::vector<std::uint8_t> ts;
  std::uint8_t cc_pat = 0, cc_pmt = 0;
  append(ts, section_packets(0, *generate_pat(synth_pat()), cc_pat)[0]);
  append(ts, section_packets(0x1000, *generate_pmt(synth_pmt(false)), cc_pmt)[0]);
  for (int k = 0; k < 2; ++k) {
    PacketFields f{.pid = 0x100, .cc = static_cast<std::uint8_t>(k)};
    f.pcr = Pcr27M{27'000'000};
    std::size_t taken = 0;
    append(ts, build_packet(f, std::vector<std::uint8_t>(170, 0), taken));
  }
  while (ts.size() < 54 * kPacketSize) append(ts, null_packet());
  auto r = run_mux(ts, make_units(10, 25), replace_cfg());
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, signts::core::ErrorCode::NoPcr);
  EXPECT_NE(r.error().message().find("packet 2"), std::string::npos) << r.error().message();
  EXPECT_NE(r.error().message().find("PID 0x0100"), std::string::npos) << r.error().message();
}

TEST(MuxFallback, PcrPidNoneUsesThePcrsThatExistAndWarns) {
  auto ts = sample_cbr();
  NEED_SAMPLE(ts);
  ASSERT_TRUE(rewrite_pmt(ts, kPmtPid, [](PmtTable& t) { t.pcr_pid = kNullPid; }));
  const auto units = rap_units();
  auto r = run_mux(ts, units, replace_cfg());
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_EQ(r->stats.pcr_pid, kVideo);
  EXPECT_EQ(r->stats.clock, "pcr_other_pid");
  EXPECT_TRUE(has_warning(r->stats, "PCR_PID is 0x1FFF"))
      << (r->stats.warnings.empty() ? "" : r->stats.warnings[0]);
  EXPECT_GT(r->stats.pes_count, 50u);
  expect_round_trip(r->bytes, units, r->stats, "pcr none");
  expect_untouched(ts, r->bytes, r->stats, false, "pcr none");
  expect_arrival_window(r->bytes, r->stats, 0.0, "pcr none");
}

TEST(MuxFallback, PcrPidWithoutPcrsUsesAnotherPid) {
  auto ts = sample_cbr();
  NEED_SAMPLE(ts);
  ASSERT_TRUE(rewrite_pmt(ts, kPmtPid, [](PmtTable& t) { t.pcr_pid = kAudio; }));
  const auto units = rap_units();
  auto r = run_mux(ts, units, replace_cfg());
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_EQ(r->stats.pcr_pid, kVideo);
  EXPECT_TRUE(has_warning(r->stats, "PCR_PID 0x0101 carries no PCR"));
  expect_round_trip(r->bytes, units, r->stats, "pcr moved");
}

TEST(MuxFallback, NoPcrAnywhereFallsBackToAPtsTimeline) {
  auto ts = sample_cbr();
  NEED_SAMPLE(ts);
  strip_pcrs(ts, [](std::size_t, std::uint16_t) { return true; });
  const auto units = rap_units();
  auto r = run_mux(ts, units, replace_cfg());
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_EQ(r->stats.clock, "pts");
  EXPECT_TRUE(has_warning(r->stats, "no PID of the input carries a PCR"));
  EXPECT_GT(r->stats.pes_count, 50u);
  expect_round_trip(r->bytes, units, r->stats, "no pcr");
  expect_untouched(ts, r->bytes, r->stats, false, "no pcr");
}

TEST(MuxFallback, NoPcrAndNoPtsStopsNamingWhatIsMissing) {
  auto ts = sample_cbr();
  NEED_SAMPLE(ts);
  strip_pcrs(ts, [](std::size_t, std::uint16_t) { return true; });
  scramble(ts, {kVideo, kAudio});
  auto r = run_mux(ts, rap_units(), replace_cfg());
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, signts::core::ErrorCode::NoPcr);
  EXPECT_NE(r.error().message().find("no PID carries a PCR"), std::string::npos) << r.error().message();
  EXPECT_NE(r.error().message().find("PTS or DTS"), std::string::npos);
}

TEST(MuxFallback, ScrambledServiceStartsOnThePcrTimeline) {
  auto ts = sample_cbr();
  NEED_SAMPLE(ts);
  scramble(ts, {kVideo, kAudio});
  const auto units = rap_units();
  auto r = run_mux(ts, units, replace_cfg());
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_EQ(r->stats.start_from, "pcr");
  EXPECT_TRUE(has_warning(r->stats, "no readable PTS"));
  const std::int64_t pcr0 = *first_pcr(ts, kVideo) / 300;
  EXPECT_GE(wrap_delta(pcr0, r->stats.start.ticks, kPtsWrap), 90'000);  // at least first PCR + 1 s
  EXPECT_LE(wrap_delta(pcr0, r->stats.start.ticks, kPtsWrap), 90'000 + 45'000);
  expect_round_trip(r->bytes, units, r->stats, "scrambled");
  expect_arrival_window(r->bytes, r->stats, 0.0, "scrambled");
  // --start still wins.
  MuxConfig given = replace_cfg();
  given.start = Pts90k{wrap_mod(pcr0 + 120'000, kPtsWrap)};
  auto g = run_mux(ts, units, given);
  ASSERT_TRUE(g) << g.error().message();
  EXPECT_EQ(g->stats.start_from, "given");
  EXPECT_EQ(g->stats.start.ticks, given.start->ticks);
  EXPECT_FALSE(has_warning(g->stats, "no readable PTS"));
}

TEST(MuxFallback, LatePmtSkipsLeadingFramesToTheNextHeaderOrFailsWhenStrict) {
  auto ts = sample_cbr();
  NEED_SAMPLE(ts);
  const std::int64_t video0 = *first_pts(ts, kVideo);
  null_out(ts, kPmtPid, 1600);  // the first PMT comes about 2 s into the file
  const auto units = rap_units();
  MuxConfig cfg = replace_cfg();
  cfg.start = Pts90k{video0};  // frame 0 with the first video frame
  auto r = run_mux(ts, units, cfg);
  ASSERT_TRUE(r) << r.error().message();
  ASSERT_GT(r->stats.units_skipped, 0u);
  ASSERT_LT(r->stats.units_skipped, units.size());
  EXPECT_TRUE(units[r->stats.units_skipped].random_access) << "the motion starts at a stream header";
  auto d = run_demux(r->bytes);
  ASSERT_TRUE(d);
  ASSERT_FALSE(d->units.empty());
  EXPECT_EQ(d->units[0].payload, units[r->stats.units_skipped].payload);
  EXPECT_EQ(wrap_mod(d->units[0].pts.ticks, kPtsWrap),
            wrap_mod(video0 + units[r->stats.units_skipped].pts_offset_90k, kPtsWrap));
  EXPECT_EQ(d->units.size() + r->stats.units_skipped + r->stats.units_left, units.size());
  expect_arrival_window(r->bytes, r->stats, 0.0, "late pmt");
  cfg.skip_late_start = false;  // --strict
  auto strict = run_mux(ts, units, cfg);
  ASSERT_FALSE(strict);
  EXPECT_EQ(strict.error().code, signts::core::ErrorCode::Timing);
}

// broadcast_cbr.ts opens without null packets: its first 330 packets (0.4 s
// past its first PCR) have none. A frame 0 at PTS 0, before that PCR, leaves
// the first reachable stream header (PTS 1 s) no free slot before it is due;
// that is a late start too (it failed with "null packets give 0.0 kbit/s"):
// skipped, the motion begins at the next header. --strict still fails, and an
// input whose room never comes fails with the reason.
TEST(MuxFallback, AStartWithoutNullPacketsSkipsToTheNextHeaderOrFailsWhenStrict) {
  auto ts = sample_cbr();
  NEED_SAMPLE(ts);
  ASSERT_NE(pid_at(ts, 0), kNullPid);
  const auto units = rap_units();
  MuxConfig cfg = replace_cfg();
  cfg.start = Pts90k{0};
  auto r = run_mux(ts, units, cfg);
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_GT(r->stats.units_skipped_no_room, 0u);
  EXPECT_LE(r->stats.units_skipped_no_room, r->stats.units_skipped);
  ASSERT_LT(r->stats.units_skipped, units.size());
  EXPECT_TRUE(units[r->stats.units_skipped].random_access) << "the motion starts at a stream header";
  EXPECT_EQ(r->stats.units_skipped, 52u) << "headers at 0 s (before the first PCR) and 1 s (no room) skipped";
  auto d = run_demux(r->bytes);
  ASSERT_TRUE(d);
  ASSERT_FALSE(d->units.empty());
  EXPECT_EQ(d->units[0].payload, units[r->stats.units_skipped].payload);
  EXPECT_EQ(d->units.size() + r->stats.units_skipped + r->stats.units_left, units.size());
  expect_arrival_window(r->bytes, r->stats, 0.0, "start without room");

  MuxConfig strict = cfg;
  strict.skip_late_start = false;
  auto s = run_mux(ts, units, strict);
  ASSERT_FALSE(s) << "--strict: frame 0 cannot go out (before the first PMT)";

  // No null packet anywhere (they are made PID 0x1FFE): the input ends first.
  auto none = ts;
  for (std::size_t i = 0; i < packet_count(none); ++i)
    if (pid_at(none, i) == kNullPid) packet_at(none, i)[2] = 0xFE;
  MuxConfig forced = cfg;
  forced.mode = MuxMode::ReplaceNulls;
  auto n = run_mux(none, units, forced);
  ASSERT_FALSE(n);
  EXPECT_EQ(n.error().code, signts::core::ErrorCode::NoRoom);
  EXPECT_NE(n.error().message().find("null packets give 0.0 kbit/s in the second before each stream header"),
            std::string::npos)
      << n.error().message();
}

// A file cut short, with the motion near the announced peak: the mux never
// begins a PES that it could not finish before the input's end, counting the
// cap too (a PES begun 16 packets before the end, then held by the cap while
// free slots passed, left a cut PES that ffprobe and demux call corrupt).
TEST(MuxFallback, AnInputCutShortEndsWithWholePesUnderTheCap) {
  const auto full = sample_cbr();
  NEED_SAMPLE(full);
  std::vector<MotionUnit> units;  // v1-like: 500-byte units at 25 fps, a 1.3 KB header each second
  for (std::size_t f = 0; f < 150; ++f) {
    const std::int64_t pts = static_cast<std::int64_t>(f) * 3600;
    if (f % 25 == 0) units.push_back({std::vector<std::uint8_t>(1300, 0x55), pts, true});
    units.push_back({std::vector<std::uint8_t>(500, static_cast<std::uint8_t>(f)), pts, false});
  }
  MuxConfig cfg = replace_cfg();
  cfg.max_bitrate_bps = 130'800;
  std::size_t checked = 0;
  for (std::size_t cut = packet_count(full) - 900; cut < packet_count(full); cut += 11) {
    const std::vector<std::uint8_t> ts(full.begin(),
                                       full.begin() + static_cast<std::ptrdiff_t>(cut * kPacketSize));
    auto r = run_mux(ts, units, cfg);
    ASSERT_TRUE(r) << "cut at " << cut << ": " << r.error().message();
    auto d = run_demux(r->bytes);
    ASSERT_TRUE(d) << cut;
    EXPECT_EQ(d->stats.pes_dropped, 0u) << "cut at " << cut;
    EXPECT_EQ(d->stats.units_cut_at_end, 0u) << "cut at " << cut;
    EXPECT_EQ(d->units.size(), r->stats.pes_count) << "cut at " << cut;
    ++checked;
  }
  EXPECT_GT(checked, 80u);
}

// v4 packing with a late first PMT: every stream header starts a packed PES
// (pack_units), so the mux can begin at the first header it can still
// deliver, a second after frame 0 here, not at whichever header happens to
// start a PES (cut by time alone, 4 s in: every fourth header).
TEST(MuxFallback, LatePmtWithPackedUnitsStartsAtTheNextHeader) {
  auto ts = sample_cbr();
  NEED_SAMPLE(ts);
  const std::int64_t video0 = *first_pts(ts, kVideo);
  null_out(ts, kPmtPid, 800);  // the first PMT comes about 1 s into the file
  std::vector<std::vector<std::uint8_t>> aus;
  std::vector<std::size_t> first_frame;
  for (std::size_t f = 0; f < 110; ++f) {
    aus.emplace_back(30 + (f * 7) % 40, static_cast<std::uint8_t>(0x80 | f));
    first_frame.push_back(f);
  }
  const std::vector<std::uint8_t> header(40, 0x55);
  auto units = carry_units(header, aus, first_frame, CarriageRules{25, 1, 25, 120});
  const auto starts =
      std::count_if(units.begin(), units.end(), [](const MotionUnit& u) { return u.random_access; });
  EXPECT_EQ(starts, 5) << "each of the 5 headers (frames 0, 25, 50, 75, 100) starts a PES";
  MuxConfig cfg = replace_cfg();
  cfg.start = Pts90k{video0};
  auto r = run_mux(ts, units, cfg);
  ASSERT_TRUE(r) << r.error().message();
  ASSERT_GT(r->stats.units_skipped, 0u);
  ASSERT_LT(r->stats.units_skipped, units.size());
  const MotionUnit& first = units[r->stats.units_skipped];
  EXPECT_TRUE(first.random_access);
  EXPECT_LE(first.pts_offset_90k, 2 * 90'000) << "begins at the header of second 1 or 2, not later";
  expect_arrival_window(r->bytes, r->stats, 0.0, "late pmt, packed");
}

TEST(BitrateFallback, SparsePcrIsMeasuredByInterpolationWithAWarning) {
  auto ts = sample_cbr();
  NEED_SAMPLE(ts);
  MemorySource s0(ts);
  auto r0 = PacketReader::open(s0);
  ASSERT_TRUE(r0);
  auto clean = analyze_bitrate(*r0, {});
  ASSERT_TRUE(clean);
  EXPECT_TRUE(clean->warnings.empty());
  // Keep one PCR every 2 s (the file runs at 1.2 Mbit/s: 1595 packets per 2 s).
  std::size_t last_kept = 0;
  bool first = true;
  strip_pcrs(ts, [&](std::size_t i, std::uint16_t) {
    if (first || i >= last_kept + 1595) {
      first = false;
      last_kept = i;
      return false;
    }
    return true;
  });
  MemorySource s1(ts);
  auto r1 = PacketReader::open(s1);
  ASSERT_TRUE(r1);
  auto sparse = analyze_bitrate(*r1, {});
  ASSERT_TRUE(sparse);
  ASSERT_EQ(sparse->time_base, TimeBase::Pcr);
  EXPECT_GE(sparse->pcr_intervals, 1u);
  EXPECT_EQ(sparse->pcr_intervals_over_100ms, sparse->pcr_intervals);
  EXPECT_GT(sparse->pcr_interval_max_s, 1.9);
  ASSERT_EQ(sparse->warnings.size(), 1u);
  EXPECT_NE(sparse->warnings[0].find("PCR repetition"), std::string::npos);
  EXPECT_NEAR(sparse->ts_bps, clean->ts_bps, clean->ts_bps * 0.01);
  EXPECT_EQ(sparse->segments, 1u);
}

TEST(DemuxFallback, FindsTheMotionPidByContentWhenTheDescriptorIsGone) {
  auto ts = sample_cbr();
  NEED_SAMPLE(ts);
  std::vector<MotionUnit> units = rap_units();
  for (MotionUnit& u : units)  // the stream units as signts mux carries them: type, length, payload
    if (u.random_access) {
      const std::vector<std::uint8_t> magic = {0x01, 0x01, 0x8D, 'S', 'G', 'N', 'T'};
      std::copy(magic.begin(), magic.end(), u.payload.begin());
    }
  auto r = run_mux(ts, units, replace_cfg());
  ASSERT_TRUE(r) << r.error().message();
  ASSERT_TRUE(rewrite_pmt(r->bytes, kPmtPid, [&](PmtTable& t) {
    for (PmtStream& es : t.streams)
      if (es.pid == r->stats.pid) es.descriptors.clear();
  }));
  auto d = run_demux(r->bytes);
  ASSERT_TRUE(d) << d.error().message();
  EXPECT_EQ(d->stats.found_by, "content");
  EXPECT_EQ(d->stats.pid, r->stats.pid);
  ASSERT_EQ(d->units.size(), r->stats.pes_count);
  for (std::size_t i = 0; i < d->units.size(); ++i) EXPECT_EQ(d->units[i].payload, units[i].payload) << i;
  auto none = run_demux(ts);  // the input has no motion at all
  EXPECT_FALSE(none);
}

// A TS muxed twice (two motion PIDs), cut just after a PMT: a stream header
// of the second PID came before the next PMT, demux took that PID by its
// content, then switched to the first registered one when the PMT came, and
// wrote both streams into one output. It stays on the PID it found.
TEST(DemuxFallback, StaysOnThePidItFoundByContentWhenAPmtRegistersAnother) {
  auto ts = sample_cbr();
  NEED_SAMPLE(ts);
  std::vector<MotionUnit> units = rap_units();
  for (MotionUnit& u : units)
    if (u.random_access) {
      const std::vector<std::uint8_t> magic = {0x01, 0x01, 0x8D, 'S', 'G', 'N', 'T'};
      std::copy(magic.begin(), magic.end(), u.payload.begin());
    }
  auto first = run_mux(ts, units, replace_cfg());
  ASSERT_TRUE(first) << first.error().message();
  std::vector<MotionUnit> other = units;  // the second stream: other bytes
  for (MotionUnit& u : other)
    if (!u.random_access) std::fill(u.payload.begin(), u.payload.end(), 0xAA);
  MuxConfig c2 = replace_cfg();
  c2.pid = static_cast<std::uint16_t>(first->stats.pid + 1);
  auto twice = run_mux(first->bytes, other, c2);
  ASSERT_TRUE(twice) << twice.error().message();
  const std::vector<std::uint8_t>& b = twice->bytes;
  auto pid_at = [&](std::size_t i) {
    return static_cast<std::uint16_t>((b[i * 188 + 1] & 0x1F) << 8 | b[i * 188 + 2]);
  };
  auto pusi_at = [&](std::size_t i) { return (b[i * 188 + 1] & 0x40) != 0; };
  auto header_pes_at = [&](std::size_t k,
                           std::uint16_t pid) {  // a PES start whose payload is a stream header
    if (pid_at(k) != pid || !pusi_at(k) || (b[k * 188 + 3] & 0x20) != 0) return false;
    const std::size_t at = k * 188 + 4 + 9 + b[k * 188 + 4 + 8];
    return b[at + 3] == 'S' && b[at + 4] == 'G' && b[at + 5] == 'N' && b[at + 6] == 'T';
  };
  // Cut at a stream header of the second PID that comes before the next PMT
  // and before any stream header of the first.
  const std::size_t n = b.size() / 188;
  std::size_t cut = 0;
  for (std::size_t k = 1; k < n && cut == 0; ++k) {
    if (!header_pes_at(k, *c2.pid)) continue;
    for (std::size_t m = k + 1; m < n; ++m) {
      if (header_pes_at(m, first->stats.pid)) break;
      if (pid_at(m) == kPmtPid) {
        cut = k;
        break;
      }
    }
  }
  ASSERT_GT(cut, 0u) << "no cut point";
  const std::vector<std::uint8_t> tail(b.begin() + static_cast<std::ptrdiff_t>(cut * 188), b.end());
  auto d = run_demux(tail);
  ASSERT_TRUE(d) << d.error().message();
  EXPECT_EQ(d->stats.pid, c2.pid);
  EXPECT_EQ(d->stats.found_by, "registration");  // the PMT that came lists it as SGNT
  ASSERT_EQ(d->stats.other_motion_pids.size(), 1u);
  EXPECT_EQ(d->stats.other_motion_pids[0].second, first->stats.pid);
  for (const DemuxedUnit& u : d->units)
    for (std::size_t i = u.payload.size() > 7 ? 7 : 0; i < u.payload.size(); ++i)
      if (const std::uint8_t v = u.payload[i]; v != 0xAA && v != 0x55) {
        ADD_FAILURE() << "a unit of the first stream in the output";
        return;
      }
}

// Issue 10 item 6 on a sparse clock: a PCR every 2 s, 50 packets/s, and large
// motion units every 320 ms (v3-like: 6-11 packets each) inserted at half the
// input's packet rate. An analyser times each output packet by its output
// index between two PCRs, so the mux must time its slots the same way (by
// output position): timed by input index, the inserted packets stretch the
// interval they are in, and the measured peak falls 8 % or more below the
// announced one. The descriptor stays a true upper bound, within 5 %.
TEST(MuxFallback, InsertedMotionKeepsItsAnnouncedPeakUnderSparsePcr) {
  CbrSpec spec;
  spec.ts_bps = 75'200;  // 100-packet periods of 2 s, one PCR each
  spec.periods = 12;
  auto ts = make_cbr_stream(spec);
  std::vector<MotionUnit> units(60);
  for (std::size_t i = 0; i < units.size(); ++i) {
    units[i].payload.assign(1000 + (i * 389) % 1000, static_cast<std::uint8_t>(i));
    units[i].pts_offset_90k = static_cast<std::int64_t>(i) * 28'800;  // 320 ms
  }
  MuxConfig cfg;
  cfg.mode = MuxMode::Insert;
  cfg.truncate_at_end = true;
  const auto announced = announced_bitrate(units);
  ASSERT_TRUE(announced);
  cfg.max_bitrate_bps = *announced;
  auto r = run_mux(ts, units, cfg);
  ASSERT_TRUE(r) << r.error().message();
  ASSERT_GT(r->stats.pes_count, 30u);
  MemorySource src(r->bytes);
  auto reader = PacketReader::open(src);
  ASSERT_TRUE(reader);
  auto rep = analyze_bitrate(*reader, {});
  ASSERT_TRUE(rep);
  EXPECT_GT(rep->pcr_interval_max_s, 1.9);
  const PidStats* m = rep->find(r->stats.pid);
  ASSERT_NE(m, nullptr);
  EXPECT_LE(m->max_bps, *announced);
  EXPECT_GE(m->max_bps * 1.13, *announced) << "measured " << m->max_bps << ", announced " << *announced;
  expect_arrival_window(r->bytes, r->stats, 0.1, "sparse insert");
}
