// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <algorithm>

#include "mux_check.hpp"
#include "signts/ts/carriage.hpp"

using namespace signts::ts;
using namespace signts::ts::test;
using signts::core::ErrorCode;

namespace {
const std::vector<std::uint8_t>& cbr() {
  static const auto s = make_cbr_stream(CbrSpec{});  // 10 Mbit/s, 3 s, 28 % nulls
  return s;
}
}  // namespace

TEST(Mux, RoundTripGivesBackTheSameUnitsAndPts) {
  const auto units = make_units(50, 25);
  auto r = run_mux(cbr(), units, MuxConfig{});
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_EQ(r->stats.pes_count, 50u);
  EXPECT_EQ(r->stats.pid, 0x0102);  // 0x100/0x101 taken, first free
  EXPECT_EQ(r->stats.program, 1);
  EXPECT_EQ(r->stats.pmt_pid, 0x1000);
  expect_round_trip(r->bytes, units, r->stats, "synthetic");
}

TEST(Mux, LeavesEveryOtherPacketByteIdenticalAtItsIndex) {
  auto r = run_mux(cbr(), make_units(50, 25), MuxConfig{});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->stats.packets_out, r->stats.packets_in);
  expect_untouched(cbr(), r->bytes, r->stats, false, "synthetic");
}

TEST(Mux, NewPmtHasVersionPlusOneOurStreamAndGoesOutFirst) {
  MuxConfig cfg;
  cfg.max_bitrate_bps = 200'000;
  auto r = run_mux(cbr(), make_units(50, 25), cfg);
  ASSERT_TRUE(r);
  expect_new_pmt(r->bytes, r->stats, 4, "synthetic");
  auto v = PacketView::parse(std::span<const std::uint8_t>(r->bytes).subspan(188, 188));  // PMT of period 0
  std::vector<std::uint8_t> sec(v->payload().begin() + 1, v->payload().end());
  sec.resize(3 + section_length_field(sec));
  auto pmt = decode_pmt(sec);
  ASSERT_TRUE(pmt);
  EXPECT_EQ(pmt->version, 5);
  EXPECT_EQ(max_bitrate_bps(pmt->find_stream(0x102)->descriptors), 200'000);
}

TEST(Mux, PmtVersionWrapsFrom31To0) {
  CbrSpec spec;
  spec.pmt_version = 31;
  spec.periods = 100;
  auto r = run_mux(make_cbr_stream(spec), make_units(10, 25), MuxConfig{});
  ASSERT_TRUE(r);
  expect_new_pmt(r->bytes, r->stats, 31, "version 31");
}

TEST(Mux, EveryPesArrivesWithinOneSecondBeforeItsPts) {
  auto r = run_mux(cbr(), make_units(50, 25), MuxConfig{});
  ASSERT_TRUE(r);
  EXPECT_GE(r->stats.min_margin_s, 0.0);
  EXPECT_LE(r->stats.max_lead_s, 1.0);
  expect_arrival_window(r->bytes, r->stats, 0.0, "synthetic");
}

TEST(Mux, OutputIsDeterministic) {
  const auto units = make_units(50, 25);
  auto a = run_mux(cbr(), units, MuxConfig{});
  auto b = run_mux(cbr(), units, MuxConfig{});
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->bytes, b->bytes);
}

TEST(Mux, SaysNoRoomWithNeededAndAvailableRates) {
  CbrSpec spec;
  spec.null_per_period = 1;                     // 100 kbit/s of nulls
  const auto units = make_units(60, 25, 2000);  // ~ 400 kbit/s
  auto r = run_mux(make_cbr_stream(spec), units, MuxConfig{});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::NoRoom);
  EXPECT_NE(r.error().detail.find("kbit/s"), std::string::npos) << r.error().detail;
}

TEST(Mux, InsertModeAddsPacketsAndKeepsTheRestInOrder) {
  CbrSpec spec;
  spec.null_per_period = 0;
  const auto in = make_cbr_stream(spec);
  const auto units = make_units(50, 25);
  MuxConfig cfg;
  cfg.mode = MuxMode::Insert;
  auto r = run_mux(in, units, cfg);
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_EQ(r->stats.packets_out, r->stats.packets_in + r->stats.motion_packets);
  expect_untouched(in, r->bytes, r->stats, true, "insert");
  expect_round_trip(r->bytes, units, r->stats, "insert");
  expect_arrival_window(r->bytes, r->stats, 0.05, "insert");
}

// MuxMode::Auto (what `signts mux` uses for a file or pipe): null packets are
// replaced where the input has them, and a variable-rate input (no null packet
// in its first second) gets the motion inserted, with a warning; each gives
// the bytes of the mode it chose. A period of the synthetic stream is 15 ms.
TEST(Mux, AutoModeReplacesNullsOrInsertsWhereThereAreNone) {
  const auto units = make_units(50, 25);
  MuxConfig replace, insert, autom;
  insert.mode = MuxMode::Insert;
  autom.mode = MuxMode::Auto;
  struct Case {
    std::size_t nulls_from_period;
    int null_per_period;
    bool inserts;
  };
  for (const Case c : {Case{0, 28, false}, Case{33, 28, false}, Case{0, 0, true}, Case{80, 28, true}}) {
    CbrSpec spec;
    spec.null_per_period = c.null_per_period;
    spec.nulls_from_period = c.nulls_from_period;  // 33: 0.5 s, 80: 1.2 s
    const auto in = make_cbr_stream(spec);
    const std::string what = "nulls from period " + std::to_string(c.nulls_from_period) + ", " +
                             std::to_string(c.null_per_period) + " a period";
    // Motion from 2 s into the stream (PCR 1 s at its start), so that nulls
    // from 0.5 s on can carry it.
    for (MuxConfig* m : {&replace, &insert, &autom}) m->start = Pts90k{3 * 90000};
    auto a = run_mux(in, units, autom);
    auto want = run_mux(in, units, c.inserts ? insert : replace);
    ASSERT_TRUE(a) << what << ": " << a.error().message();
    ASSERT_TRUE(want) << what << ": " << want.error().message();
    EXPECT_EQ(a->bytes, want->bytes) << what;
    EXPECT_EQ(a->stats.mode, c.inserts ? "insert" : "replace_nulls") << what;
    const bool warned =
        std::any_of(a->stats.warnings.begin(), a->stats.warnings.end(),
                    [](const std::string& w) { return w.find("variable-rate") != std::string::npos; });
    EXPECT_EQ(warned, c.inserts) << what;
    if (c.inserts) {
      EXPECT_EQ(a->stats.nulls_replaced, 0u) << what;
    } else {
      EXPECT_GT(a->stats.nulls_replaced, 0u) << what;
    }
    expect_round_trip(a->bytes, units, a->stats, what);
  }
}

// Decision 0020 addendum: with a rate announced (max_bitrate_bps, as signts mux
// and signts.mux set it), Auto weighs the nulls of the input's first second
// against it: 1 null a period (about 99 kbit/s) is too few for 200 kbit/s and
// Auto inserts, with a warning; 28 a period (2.8 Mbit/s) are replaced.
// --replace-motion takes out only what can be a motion stream: a PMT entry
// registered 'SGNT' on a reserved PID (the PAT's), the PMT's own PID or the
// null PID is left alone (nothing to take out: a warning), and the PAT, the
// PMT and the null packets stay what they are.
TEST(Mux, ReplaceMotionLeavesAnEntryOnAReservedPidAlone) {
  const auto units = make_units(50, 25);
  MuxConfig cfg;
  cfg.start = Pts90k{3 * 90000};
  cfg.replace_motion = true;
  for (const std::uint16_t pid : {std::uint16_t{0x0000}, std::uint16_t{0x1000}, std::uint16_t{0x1FFF}}) {
    CbrSpec spec;
    spec.motion_entry_pid = pid;
    const auto in = make_cbr_stream(spec);
    auto r = run_mux(in, units, cfg);
    ASSERT_TRUE(r) << pid << ": " << r.error().message();
    EXPECT_TRUE(r->stats.replaced_pids.empty()) << pid;
    EXPECT_EQ(r->stats.replaced_packets, 0u) << pid;
    EXPECT_NE(r->stats.pid, pid);
    EXPECT_TRUE(std::any_of(r->stats.warnings.begin(), r->stats.warnings.end(), [](const std::string& w) {
      return w.find("carries no motion stream") != std::string::npos;
    })) << pid;
    std::size_t pat_in = 0, pat_out = 0;
    for (std::size_t at = 0; at + 188 <= in.size(); at += 188)
      pat_in += in[at + 1] == 0x40 && in[at + 2] == 0;
    for (std::size_t at = 0; at + 188 <= r->bytes.size(); at += 188)
      pat_out += r->bytes[at + 1] == 0x40 && r->bytes[at + 2] == 0;
    EXPECT_EQ(pat_out, pat_in) << pid;
    EXPECT_EQ(r->stats.pes_count, units.size() - r->stats.units_skipped) << pid;
  }
}

TEST(Mux, AutoModeInsertsWhereTheNullsCannotCarryTheAnnouncedRate) {
  const auto units = make_units(50, 25);
  MuxConfig replace, insert, autom;
  insert.mode = MuxMode::Insert;
  autom.mode = MuxMode::Auto;
  for (MuxConfig* m : {&replace, &insert, &autom}) {
    m->start = Pts90k{3 * 90000};
    m->max_bitrate_bps = 200'000;
  }
  for (const int per_period : {1, 28}) {
    CbrSpec spec;
    spec.null_per_period = per_period;
    const auto in = make_cbr_stream(spec);
    const bool inserts = per_period == 1;
    const std::string what = std::to_string(per_period) + " nulls a period";
    auto a = run_mux(in, units, autom);
    auto want = run_mux(in, units, inserts ? insert : replace);
    ASSERT_TRUE(a) << what << ": " << a.error().message();
    ASSERT_TRUE(want) << what << ": " << want.error().message();
    EXPECT_EQ(a->bytes, want->bytes) << what;
    EXPECT_EQ(a->stats.mode, inserts ? "insert" : "replace_nulls") << what;
    const bool warned = std::any_of(
        a->stats.warnings.begin(), a->stats.warnings.end(),
        [](const std::string& w) { return w.find("under the motion's 200.0 kbit/s") != std::string::npos; });
    EXPECT_EQ(warned, inserts) << what;
    expect_round_trip(a->bytes, units, a->stats, what);
  }
}

// The input's PMT grows mid-stream (a programme adds a stream): the new PMT
// goes out whole from its next occurrence. The rewriter once measured what
// was left of the occurrence in flight against the new, longer section, so
// that after the change it handed out empty PMT packets for ever: insert
// mode never left the first slot (a fuzz input hung), and replace mode put
// one into every null slot. Both modes now finish, with about one PMT packet
// per input PMT packet, and the output ends with the grown PMT plus ours.
TEST(Mux, AGrowingInputPmtGoesOutWholeInBothModes) {
  CbrSpec spec;
  spec.pmt_grows_at_period = 120;  // 1.8 s of 4.5
  const auto in = make_cbr_stream(spec);
  const auto units = make_units(50, 25);
  std::uint64_t input_pmt = 0;
  for (std::size_t k = 0; k + kPacketSize <= in.size(); k += kPacketSize)
    input_pmt += (((in[k + 1] & 0x1F) << 8) | in[k + 2]) == 0x1000;
  for (const MuxMode mode : {MuxMode::ReplaceNulls, MuxMode::Insert}) {
    MuxConfig cfg;
    cfg.mode = mode;
    const char* what = mode == MuxMode::Insert ? "insert" : "replace";
    auto r = run_mux(in, units, cfg);
    ASSERT_TRUE(r) << what << ": " << r.error().message();
    EXPECT_EQ(r->stats.pmt_versions, 2u) << what;
    EXPECT_LE(r->stats.pmt_packets, input_pmt + 2) << what;
    EXPECT_GE(r->stats.pmt_packets, input_pmt) << what;
    expect_round_trip(r->bytes, units, r->stats, what);
    // The last PMT of the output lists the grown input's streams and ours.
    MemorySource src(r->bytes);
    auto reader = PacketReader::open(src);
    ASSERT_TRUE(reader);
    ProgramMap psi;
    ContinuityChecker cc;
    for (auto pk = reader->next(); pk && *pk; pk = reader->next()) {
      auto view = PacketView::parse((*pk)->packet());
      if (view && (view->pid() == 0x1000 || view->pid() == 0)) psi.feed(*view, (*pk)->index, cc.check(*view));
    }
    const PmtTable* pmt = psi.pmt(1);
    ASSERT_NE(pmt, nullptr) << what;
    EXPECT_TRUE(pmt->find_stream(0x104)) << what;
    EXPECT_TRUE(pmt->find_stream(r->stats.pid)) << what;
  }
}

namespace {
// Each change of programme `program`'s PMT in `ts`: at which PMT occurrence
// (section starts on its PMT PID, counted from 1) it is complete, its version,
// and whether it lists the grown input's PID 0x104 and the motion PID.
struct PmtChangeSeen {
  std::uint64_t occurrence;
  std::uint8_t version;
  bool grown, motion;
  std::uint16_t pmt_pid;
};
std::vector<PmtChangeSeen> pmt_changes(const std::vector<std::uint8_t>& ts, std::uint16_t motion_pid) {
  MemorySource src(ts);
  auto reader = PacketReader::open(src);
  ProgramMap psi;
  ContinuityChecker cc;
  std::vector<PmtChangeSeen> out;
  std::uint64_t occurrences = 0;
  for (auto pk = reader->next(); pk && *pk; pk = reader->next()) {
    auto view = PacketView::parse((*pk)->packet());
    if (!view || (view->pid() != 0 && !psi.is_pmt_pid(view->pid()))) continue;
    if (view->pid() != 0 && view->pusi()) ++occurrences;
    psi.feed(*view, (*pk)->index, cc.check(*view));
    const PmtTable* pmt = psi.pmt(1);
    if (pmt == nullptr) continue;
    const PmtChangeSeen now{occurrences, pmt->version, pmt->find_stream(0x104) != nullptr,
                            pmt->find_stream(motion_pid) != nullptr, psi.pmt_pid(1).value_or(0)};
    if (out.empty() || out.back().version != now.version || out.back().grown != now.grown ||
        out.back().motion != now.motion || out.back().pmt_pid != now.pmt_pid)
      out.push_back(now);
  }
  return out;
}

// Muxes `units` into `in` in both modes; `check` gets each run and the mode's name.
template <typename Check>
void in_both_modes(const std::vector<std::uint8_t>& in, const std::vector<MotionUnit>& units,
                   const std::string& tag, Check check) {
  for (const MuxMode mode : {MuxMode::ReplaceNulls, MuxMode::Insert}) {
    MuxConfig cfg;
    cfg.mode = mode;
    const std::string what = std::string(mode == MuxMode::Insert ? "insert" : "replace") + tag;
    auto r = run_mux(in, units, cfg);
    ASSERT_TRUE(r) << what << ": " << r.error().message();
    check(*r, what);
  }
}
}  // namespace

// The output's PMT changes where the input's does, under a new version. The
// rewriter took a new input PMT when the look-ahead read it, a second before
// the emitter reached it, so the changed PMT went out a second early
// (announcing streams that had not begun, or no longer announcing ones still
// there); and an input PMT that changed without a new version (two recordings
// cat'ed together) went out twice under one version, which a receiver ignores.
TEST(Mux, TheOutputPmtChangesWhereTheInputPmtDoesUnderANewVersion) {
  const auto units = make_units(50, 25);
  for (const bool same_version : {false, true}) {
    CbrSpec spec;
    spec.pmt_grows_at_period = 120;  // 1.8 s of 4.5
    spec.pmt_grows_same_version = same_version;
    const auto in = make_cbr_stream(spec);
    const auto before = pmt_changes(in, 0x102);
    ASSERT_EQ(before.size(), 2u);
    ASSERT_TRUE(before[1].grown);
    in_both_modes(in, units, same_version ? ", same version" : "",
                  [&](const auto& r, const std::string& what) {
                    const auto after = pmt_changes(r.bytes, r.stats.pid);
                    ASSERT_EQ(after.size(), 2u) << what;
                    EXPECT_TRUE(after[0].motion && !after[0].grown) << what;
                    EXPECT_TRUE(after[1].motion && after[1].grown) << what;
                    EXPECT_EQ(after[1].occurrence, before[1].occurrence) << what;
                    EXPECT_EQ(after[0].version, 5) << what;
                    EXPECT_EQ(after[1].version, 6) << what;
                    expect_round_trip(r.bytes, units, r.stats, what);
                  });
  }
}

// A PAT that moves the programme's PMT to another PID (a recording of two
// muxes cat'ed together): the motion stream's entry goes with it. It stayed
// on the old PID, so the new PMT did not list the motion, and receivers lost
// it at the change.
TEST(Mux, APmtThePatMovesTakesTheMotionEntryAlong) {
  const auto units = make_units(50, 25);
  CbrSpec spec;
  spec.pmt_grows_at_period = 120;
  spec.pmt_moves_to = 0x1100;
  in_both_modes(make_cbr_stream(spec), units, "", [&](const auto& r, const std::string& what) {
    const auto after = pmt_changes(r.bytes, r.stats.pid);
    ASSERT_FALSE(after.empty()) << what;
    EXPECT_EQ(after.back().pmt_pid, 0x1100) << what;
    EXPECT_TRUE(after.back().grown && after.back().motion) << what;
    for (const auto& c : after) EXPECT_TRUE(c.motion) << what << ": occurrence " << c.occurrence;
    EXPECT_TRUE(std::any_of(r.stats.warnings.begin(), r.stats.warnings.end(), [](const std::string& w) {
      return w.find("PMT from PID 0x1000 to 0x1100") != std::string::npos;
    })) << what;
    expect_round_trip(r.bytes, units, r.stats, what);
  });
}

// A CBR multiplex whose video encoder takes every null slot for 0.2-0.4 s
// each GOP (its I-frame): FFmpeg's own CBR output at 1-1.5 Mbit/s has these.
// The mux failed a 100 kbit/s v1-sized stream ("not enough null packets"
// with plenty of them over any second): it paced each packet 0.25 s before
// its PTS, so a stretch without nulls longer than that made packets late,
// and under a cap of the bare peak rate (+2 %) it never caught up. It now
// sends ahead of a stretch it sees coming within the next second, and the
// default cap has 10 % catch-up room.
TEST(Mux, StretchesWithoutNullPacketsEveryGopDoNotMakeTheMotionLate) {
  std::vector<MotionUnit> units(200);  // 8 s of 500-byte units at 25 fps: 3 packets each, 112.8 kbit/s
  for (std::size_t i = 0; i < units.size(); ++i) {
    units[i].payload.assign(500, static_cast<std::uint8_t>(i));
    units[i].payload[0] = 0x02;
    units[i].pts_offset_90k = static_cast<std::int64_t>(i) * 3600;
  }
  auto budget = announced_bitrate(units);
  ASSERT_TRUE(budget);
  for (const std::size_t gap : {14u, 20u, 26u}) {  // 0.21, 0.30, 0.39 s of 15 ms periods, every second
    CbrSpec spec;
    spec.periods = 700;  // 10.5 s
    spec.null_gap_every = 66;
    spec.null_gap_periods = gap;
    const auto in = make_cbr_stream(spec);
    MuxConfig cfg;
    cfg.max_bitrate_bps = *budget;
    cfg.mode = MuxMode::ReplaceNulls;
    auto r = run_mux(in, units, cfg);
    ASSERT_TRUE(r) << gap << " periods: " << r.error().message();
    EXPECT_EQ(r->stats.units_left, 0u) << gap;
    expect_round_trip(r->bytes, units, r->stats, "gap " + std::to_string(gap));
  }
}

TEST(Mux, RefusesPidAlreadyInUse) {
  MuxConfig cfg;
  cfg.pid = 0x101;  // audio
  auto r = run_mux(cbr(), make_units(5, 25), cfg);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::PidInUse);
  cfg.pid = 0x103;  // data PID present but first listed later? (it is in the PMT too)
  EXPECT_EQ(run_mux(cbr(), make_units(5, 25), cfg).error().code, ErrorCode::PidInUse);
}

TEST(Mux, RefusesUnknownProgramme) {
  MuxConfig cfg;
  cfg.program = 99;
  auto r = run_mux(cbr(), make_units(5, 25), cfg);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::NotFound);
}

TEST(Mux, RefusesInputThatIsNotTransportStream) {
  std::vector<std::uint8_t> junk(10000, 0x42);
  auto r = run_mux(junk, make_units(5, 25), MuxConfig{});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::NotTransportStream);
}

TEST(Mux, MotionLongerThanTheStreamIsAnErrorUnlessTruncationIsAsked) {
  const auto units = make_units(200, 25);  // 8 s of motion in a 3 s stream
  auto r = run_mux(cbr(), units, MuxConfig{});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::NoRoom);
  MuxConfig cfg;
  cfg.truncate_at_end = true;
  r = run_mux(cbr(), units, cfg);
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_GT(r->stats.units_left, 50u);  // ~5 s of the 8 s fit (PTS up to end + 1 s)
  expect_round_trip(r->bytes, units, r->stats, "truncated");
}

TEST(Mux, KeepsM2tsPrefixesAndHandlesPtsWrap) {
  CbrSpec spec;
  spec.record_prefix = 4;
  spec.pcr_start = (kPtsWrap - 90'000) * 300;  // PTS wrap 1 s into the stream
  const auto in = make_cbr_stream(spec);
  const auto units = make_units(50, 25);
  auto r = run_mux(in, units, MuxConfig{});
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_EQ(r->stats.format, kFormat192);
  expect_untouched(in, r->bytes, r->stats, false, "m2ts");
  expect_round_trip(r->bytes, units, r->stats, "m2ts");
  auto d = run_demux(r->bytes);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->stats.pts_wraps, 1u);
  EXPECT_GT(d->units.back().pts.ticks, kPtsWrap);
}

TEST(Demux, SurvivesLostPacketsAndCountsDamagedUnits) {
  const auto units = make_units(50, 25, 600);
  auto r = run_mux(cbr(), units, MuxConfig{});
  ASSERT_TRUE(r);
  auto damaged = r->bytes;
  std::size_t dropped_packets = 0;
  for (std::size_t i = 0, seen = 0; i + 188 <= damaged.size(); i += 188)
    if (pid_of(std::span<const std::uint8_t>(damaged).subspan(i, 188), 0) == r->stats.pid &&
        ++seen % 10 == 0) {
      damaged[i + 1] = 0x1F;  // turn every 10th motion packet into a null
      damaged[i + 2] = 0xFF;
      ++dropped_packets;
    }
  auto d = run_demux(damaged);
  ASSERT_TRUE(d);
  EXPECT_GT(d->stats.cc_errors, 0u);
  EXPECT_LE(d->stats.units + d->stats.pes_dropped, 50u);  // a unit lost whole cannot be counted
  EXPECT_GE(d->stats.units + d->stats.pes_dropped, 45u);
  EXPECT_GT(d->stats.pes_dropped, 0u);
  int wrong = 0;
  for (const auto& u : d->units) {
    const auto k = static_cast<std::size_t>((u.pts.ticks - r->stats.start.ticks) / 3600);
    wrong += k >= units.size() || units[k].payload != u.payload;
  }
  EXPECT_EQ(wrong, 0);
}

TEST(Demux, FindsNothingInAStreamWithoutMotion) {
  auto d = run_demux(cbr());
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().code, ErrorCode::NotFound);
}
