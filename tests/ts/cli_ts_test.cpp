// SPDX-License-Identifier: MIT
// CLI cases for signts mux / demux / bitrate, run against the built binary:
// --help exits 0, a bad option exits 2, bad input exits 3 with one line and
// no output file, budgets held/broken exit 0/1, JSON carries its fields.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "cli_run.hpp"
#include "signts/codec/baf.hpp"
#include "signts/core/file.hpp"
#include "ts_test_util.hpp"

namespace fs = std::filesystem;
using signts::ts::test::shared_ts;

namespace {
struct CliRun {
  int code = -1;
  std::string out, err;
};

// Removed when the test binary exits.
fs::path scratch() {
  static const signts::test::ScratchDir dir("cli_ts");
  return dir.path();
}

CliRun run(const std::string& args) {
  const fs::path o = scratch() / "stdout.txt", e = scratch() / "stderr.txt";
  const std::string cmd = std::string("cd '") + scratch().string() + "' && '" + SIGNTS_BIN + "' " + args +
                          " >'" + o.string() + "' 2>'" + e.string() + "'";
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream fo(o), fe(e);
  std::stringstream so, se;
  so << fo.rdbuf();
  se << fe.rdbuf();
  r.out = so.str();
  r.err = se.str();
  return r;
}

bool have_binary() { return fs::exists(SIGNTS_BIN); }

// A short generated clip, made once.
std::string clip() {
  const fs::path p = scratch() / "clip.baf";
  if (!fs::exists(p)) run("generate -o clip.baf --seconds 2");
  return p.string();
}

// A generated clip of `seconds` (STEM.baf) encoded with `codec` (STEM.sgn).
bool make_stream(const std::string& stem, int seconds, const char* codec) {
  return run("generate -o " + stem + ".baf --seconds " + std::to_string(seconds)).code == 0 &&
         run(std::string("encode --codec ") + codec + " " + stem + ".baf -o " + stem + ".sgn").code == 0;
}

std::size_t lines(const std::string& s) {
  return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n'));
}
}  // namespace

#define NEED_BINARY() \
  if (!have_binary()) GTEST_SKIP() << "signts binary not built: " << SIGNTS_BIN

TEST(CliTs, HelpExitsZeroAndBadOptionExitsTwo) {
  NEED_BINARY();
  for (const char* cmd : {"mux", "demux", "bitrate"}) {
    EXPECT_EQ(run(std::string(cmd) + " --help").code, 0) << cmd;
    const CliRun bad = run(std::string(cmd) + " --no-such-option x.ts");
    EXPECT_EQ(bad.code, 2) << cmd;
    EXPECT_NE(bad.err.find("unknown option"), std::string::npos) << cmd;
  }
}

TEST(CliTs, NotATransportStreamIsOneLineExitThreeAndNoOutputFile) {
  NEED_BINARY();
  { std::ofstream(scratch() / "junk.ts") << std::string(5000, 'x'); }
  const CliRun m = run("mux junk.ts --motion " + clip() + " -o out_junk.ts");
  EXPECT_EQ(m.code, 3);
  EXPECT_EQ(lines(m.err), 1u) << m.err;
  EXPECT_NE(m.err.find("not a transport stream"), std::string::npos) << m.err;
  EXPECT_FALSE(fs::exists(scratch() / "out_junk.ts"));
  EXPECT_EQ(run("demux junk.ts -o x.baf").code, 3);
  EXPECT_EQ(run("bitrate junk.ts").code, 3);
}

TEST(CliTs, MuxRefusesPidInUseAndUnknownProgrammeWithoutLeavingAFile) {
  NEED_BINARY();
  const std::string in = shared_ts("tsduck-test__test-064.ts");
  if (in.empty()) GTEST_SKIP() << "shared data not present";
  CliRun r = run("mux '" + in + "' --motion " + clip() + " --insert --pid 0x100 -o o1.ts");
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("in use"), std::string::npos) << r.err;
  r = run("mux '" + in + "' --motion " + clip() + " --insert --program 77 -o o1.ts");
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("programme 77 not found"), std::string::npos) << r.err;
  // No nulls in this file: --replace-nulls refuses (the default inserts).
  r = run("mux '" + in + "' --motion " + clip() + " --replace-nulls -o o1.ts");
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("kbit/s"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(scratch() / "o1.ts"));
}

namespace {
// mux (with `mode`, e.g. "--insert") -> demux of `in` gives back the encoded stream.
void expect_mux_demux_round_trip(const std::string& in, const std::string& mode) {
  ASSERT_EQ(run("encode --codec v1 " + clip() + " -o clip.sgn").code, 0);
  const CliRun m = run("mux '" + in + "' --motion clip.sgn " + mode + " -o muxed.ts --json");
  ASSERT_EQ(m.code, 0) << m.err;
  for (const char* key :
       {"\"schema_version\"", "\"pid\"", "\"program\"", "\"packets_written\"", "\"nulls_replaced\"",
        "\"pes_count\"", "\"first_pts\"", "\"last_pts\"", "\"errors\""})
    EXPECT_NE(m.out.find(key), std::string::npos) << key;
  const CliRun d = run("demux muxed.ts --es back.sgn --json");
  ASSERT_EQ(d.code, 0) << d.err;
  EXPECT_NE(d.out.find("\"pes_dropped\": 0"), std::string::npos) << d.out;
  // The access units are those the encoder produced (headers may repeat at other places).
  EXPECT_EQ(run("decode clip.sgn -o a.baf").code, 0);
  EXPECT_EQ(run("decode back.sgn -o b.baf").code, 0);
  const auto a = signts::core::read_file((scratch() / "a.baf").string());
  const auto b = signts::core::read_file((scratch() / "b.baf").string());
  ASSERT_TRUE(a && b);
  EXPECT_EQ(*a, *b);
  fs::remove(scratch() / "back.baf");
  EXPECT_EQ(run("demux muxed.ts -o back.baf").code, 0);
  EXPECT_TRUE(fs::exists(scratch() / "back.baf"));
}
}  // namespace

TEST(CliTs, MuxThenDemuxGivesBackTheStreamAndJsonReportsIt) {
  NEED_BINARY();
  const std::string in = shared_ts("tsduck-test__test-064.ts");
  if (in.empty()) GTEST_SKIP() << "shared data not present";
  expect_mux_demux_round_trip(in, "--insert");
}

TEST(CliTs, BundledSampleMuxThenDemuxGivesBackTheStream) {
  NEED_BINARY();
  expect_mux_demux_round_trip(signts::test::sample_path("broadcast_cbr.ts"), "");
}

TEST(CliTs, BundledSampleBitrateBudgetHeldExitsZeroBrokenExitsOne) {
  NEED_BINARY();
  const std::string in = signts::test::sample_path("broadcast_cbr.ts");
  const CliRun ok = run("bitrate '" + in + "' --budget 0x100=5M --json");
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_NE(ok.out.find("\"budget_ok\": true"), std::string::npos) << ok.out;
  const CliRun broken = run("bitrate '" + in + "' --budget 0x100=100k");
  EXPECT_EQ(broken.code, 1);
  EXPECT_NE(broken.out.find("BUDGET 0x0100"), std::string::npos) << broken.out;
}

TEST(CliTs, BitrateBudgetHeldExitsZeroBrokenExitsOne) {
  NEED_BINARY();
  const std::string in = shared_ts("libltntstools__demo.ts");
  if (in.empty()) GTEST_SKIP() << "shared data not present";
  EXPECT_EQ(run("bitrate '" + in + "' --budget 0x31=40M").code, 0);
  const CliRun broken = run("bitrate '" + in + "' --budget 0x31=1M");
  EXPECT_EQ(broken.code, 1);
  EXPECT_NE(broken.out.find("BUDGET 0x0031"), std::string::npos) << broken.out;
  const CliRun j = run("bitrate '" + in + "' --json --budget 0x1FFF=1k --csv w.csv --plot p.png");
  EXPECT_EQ(j.code, 1);
  for (const char* key :
       {"\"schema_version\"", "\"ts_kbps\"", "\"duration_s\"", "\"null_kbps\"", "\"kbps_avg\"",
        "\"kbps_min\"", "\"kbps_max\"", "\"budget_ok\": false", "\"kind\": \"null\""})
    EXPECT_NE(j.out.find(key), std::string::npos) << key;
  EXPECT_TRUE(fs::exists(scratch() / "w.csv"));
  const auto png = signts::core::read_file((scratch() / "p.png").string());
  ASSERT_TRUE(png);
  EXPECT_EQ((*png)[1], 'P');  // \x89PNG
}

TEST(CliTs, BitrateWithoutPcrIsAnErrorUnlessARateIsAssumed) {
  NEED_BINARY();
  const std::string in = shared_ts("tsduck-test__test-103.ts");
  if (in.empty()) GTEST_SKIP() << "shared data not present";
  const CliRun r = run("bitrate '" + in + "'");
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("no usable PCR"), std::string::npos) << r.err;
  const CliRun a = run("bitrate '" + in + "' --ts-rate 15M --json");
  EXPECT_EQ(a.code, 0);
  EXPECT_NE(a.out.find("\"time_base\": \"assumed_ts_rate\""), std::string::npos);
}

TEST(CliTs, BitrateStreamPredictsTsCost) {
  NEED_BINARY();
  const CliRun r = run("bitrate --stream " + clip() + " --codec v1 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"ts_kbps\""), std::string::npos);
  EXPECT_NE(r.out.find("\"peak_ts_kbps\""), std::string::npos);
  // A motion= budget is checked against the predicted peak (it was ignored);
  // what measures a TS is refused, not ignored.
  EXPECT_EQ(run("bitrate --stream " + clip() + " --codec v1 --budget motion=1k -q").code, 1);
  EXPECT_EQ(run("bitrate --stream " + clip() + " --codec v1 --budget motion=2M -q").code, 0);
  for (const std::string& extra :
       {std::string(" --budget 0x100=1M"), std::string(" --csv x.csv"), std::string(" --window 0.5"),
        " '" + std::string(SIGNTS_SOURCE_DIR) + "/samples/broadcast_cbr.ts'"}) {
    const CliRun u = run("bitrate --stream " + clip() + " --codec v1" + extra);
    EXPECT_EQ(u.code, 2) << extra << ": " << u.err;
  }
}

namespace {
// The number after `"key": ` at or after `from` in a JSON text (NaN when absent).
double json_number(const std::string& j, const std::string& key, std::size_t from = 0) {
  const std::size_t k = j.find("\"" + key + "\": ", from);
  if (k == std::string::npos) return std::nan("");
  return std::strtod(j.c_str() + k + key.size() + 4, nullptr);
}

const std::string kSample = std::string(SIGNTS_SOURCE_DIR) + "/samples/broadcast_cbr.ts";

bool have_ffmpeg() { return std::system("ffmpeg -version >/dev/null 2>&1") == 0; }

// Every test input: the bundled sample and the real captures that are there.
std::vector<std::string> budget_inputs() {
  std::vector<std::string> in = {kSample};
  for (const std::string& f : signts::ts::test::shared_ts_files()) in.push_back(f);
  return in;
}
}  // namespace

// Issue 10 item 6: the maximum_bitrate_descriptor, `bitrate --stream`'s peak and
// the 1 s peak `signts bitrate` measures on the output agree: the first two are
// upper bounds of the third, at most 5 % above it, for v1, v2, v3 (and v4, see
// below), on every file, sparse PCRs included (muxjs__sintel-captions.ts has a
// 2.9 s PCR interval; the mux times inserted packets by output position).
TEST(CliTs, BudgetsAgreeDescriptorPredictionAndMeasuredPeak) {
  NEED_BINARY();
  int checked = 0, sparse_files = 0;
  std::string skipped;
  for (const std::string& in : budget_inputs()) {
    const std::string name = fs::path(in).filename().string();
    const CliRun probe = run("bitrate '" + in + "' --json");
    const double duration = json_number(probe.out, "duration_s");
    const bool sparse_pcr = json_number(probe.out, "pcr_interval_max_s") > 0.1;
    sparse_files += sparse_pcr;
    if (probe.code != 0 || !(duration >= 3.0)) {  // no 1 s windows worth comparing
      skipped += " " + name + " (" + (probe.code != 0 ? "no time base" : "shorter than 3 s") + ")";
      continue;
    }
    const int seconds = static_cast<int>(duration - 1.5);
    ASSERT_EQ(run("generate --seconds " + std::to_string(seconds) + " -o b.baf").code, 0);
    int carried_here = 0;
    for (const char* codec : {"v1", "v2", "v3", "v4"}) {
      const std::string what = name + " " + codec;
      ASSERT_EQ(run(std::string("encode --codec ") + codec + " b.baf -o b.sgn").code, 0) << what;
      const CliRun pred = run("bitrate --stream b.sgn --json");
      ASSERT_EQ(pred.code, 0) << what << pred.err;
      CliRun m = run("mux '" + in + "' --motion b.sgn -o b.ts --json -q");
      if (m.code != 0) m = run("mux '" + in + "' --motion b.sgn --insert -o b.ts --json -q");
      if (m.code != 0) {
        // A file that carries one codec carries them all: a codec it cannot
        // carry is a regression (a packing change once left v4 no start).
        EXPECT_EQ(carried_here, 0) << what << ": " << m.err;
        skipped += " " + what + " (" + m.err.substr(0, m.err.find('\n')) + ")";
        continue;
      }
      ++carried_here;
      ASSERT_EQ(json_number(m.out, "units_left"), 0) << what;
      const CliRun meas = run("bitrate b.ts --json");
      ASSERT_EQ(meas.code, 0) << what << meas.err;
      const std::size_t motion = meas.out.find("\"kind\": \"motion\"");
      ASSERT_NE(motion, std::string::npos) << what;
      const double measured = json_number(meas.out, "kbps_max", motion);
      const double predicted = json_number(pred.out, "peak_ts_kbps");
      const double descriptor = json_number(m.out, "max_bitrate_kbps");
      // Upper bounds, within 15 % (the descriptor has 10 % of catch-up room,
      // which a file with stretches without nulls uses and another does not).
      // v4 carries about 12 packets/s, where one packet per second is 8 % and
      // the descriptor's 400 bit/s unit 2 %: within 15 % plus one packet/s
      // (see docs/tools/bitrate.md).
      const double bound = measured * 1.15 + (std::string(codec) == "v4" ? 1504.0 / 1000 : 0.0);
      EXPECT_GE(predicted, measured) << what;
      EXPECT_LE(predicted, bound) << what;
      EXPECT_GE(descriptor, measured) << what;
      EXPECT_LE(descriptor, bound) << what;
      std::printf("%s: descriptor %.1f, predicted %.1f, measured %.1f kbit/s (+%.1f %%)%s\n", what.c_str(),
                  descriptor, predicted, measured, (predicted / measured - 1) * 100,
                  sparse_pcr ? " [sparse PCR]" : "");
      EXPECT_EQ(run("bitrate b.ts --budget motion=" + std::to_string(descriptor) + "k").code, 0) << what;
      ++checked;
    }
  }
  std::printf("budgets checked on %d file x codec pairs (%d files with sparse PCRs); skipped:%s\n", checked,
              sparse_files, skipped.c_str());
  EXPECT_GE(checked, 3);
}

// Issue 10 item 5: an FFmpeg stream copy drops the registration descriptor and
// every PES PTS of our PID; demux finds it by content, rebuilds the times and
// gives back the same stream bytes.
// A budget that checks nothing is said (a mistyped PID read as "held", exit
// 0), in the JSON too; and a motion PID that a later PMT no longer lists (a
// second recording joined on, its motion on another PID) keeps its kind and
// its motion budget (it became "unreferenced" and escaped the budget, exit 0).
TEST(CliTs, BitrateSaysABudgetThatChecksNothingAndKeepsAMotionPidAPmtDropped) {
  NEED_BINARY();
  const CliRun none = run("bitrate '" + kSample + "' --budget 0x777=1k --budget motion=1k --json");
  EXPECT_EQ(none.code, 0) << none.err;
  EXPECT_NE(none.out.find("--budget 0x0777: no packet of PID 0x0777 in the stream: nothing checked"),
            std::string::npos)
      << none.out;
  EXPECT_NE(none.out.find("--budget motion: no motion PID"), std::string::npos) << none.out;
  EXPECT_NE(none.err.find("nothing checked"), std::string::npos) << none.err;
  ASSERT_EQ(run("generate --seconds 4 -o joined.baf").code, 0);
  ASSERT_EQ(run("mux '" + kSample + "' --motion joined.baf --codec v1 --pid 0x102 -o j1.ts").code, 0);
  ASSERT_EQ(run("mux '" + kSample + "' --motion joined.baf --codec v4 --pid 0x105 -o j2.ts").code, 0);
  auto a = signts::core::read_file((scratch() / "j1.ts").string());
  auto b = signts::core::read_file((scratch() / "j2.ts").string());
  ASSERT_TRUE(a && b);
  a->insert(a->end(), b->begin(), b->end());
  ASSERT_TRUE(signts::core::write_file_atomic((scratch() / "joined.ts").string(), *a));
  const CliRun j = run("bitrate joined.ts --budget motion=20k");
  EXPECT_EQ(j.code, 1) << j.out << j.err;  // v1's 100 kbit/s on 0x0102 breaks it
  EXPECT_NE(j.out.find("BUDGET 0x0102"), std::string::npos) << j.out;
  EXPECT_NE(j.out.find("0x0102  motion"), std::string::npos) << j.out;
}

// Two recordings of two muxes joined (cat), the motion on 0x0102 in the first
// and on 0x0105 in the second: demux stayed on 0x0102 and left the second
// recording's motion out without a word. It now follows the PMT to the new PID,
// says where, and decodes both; a PID given with --pid is kept.
TEST(CliTs, DemuxFollowsTheMotionToAnotherPidAcrossAJoin) {
  NEED_BINARY();
  ASSERT_EQ(run("generate --seconds 4 -o pidjoin.baf").code, 0);
  ASSERT_EQ(run("mux '" + kSample + "' --motion pidjoin.baf --codec v1 --pid 0x102 -o pidjoin1.ts").code, 0);
  ASSERT_EQ(run("mux '" + kSample + "' --motion pidjoin.baf --codec v4 --pid 0x105 -o pidjoin2.ts").code, 0);
  const CliRun one = run("demux pidjoin1.ts -o pidjoin1.baf --json");
  const CliRun two = run("demux pidjoin2.ts -o pidjoin2.baf --json");
  ASSERT_EQ(one.code, 0) << one.err;
  ASSERT_EQ(two.code, 0) << two.err;
  ASSERT_GT(json_number(one.out, "frames"), 50);
  ASSERT_GT(json_number(two.out, "frames"), 50);
  auto a = signts::core::read_file((scratch() / "pidjoin1.ts").string());
  auto b = signts::core::read_file((scratch() / "pidjoin2.ts").string());
  ASSERT_TRUE(a && b);
  const std::size_t join_packet = a->size() / 188;
  a->insert(a->end(), b->begin(), b->end());
  ASSERT_TRUE(signts::core::write_file_atomic((scratch() / "pidjoin.ts").string(), *a));
  const CliRun j = run("demux pidjoin.ts -o pidjoin_both.baf --json");
  ASSERT_EQ(j.code, 0) << j.err;
  EXPECT_EQ(json_number(j.out, "frames"), json_number(one.out, "frames") + json_number(two.out, "frames"))
      << j.out;
  EXPECT_EQ(json_number(j.out, "pid"), 0x105) << j.out;
  EXPECT_NE(j.out.find("\"from\": 258,\n      \"to\": 261,"), std::string::npos) << j.out;
  // The PMT that announced the change: the first of the second recording's PMTs.
  EXPECT_GE(json_number(j.out, "packet"), static_cast<double>(join_packet)) << j.out;
  EXPECT_LT(json_number(j.out, "packet"), static_cast<double>(join_packet + 2000)) << j.out;
  EXPECT_NE(j.err.find("no longer lists motion PID 0x0102 (recordings joined?): following 0x0105 "
                       "(registration)"),
            std::string::npos)
      << j.err;
  EXPECT_EQ(json_number(j.out, "pes_dropped"), 0) << j.out;
  const CliRun given = run("demux pidjoin.ts --pid 0x102 -o pidjoin_first.baf --json");
  ASSERT_EQ(given.code, 0) << given.err;
  EXPECT_EQ(json_number(given.out, "frames"), json_number(one.out, "frames")) << given.out;
  EXPECT_NE(given.out.find("\"pid_switches\": []"), std::string::npos) << given.out;
}

// relay said nothing of junk it stepped over (only the JSON counted it), and a
// 0x47 in junk at the end became a packet of a random PID in its output.
TEST(CliTs, RelaySaysWhereItLostSyncAndPassesNoJunkOn) {
  NEED_BINARY();
  auto ts = signts::core::read_file(kSample);
  ASSERT_TRUE(ts);
  const std::size_t packets = ts->size() / 188;
  std::vector<std::uint8_t> junk = *ts;
  std::uint32_t x = 12345;
  for (int i = 0; i < 30000; ++i) {
    x = x * 1103515245u + 12345u;
    junk.push_back(static_cast<std::uint8_t>(x >> 16));
  }
  for (std::size_t k = 1; k <= 40; ++k) junk[junk.size() - 188 - 7 * k] = 0x47;  // candidates near the end
  ASSERT_TRUE(signts::core::write_file_atomic((scratch() / "junk_end.ts").string(), junk));
  const CliRun r = run("relay junk_end.ts -o junk_relayed.ts --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json_number(r.out, "packets"), static_cast<double>(packets)) << r.out;
  EXPECT_NE(r.err.find("junk_end.ts: 30000 bytes skipped to find the packets at 1 sync loss (damaged or cut "
                       "packets at packet " +
                       std::to_string(packets) + " (byte " + std::to_string(packets * 188) + "))"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.out.find("\"warnings\": [\n    \"junk_end.ts: 30000 bytes skipped"), std::string::npos)
      << r.out;
}

// demux --program N of the wrong programme said "no motion stream in the
// input" though another programme carries it; --pid of an absent PID or of the
// video said "no usable stream header in the motion PID", naming neither.
TEST(CliTs, DemuxSaysWhereTheMotionIsWhenThePidOrProgrammeMissesIt) {
  NEED_BINARY();
  ASSERT_EQ(run("generate --seconds 2 -o where.baf").code, 0);
  ASSERT_EQ(run("mux '" + kSample + "' --motion where.baf -o where.ts").code, 0);
  const CliRun absent = run("demux where.ts -o w.baf --pid 0x1234");
  EXPECT_EQ(absent.code, 3);
  EXPECT_NE(absent.err.find("where.ts: PID 0x1234 has no packets in the input"), std::string::npos)
      << absent.err;
  const CliRun video = run("demux where.ts -o w.baf --pid 0x100");
  EXPECT_EQ(video.code, 3);
  EXPECT_NE(video.err.find("where.ts: PID 0x0100 carries no signts motion stream (no stream header in its "),
            std::string::npos)
      << video.err;
  const CliRun prog = run("demux where.ts -o w.baf --program 7");
  EXPECT_EQ(prog.code, 3);
  EXPECT_NE(prog.err.find("no programme 7 in the PAT (it lists 1); the motion is in programme 1 on PID 0x01"),
            std::string::npos)
      << prog.err;
}

// A stretch of the input without null packets (an FFmpeg -muxrate file had
// 2.3 s of them; a looped file its splice) made a file mux fail outright; the
// units that no null came in time for are now dropped, as live, with a
// warning, and --strict fails as before. Nulls that stop for good still fail.
TEST(CliTs, AStretchWithoutNullPacketsDropsTheUnitsDueThere) {
  NEED_BINARY();
  auto ts = signts::core::read_file(kSample);
  ASSERT_TRUE(ts);
  const std::size_t packets = ts->size() / 188;
  // Packets 1600-2400 (about 1 s of 5): no null packet.
  for (std::size_t i = 1600; i < 2400 && i < packets; ++i) {
    std::uint8_t* p = ts->data() + i * 188;
    if ((((p[1] & 0x1F) << 8) | p[2]) == 0x1FFF) {
      p[1] = static_cast<std::uint8_t>((p[1] & 0xE0) | 0x1F);  // PID 0x1FF0: listed nowhere, not free
      p[2] = 0xF0;
    }
  }
  ASSERT_TRUE(signts::core::write_file_atomic((scratch() / "stretch.ts").string(), *ts));
  ASSERT_EQ(run("generate --seconds 4 -o stretch.baf").code, 0);
  const CliRun m = run("mux stretch.ts --motion stretch.baf -o stretch_out.ts --json");
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_GT(json_number(m.out, "units_late"), 0) << m.out;
  EXPECT_NE(
      m.err.find("motion unit(s) dropped: no free slot came before their PTS (too few null packets in a "
                 "stretch of the input; --strict fails instead"),
      std::string::npos)
      << m.err;
  const CliRun d = run("demux stretch_out.ts -o stretch_back.baf --json");
  ASSERT_EQ(d.code, 0) << d.err;
  EXPECT_GT(json_number(d.out, "frames"), 40) << d.out;
  const CliRun strict = run("mux stretch.ts --motion stretch.baf -o stretch_strict.ts --strict");
  EXPECT_EQ(strict.code, 3) << strict.err;
  EXPECT_NE(strict.err.find("not enough null packets"), std::string::npos) << strict.err;
  EXPECT_FALSE(fs::exists(scratch() / "stretch_strict.ts"));
}

TEST(CliTs, MotionSurvivesAnFfmpegCopyRemux) {
  NEED_BINARY();
  if (!have_ffmpeg()) GTEST_SKIP() << "ffmpeg not installed";
  // v1: a unit a PES; v4: split payloads (ts-carriage.md §1.2), found by the
  // stream header at first_unit_offset once the remux dropped the descriptor.
  for (const std::string codec : {"v1", "v4"}) {
    ASSERT_EQ(run("encode --codec " + codec + " " + clip() + " -o hop.sgn").code, 0);
    const CliRun m = run("mux '" + kSample + "' --motion hop.sgn -o signed.ts -q --json");
    ASSERT_EQ(m.code, 0) << m.err;
    EXPECT_NE(m.out.find(codec == "v4" ? "\"pack_mode\": \"split\"" : "\"pack_mode\": null"),
              std::string::npos)
        << m.out;
    const CliRun a = run("demux signed.ts --es a.sgn -o a.baf --json");
    ASSERT_EQ(a.code, 0) << a.err;
    ASSERT_EQ(std::system(("ffmpeg -v error -y -copy_unknown -i '" + (scratch() / "signed.ts").string() +
                           "' -map 0 -c copy '" + (scratch() / "hop.ts").string() + "'")
                              .c_str()),
              0);
    const CliRun b = run("demux hop.ts --es b.sgn -o b.baf --json");
    ASSERT_EQ(b.code, 0) << b.err;
    EXPECT_NE(b.out.find("\"found_by\": \"content\""), std::string::npos) << codec << b.out;
    EXPECT_GT(json_number(b.out, "pts_rebuilt"), 0) << codec;
    EXPECT_NE(b.err.find("found by its stream header"), std::string::npos) << b.err;
    EXPECT_NE(b.err.find("frame times rebuilt"), std::string::npos) << b.err;
    EXPECT_EQ(json_number(b.out, "frames"), json_number(a.out, "frames")) << codec;
    EXPECT_EQ(json_number(b.out, "split_pes"), json_number(a.out, "split_pes")) << codec;
    EXPECT_EQ(json_number(a.out, "split_pes") > 0, codec == "v4");
    const auto es_a = signts::core::read_file((scratch() / "a.sgn").string());
    const auto es_b = signts::core::read_file((scratch() / "b.sgn").string());
    ASSERT_TRUE(es_a && es_b);
    EXPECT_FALSE(es_a->empty());
    EXPECT_EQ(*es_b, *es_a) << codec << ": --es after the FFmpeg hop differs from the stream that was muxed";
    EXPECT_EQ(json_number(b.out, "losses_without_pts"), 0) << codec;
    // bitrate finds it as demux does, by its stream header (it said "data").
    const CliRun br = run("bitrate hop.ts --json --budget motion=500k");
    ASSERT_EQ(br.code, 0) << br.err;
    EXPECT_NE(br.out.find("\"kind\": \"motion\""), std::string::npos) << codec << br.out;
    EXPECT_EQ(br.err.find("no motion PID"), std::string::npos) << br.err;
    // Without PTS the times start at the programme clock when the first PES
    // arrived (they started at 0, seconds away from the video): at most a
    // second before the PTS that was carried.
    const auto clip_a = signts::codec::read_baf((scratch() / "a.baf").string());
    const auto clip_b = signts::codec::read_baf((scratch() / "b.baf").string());
    ASSERT_TRUE(clip_a && clip_b);
    ASSERT_FALSE(clip_a->frames.empty() || clip_b->frames.empty());
    const std::int64_t carried = clip_a->frames.front().pts_90k.value_or(-1);
    const std::int64_t rebuilt = clip_b->frames.front().pts_90k.value_or(-1);
    EXPECT_LE(rebuilt, carried) << codec;
    EXPECT_GE(rebuilt, carried - 90000) << codec;
    EXPECT_NE(b.err.find("from the programme clock"), std::string::npos) << b.err;
    // A loss in it: the frames lost cannot be counted without PTS, and the
    // times after it are early by as many: said (they were silently early).
    auto hop = signts::core::read_file((scratch() / "hop.ts").string());
    ASSERT_TRUE(hop);
    const auto is_motion = [](const std::uint8_t* p) { return (((p[1] & 0x1F) << 8) | p[2]) == 0x102; };
    int motion = 0;
    for (std::size_t i = 0; i + 188 <= hop->size(); i += 188) motion += is_motion(hop->data() + i);
    ASSERT_GT(motion, 8) << codec;
    std::vector<std::uint8_t> cut;
    int seen = 0;
    for (std::size_t i = 0; i + 188 <= hop->size(); i += 188) {
      const std::uint8_t* p = hop->data() + i;
      if (is_motion(p) && ++seen >= motion / 2 && seen < motion / 2 + 3) continue;  // three, halfway
      cut.insert(cut.end(), p, p + 188);
    }
    ASSERT_TRUE(signts::core::write_file_atomic((scratch() / "hop_cut.ts").string(), cut));
    const CliRun c = run("demux hop_cut.ts -o c.baf --json");
    ASSERT_EQ(c.code, 0) << c.err;
    EXPECT_EQ(json_number(c.out, "losses_without_pts"), 1) << codec << c.out;
    EXPECT_NE(c.err.find("the frame times rebuilt after it are early"), std::string::npos) << c.err;
  }
}

// FFmpeg's CBR output at 1.5 Mbit/s (the sample remuxed with -muxrate) has
// 0.3 s stretches without a null packet whenever the video's I-frame goes
// out. The mux failed a v1 stream there ("not enough null packets ... needs
// about 123.3 kbit/s, null packets give 806.1 kbit/s"): the stretch is longer
// than the pacing's lead, and a cap of the bare peak left no catch-up room.
// Two programmes, as FFmpeg writes them: programme 2's PCR_PID shows its
// second PCR a packet before programme 1's, and bitrate took programme 2's
// clock where the docs (and mux) take the first programme's. A --program
// that the stream does not have is said.
TEST(CliTs, BitrateTimesByTheFirstProgrammeOfThePat) {
  NEED_BINARY();
  if (!have_ffmpeg()) GTEST_SKIP() << "ffmpeg not installed";
  ASSERT_EQ(
      std::system(("ffmpeg -v error -y -f lavfi -i testsrc=size=160x120:rate=25 -f lavfi -i "
                   "sine=f=440:sample_rate=48000 -f lavfi -i smptebars=size=160x120:rate=25 -f lavfi -i "
                   "sine=f=660:sample_rate=48000 -t 2 -map 0:v -map 1:a -map 2:v -map 3:a -c:v mpeg2video "
                   "-b:v 300k -c:a mp2 -b:a 64k -program title=One:st=0:st=1 -program title=Two:st=2:st=3 "
                   "-f mpegts -muxrate 1500k '" +
                   (scratch() / "two.ts").string() + "'")
                      .c_str()),
      0);
  const CliRun b = run("bitrate two.ts --json");
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_NE(b.out.find("PCR_PID of programme 1"), std::string::npos) << b.out;
  const CliRun none = run("bitrate two.ts --program 3 --json");
  ASSERT_EQ(none.code, 0) << none.err;
  EXPECT_NE(none.out.find("programme 3 is not in the stream"), std::string::npos) << none.out;
  // The time base's reason says so too (it said no programme declares a PCR_PID).
  EXPECT_NE(none.out.find("the PID with most PCRs (programme 3 is not in the stream)"), std::string::npos)
      << none.out;
}

// A radio programme first in the PAT, the television programme second: the
// motion went into the radio programme (no video: timed by its audio).
TEST(CliTs, MuxChoosesTheProgrammeWithVideoByDefault) {
  NEED_BINARY();
  if (!have_ffmpeg()) GTEST_SKIP() << "ffmpeg not installed";
  ASSERT_EQ(
      std::system(("ffmpeg -v error -y -f lavfi -i sine=f=660:sample_rate=48000 -f lavfi -i "
                   "testsrc=size=160x120:rate=25 -f lavfi -i sine=f=440:sample_rate=48000 -t 2 -map 0:a "
                   "-map 1:v -map 2:a -c:v mpeg2video -b:v 300k -c:a mp2 -b:a 64k -program "
                   "title=Radio:st=0 -program title=TV:st=1:st=2 -f mpegts -muxrate 1500k '" +
                   (scratch() / "radio_tv.ts").string() + "'")
                      .c_str()),
      0);
  const CliRun m = run("mux radio_tv.ts --motion " + clip() + " -o radio_tv_out.ts --json -q");
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_EQ(json_number(m.out, "program"), 2) << m.out;
  EXPECT_NE(m.out.find("\"start_from\": \"video_pts\""), std::string::npos) << m.out;
  const CliRun radio = run("mux radio_tv.ts --motion " + clip() + " -o radio_out.ts --program 1 --json -q");
  ASSERT_EQ(radio.code, 0) << radio.err;
  EXPECT_EQ(json_number(radio.out, "program"), 1) << "--program still chooses";
}

TEST(CliTs, AnFfmpegCbrFileWithIFrameBurstsCarriesV1) {
  NEED_BINARY();
  if (!have_ffmpeg()) GTEST_SKIP() << "ffmpeg not installed";
  ASSERT_EQ(std::system(("ffmpeg -v error -y -stream_loop 2 -i '" + kSample +
                         "' -map 0 -c copy -muxrate 1500k '" + (scratch() / "cbr15.ts").string() + "'")
                            .c_str()),
            0);
  ASSERT_EQ(run("generate --seconds 10 -o burst.baf").code, 0);
  ASSERT_EQ(run("encode --codec v1 burst.baf -o burst.sgn").code, 0);
  const CliRun m = run("mux cbr15.ts --motion burst.sgn -o burst.ts --json -q");
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_NE(m.out.find("\"mode\": \"replace_nulls\""), std::string::npos) << m.out;
  EXPECT_EQ(json_number(m.out, "units_left"), 0) << m.out;
  ASSERT_EQ(run("demux burst.ts --es back.sgn -q").code, 0);
  const auto sent = signts::core::read_file((scratch() / "burst.sgn").string());
  const auto back = signts::core::read_file((scratch() / "back.sgn").string());
  ASSERT_TRUE(sent && back);
  EXPECT_EQ(*back, *sent);
  EXPECT_EQ(run("bitrate burst.ts --budget motion=" + std::to_string(json_number(m.out, "max_bitrate_kbps")) +
                "k -q")
                .code,
            0);
}

// What mux says of a fallback is in its JSON too, and the output ends with
// whole PES. A motion longer than the TS: "warnings" was empty although
// stderr said that units were left, the count was of PES for packed v4 and
// read as units, and the last PES was cut off at the end of the input
// (demux then warned of a damaged PES in a file just muxed). A --budget under
// the motion's peak, bytes skipped in a damaged input and a cut last packet
// were not said at all; an output that is the input was overwritten.
TEST(CliTs, MuxSaysEveryFallbackInItsJsonAndEndsWithWholePes) {
  NEED_BINARY();
  ASSERT_EQ(run("generate --seconds 10 -o long.baf").code, 0);
  // In insert mode too (a PES begun at the input's end was cut there: demux
  // called the fresh file damaged), and frames_left counts what a receiver
  // misses (a split PES's last unit, begun and not finished, was counted as carried).
  for (const std::string mode : {"", " --insert"})
    for (const char* codec : {"v1", "v4"}) {
      ASSERT_EQ(run(std::string("encode --codec ") + codec + " long.baf -o long.sgn").code, 0);
      const CliRun m = run("mux '" + kSample + "' --motion long.sgn -o long.ts --json" + mode);
      ASSERT_EQ(m.code, 0) << m.err;
      EXPECT_GT(json_number(m.out, "units_left"), 0) << codec;
      EXPECT_GT(json_number(m.out, "frames_left"), 100) << codec;
      const auto w = m.out.find("\"warnings\"");
      ASSERT_NE(w, std::string::npos);
      EXPECT_NE(m.out.find("the input ends before the last", w), std::string::npos) << codec << m.out;
      EXPECT_NE(m.err.find(std::string(codec) == "v4" ? " PES, " : " units, "), std::string::npos) << m.err;
      const CliRun d = run("demux long.ts --es back.sgn --json");
      ASSERT_EQ(d.code, 0) << d.err;
      EXPECT_EQ(json_number(d.out, "pes_dropped"), 0) << codec << mode << ": the output ends in a cut PES";
      EXPECT_EQ(d.err.find("damaged"), std::string::npos) << d.err;
      EXPECT_EQ(json_number(d.out, "frames") + json_number(m.out, "frames_left"), 250) << codec << mode;
    }
  const CliRun low = run("mux '" + kSample + "' --motion long.sgn -o low.ts --budget 1k --json");
  ASSERT_EQ(low.code, 0) << low.err;
  EXPECT_NE(low.err.find("is under the motion's peak"), std::string::npos) << low.err;
  EXPECT_NE(low.out.find("is under the motion's peak"), std::string::npos);
  // The sample cut 77 bytes into a packet, with 100 bytes of junk in front.
  const auto sample = signts::core::read_file(kSample);
  ASSERT_TRUE(sample);
  std::vector<std::uint8_t> cut(100, 0x55);
  cut.insert(cut.end(), sample->begin(), sample->begin() + 188 * 2000 + 77);
  ASSERT_TRUE(signts::core::write_file_atomic((scratch() / "cut.ts").string(), cut));
  const CliRun c = run("mux cut.ts --motion long.sgn -o cutout.ts --json");
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_NE(c.err.find("100 bytes skipped to find the packets (before the first packet)"), std::string::npos)
      << c.err;
  EXPECT_NE(c.err.find("the input ends in a cut packet: its 77 bytes are not in the output"),
            std::string::npos)
      << c.err;
  EXPECT_NE(c.out.find("its 77 bytes"), std::string::npos);
  // demux says the same, in its JSON too (its warnings were on stderr only,
  // and its errors had no bytes skipped or cut).
  const auto muxed = signts::core::read_file((scratch() / "cutout.ts").string());
  ASSERT_TRUE(muxed);
  std::vector<std::uint8_t> cut2(100, 0x55);
  cut2.insert(cut2.end(), muxed->begin(), muxed->end());
  cut2.insert(cut2.end(), muxed->begin(), muxed->begin() + 77);
  ASSERT_TRUE(signts::core::write_file_atomic((scratch() / "cut2.ts").string(), cut2));
  const CliRun dc = run("demux cut2.ts --es cutback.sgn --json");
  ASSERT_EQ(dc.code, 0) << dc.err;
  EXPECT_EQ(json_number(dc.out, "bytes_skipped"), 100);
  EXPECT_EQ(json_number(dc.out, "trailing_bytes"), 77);
  EXPECT_NE(dc.out.find("\"warnings\": ["), std::string::npos) << dc.out;
  EXPECT_NE(dc.out.find("100 bytes skipped to find the packets"), std::string::npos) << dc.out;
  // An output that is the input (or the motion) is refused, and the input stays.
  const CliRun same = run("mux cut.ts --motion long.sgn -o cut.ts");
  EXPECT_EQ(same.code, 2) << same.err;
  EXPECT_NE(same.err.find("is the input file"), std::string::npos) << same.err;
  EXPECT_EQ(fs::file_size(scratch() / "cut.ts"), cut.size());
  EXPECT_EQ(run("mux cut.ts --motion long.sgn -o long.sgn").code, 2);
  EXPECT_EQ(run("demux long.ts --es long.ts").code, 2);
  // relay onto itself cut the file to what --duration let through.
  const CliRun self = run("relay cut.ts -o ./cut.ts --realtime --duration 0.2");
  EXPECT_EQ(self.code, 2) << self.err;
  EXPECT_NE(self.err.find("is the input file"), std::string::npos) << self.err;
  EXPECT_EQ(fs::file_size(scratch() / "cut.ts"), cut.size());
  // Two outputs on one name shared its temporary and left a mix of both under it.
  const CliRun two = run("demux cutout.ts --es both.out -o both.out");
  EXPECT_EQ(two.code, 2) << two.err;
  EXPECT_NE(two.err.find("-o both.out and --es both.out are the same file"), std::string::npos) << two.err;
  EXPECT_FALSE(fs::exists(scratch() / "both.out"));
}

// Issue 10 item 1 through the CLI: frames skipped are reported on stderr and in
// the JSON, and --strict turns the skip into exit 3.
TEST(CliTs, MuxReportsSkippedFramesAndStrictRefuses) {
  NEED_BINARY();
  ASSERT_EQ(run("encode --codec v1 " + clip() + " -o late.sgn").code, 0);
  const CliRun ok = run("mux '" + kSample + "' --motion late.sgn -o late.ts --insert --start 0 --json");
  // PTS 0 is long before the sample's first PMT (its PCRs start near 1.4 s)...
  if (ok.code != 0) GTEST_SKIP() << "sample clock differs: " << ok.err;
  EXPECT_GT(json_number(ok.out, "frames_skipped"), 0) << ok.out;
  EXPECT_NE(ok.err.find("frames"), std::string::npos) << ok.err;
  const CliRun strict =
      run("mux '" + kSample + "' --motion late.sgn -o late2.ts --insert --start 0 --strict");
  EXPECT_EQ(strict.code, 3);
  EXPECT_EQ(lines(strict.err), 1u) << strict.err;
  EXPECT_FALSE(fs::exists(scratch() / "late2.ts"));
}

// v4 packed in split mode, begun late: the first PES carries two units before
// the stream header (docs/format/ts-carriage.md §1.1). demux gave the first
// decoded frame the PES's PTS (that of the first skipped unit: two frames early)
// and wrote the two units into --es, which `signts info` then refused.
TEST(CliTs, DemuxOfALateV4StartTimesTheFirstFrameAndWritesFromTheHeader) {
  NEED_BINARY();
  ASSERT_TRUE(make_stream("late4", 4, "v4"));
  const CliRun m = run("mux '" + kSample + "' --motion late4.sgn -o late4.ts --start 40000 --json");
  ASSERT_EQ(m.code, 0) << m.err;
  const CliRun d = run("demux late4.ts -o back4.baf --es back4.sgn --json");
  ASSERT_EQ(d.code, 0) << d.err;
  const double before = json_number(d.out, "skipped_before_header");
  if (before == 0) GTEST_SKIP() << "the first PES begins at a header here: " << d.out;
  EXPECT_EQ(run("info back4.sgn").code, 0) << "the .sgn begins with its stream header";
  const CliRun dec = run("decode back4.sgn -o dec4.baf --json");
  EXPECT_EQ(dec.code, 0) << dec.err;
  EXPECT_EQ(dec.err.find("warning"), std::string::npos) << dec.err;
  const auto baf = signts::core::read_file((scratch() / "back4.baf").string());
  ASSERT_TRUE(baf);
  const std::string text(baf->begin(), baf->end());
  const auto at = text.find("\nframe 0 ");
  ASSERT_NE(at, std::string::npos);
  const long long pts0 = std::stoll(text.substr(text.find(' ', at + 9) + 1));
  const double skipped = json_number(m.out, "frames_skipped") + before;
  EXPECT_EQ(pts0, 40000 + static_cast<long long>(skipped) * 3600) << text.substr(at, 40);
  // first_pts / last_pts are the first and last frames' (last_pts was the
  // last PES's, whose PTS is that of its first unit), with -o and --es alone.
  const auto last = text.rfind("\nframe ");
  const std::size_t flags = text.find(' ', last + 7);
  const long long pts_last = std::stoll(text.substr(text.find(' ', flags + 1) + 1));
  for (const std::string& out : {std::string(" -o back4b.baf"), std::string(" --es back4b.sgn")}) {
    const CliRun j = run("demux late4.ts --json" + out);
    ASSERT_EQ(j.code, 0) << j.err;
    EXPECT_EQ(json_number(j.out, "first_pts"), pts0) << out;
    EXPECT_EQ(json_number(j.out, "last_pts"), pts_last) << out;
  }
}

// A variable-rate TS (ffmpeg -c copy without -muxrate writes no null packet):
// the mux inserts the motion, says so, and reports "mode": "insert"; with
// nulls it replaces them; --replace-nulls refuses the variable-rate input.
TEST(CliTs, MuxInsertsIntoAVariableRateInputUnlessReplaceNullsIsGiven) {
  NEED_BINARY();
  if (!have_ffmpeg()) GTEST_SKIP() << "ffmpeg not installed";
  ASSERT_EQ(std::system(("ffmpeg -v error -y -i '" + kSample + "' -map 0 -c copy '" +
                         (scratch() / "vbr.ts").string() + "'")
                            .c_str()),
            0);
  ASSERT_EQ(run("encode --codec v4 " + clip() + " -o vbr.sgn").code, 0);
  const CliRun cbr = run("mux '" + kSample + "' --motion vbr.sgn -o cbr_out.ts --json");
  ASSERT_EQ(cbr.code, 0) << cbr.err;
  EXPECT_NE(cbr.out.find("\"mode\": \"replace_nulls\""), std::string::npos) << cbr.out;
  EXPECT_EQ(cbr.err.find("variable-rate"), std::string::npos) << cbr.err;
  const CliRun vbr = run("mux vbr.ts --motion vbr.sgn -o vbr_out.ts --json");
  ASSERT_EQ(vbr.code, 0) << vbr.err;
  EXPECT_NE(vbr.out.find("\"mode\": \"insert\""), std::string::npos) << vbr.out;
  EXPECT_EQ(json_number(vbr.out, "nulls_replaced"), 0);
  EXPECT_GT(json_number(vbr.out, "packets_written"), json_number(vbr.out, "packets_in"));
  EXPECT_NE(vbr.err.find("vbr.ts: no null packet in the first"), std::string::npos) << vbr.err;
  EXPECT_NE(vbr.err.find("variable-rate"), std::string::npos) << vbr.err;
  const CliRun back = run("demux vbr_out.ts --es back.sgn --json");
  ASSERT_EQ(back.code, 0) << back.err;
  const auto sent = signts::core::read_file((scratch() / "vbr.sgn").string());
  const auto got = signts::core::read_file((scratch() / "back.sgn").string());
  ASSERT_TRUE(sent && got);
  EXPECT_EQ(*got, *sent);
  const CliRun strict = run("mux vbr.ts --motion vbr.sgn --replace-nulls -o vbr_refused.ts");
  EXPECT_EQ(strict.code, 3);
  EXPECT_EQ(lines(strict.err), 1u) << strict.err;
  EXPECT_NE(strict.err.find("try --insert"), std::string::npos) << strict.err;
  EXPECT_FALSE(fs::exists(scratch() / "vbr_refused.ts"));
  EXPECT_EQ(run("mux vbr.ts --motion vbr.sgn --insert --replace-nulls -o x.ts").code, 2);
  // A file played out in real time is still a file: inserted into the same way.
  const CliRun rt = run("mux vbr.ts --motion vbr.sgn --realtime -o vbr_rt.ts --json");
  ASSERT_EQ(rt.code, 0) << rt.err;
  EXPECT_NE(rt.out.find("\"mode\": \"insert\""), std::string::npos) << rt.out;
}

// Motion longer than the TS goes in up to the end of the input, with a warning
// that says how much was left (as ffmpeg and TSDuck's inject); --strict fails.
TEST(CliTs, MotionLongerThanTheTsIsCarriedToItsEndUnlessStrict) {
  NEED_BINARY();
  ASSERT_TRUE(make_stream("long", 8, "v1"));
  const CliRun m = run("mux '" + kSample + "' --motion long.sgn -o long.ts --json");
  ASSERT_EQ(m.code, 0) << m.err;
  const double left = json_number(m.out, "units_left");
  EXPECT_GT(left, 25);  // the sample is 5 s long
  EXPECT_LT(left, 150);
  EXPECT_NE(m.err.find("the input ends before the last"), std::string::npos) << m.err;
  EXPECT_NE(m.err.find("of the clip's 8.00 s"), std::string::npos) << m.err;
  const CliRun d = run("demux long.ts -o long_back.baf --json");
  ASSERT_EQ(d.code, 0) << d.err;
  // v1: a frame an access unit, none cut; the units left include repeated headers.
  const double frames = json_number(d.out, "frames");
  EXPECT_LT(frames, 200);
  EXPECT_GE(frames + left, 200);
  EXPECT_LE(frames + left, 208);
  const CliRun strict = run("mux '" + kSample + "' --motion long.sgn -o long2.ts --strict");
  EXPECT_EQ(strict.code, 3);
  EXPECT_EQ(lines(strict.err), 1u) << strict.err;
  EXPECT_NE(strict.err.find("longer than the TS"), std::string::npos) << strict.err;
  EXPECT_FALSE(fs::exists(scratch() / "long2.ts"));
  EXPECT_EQ(run("mux '" + kSample + "' --motion long.sgn -o long3.ts --strict --truncate").code, 2);
  // v4 (split payloads): the unit the end of the input leaves unfinished is not
  // a loss; demux drops it quietly (-v says so).
  ASSERT_EQ(run("encode --codec v4 long.baf -o long4.sgn").code, 0);
  ASSERT_EQ(run("mux '" + kSample + "' --motion long4.sgn -o long4.ts -q").code, 0);
  const CliRun d4 = run("demux long4.ts -o long4_back.baf --json");
  ASSERT_EQ(d4.code, 0) << d4.err;
  EXPECT_EQ(d4.err, "");
  EXPECT_EQ(json_number(d4.out, "partial_units_dropped"), 0);
  EXPECT_LE(json_number(d4.out, "units_cut_at_end"), 1);
  EXPECT_GT(json_number(d4.out, "frames"), 100);
}

// A TS muxed twice carries two motion streams: the second mux says it adds
// one beside the first, demux says there is another and takes the first, and
// --pid takes the second, which gives back the second clip.
// Decision 0020 addendum: a TS whose few null packets cannot carry the motion
// (here the bundled sample with 49 of every 50 nulls dropped: fewer null
// kbit/s in its first second than the motion announces) is inserted into, as
// one without nulls, and says so; from a pipe it gives the same bytes.
// --replace-nulls still replaces nulls only, and fails.
TEST(CliTs, TooFewNullPacketsAreInsertedIntoFromAFileOrAPipe) {
  NEED_BINARY();
  const auto bytes = signts::core::read_file(kSample);
  ASSERT_TRUE(bytes.ok());
  std::vector<std::uint8_t> few;
  std::size_t nulls = 0;
  for (std::size_t i = 0; i + 188 <= bytes->size(); i += 188) {
    const std::uint8_t* p = bytes->data() + i;
    const bool null = ((p[1] & 0x1F) << 8 | p[2]) == 0x1FFF;
    if (null && nulls++ % 50 != 0) continue;
    few.insert(few.end(), p, p + 188);
  }
  {
    std::ofstream f(scratch() / "few_nulls.ts", std::ios::binary);
    f.write(reinterpret_cast<const char*>(few.data()), static_cast<std::streamsize>(few.size()));
  }
  ASSERT_EQ(run("encode --codec v1 " + clip() + " -o few.sgn").code, 0);
  const CliRun m = run("mux few_nulls.ts --motion few.sgn -o few_out.ts --json");
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_NE(m.out.find("\"mode\": \"insert\""), std::string::npos) << m.out;
  EXPECT_NE(m.err.find("null packets in the first"), std::string::npos) << m.err;
  EXPECT_NE(m.err.find("under the motion's"), std::string::npos) << m.err;
  const CliRun d = run("demux few_out.ts --es few_back.sgn --json");
  ASSERT_EQ(d.code, 0) << d.err;
  EXPECT_NE(d.out.find("\"pes_dropped\": 0"), std::string::npos) << d.out;
  const CliRun piped = run("mux - --motion few.sgn -o - -q < few_nulls.ts");
  ASSERT_EQ(piped.code, 0) << piped.err;
  const auto file_bytes = signts::core::read_file((scratch() / "few_out.ts").string()).value();
  EXPECT_TRUE(piped.out == std::string(file_bytes.begin(), file_bytes.end())) << "the pipe gives other bytes";
  const CliRun strict = run("mux few_nulls.ts --motion few.sgn -o few_strict.ts --replace-nulls");
  EXPECT_EQ(strict.code, 3);
  EXPECT_NE(strict.err.find("not enough null packets"), std::string::npos) << strict.err;
  EXPECT_FALSE(fs::exists(scratch() / "few_strict.ts"));
}

// A TS that ends before frame 0 is due (tsduck's test-137: 1.2 s of video whose
// first PTS lies past its last PCR) carries nothing: exit 3 and no output file,
// not a "signed" file without signing.
TEST(CliTs, MuxThatCanCarryNothingFailsWithoutAnOutputFile) {
  NEED_BINARY();
  const std::string in = shared_ts("tsduck-test__test-137.ts");
  if (in.empty()) GTEST_SKIP() << "no shared data";
  ASSERT_EQ(run("encode --codec v4 " + clip() + " -o nothing.sgn").code, 0);
  const CliRun m = run("mux '" + in + "' --motion nothing.sgn -o nothing.ts");
  EXPECT_EQ(m.code, 3) << m.err;
  EXPECT_NE(m.err.find("nothing carried; give --start PTS"), std::string::npos) << m.err;
  EXPECT_FALSE(fs::exists(scratch() / "nothing.ts"));
}

// docs/tools/mux.md: --motion takes any motion file, as encode does (a .pose
// of real signing is imported and encoded), and a file that is no motion at
// all gets one line saying so.
TEST(CliTs, MuxTakesAnyMotionFileAndNamesOneThatIsNone) {
  NEED_BINARY();
  const std::string pose = std::string(SIGNTS_SOURCE_DIR) + "/samples/sgg_essen.pose";
  const CliRun m = run("mux '" + kSample + "' --motion '" + pose + "' --codec v4 -o pose.ts --json");
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_GT(json_number(m.out, "pes_count"), 5);
  const CliRun d = run("demux pose.ts -o pose_back.baf --json");
  ASSERT_EQ(d.code, 0) << d.err;
  EXPECT_GT(json_number(d.out, "frames"), 60);  // 3 s at 24 fps, all of it inside the 5 s sample
  const std::string readme = std::string(SIGNTS_SOURCE_DIR) + "/README.md";
  const CliRun bad = run("mux '" + kSample + "' --motion '" + readme + "' -o none.ts");
  EXPECT_EQ(bad.code, 3);
  EXPECT_EQ(lines(bad.err), 1u) << bad.err;
  EXPECT_NE(bad.err.find("README.md: not a motion file"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(scratch() / "none.ts"));
}

TEST(CliTs, MuxingASignedTsAgainAddsAStreamAndBothToolsSaySo) {
  NEED_BINARY();
  ASSERT_EQ(run("generate -o first.baf --seconds 2 --seed 1").code, 0);
  ASSERT_EQ(run("generate -o second.baf --seconds 2 --seed 2").code, 0);
  ASSERT_EQ(run("encode --codec v1 first.baf -o first.sgn").code, 0);
  ASSERT_EQ(run("encode --codec v1 second.baf -o second.sgn").code, 0);
  const CliRun m1 = run("mux '" + kSample + "' --motion first.sgn -o once.ts --json");
  ASSERT_EQ(m1.code, 0) << m1.err;
  EXPECT_EQ(m1.err.find("already carries"), std::string::npos) << m1.err;
  const CliRun m2 = run("mux once.ts --motion second.sgn -o twice.ts --json");
  ASSERT_EQ(m2.code, 0) << m2.err;
  const int first_pid = static_cast<int>(json_number(m1.out, "pid"));
  const int second_pid = static_cast<int>(json_number(m2.out, "pid"));
  EXPECT_NE(first_pid, second_pid);
  EXPECT_NE(m2.err.find("already carries a motion stream (PID 0x0102"), std::string::npos) << m2.err;
  const CliRun d = run("demux twice.ts -o back1.baf --json");
  ASSERT_EQ(d.code, 0) << d.err;
  EXPECT_EQ(static_cast<int>(json_number(d.out, "pid")), first_pid);
  EXPECT_NE(d.out.find("\"pid\": " + std::to_string(second_pid)), std::string::npos)
      << d.out;  // other_motion_pids
  EXPECT_NE(d.err.find("1 more motion PID in the input: 0x0103 (programme 1)"), std::string::npos) << d.err;
  const CliRun d2 = run("demux twice.ts -o back2.baf --pid " + std::to_string(second_pid));
  ASSERT_EQ(d2.code, 0) << d2.err;
  // Each PID gives back its own stream: decoded, the frames the encoder's stream gives.
  ASSERT_EQ(run("demux twice.ts --es back1.sgn").code, 0);
  ASSERT_EQ(run("demux twice.ts --es back2.sgn --pid " + std::to_string(second_pid)).code, 0);
  for (const char* n : {"first", "second", "back1", "back2"})
    ASSERT_EQ(run(std::string("decode ") + n + ".sgn -o " + n + "_dec.baf").code, 0) << n;
  auto text = [](const std::string& name) {
    return signts::core::read_file((scratch() / name).string()).value();
  };
  EXPECT_EQ(text("back1_dec.baf"), text("first_dec.baf"));
  EXPECT_EQ(text("back2_dec.baf"), text("second_dec.baf"));
  EXPECT_NE(text("back2_dec.baf"), text("first_dec.baf"));
}

// --replace-motion re-signs a signed TS: the old motion stream leaves the PMT,
// its packets become null packets (free for the new motion), and the new
// stream takes its PID, so a receiver tuned to it goes on. Every packet of any
// other PID but the PMT's and the nulls is the input's byte for byte, and the
// output carries one motion stream: the new one. A TS without motion gets the
// motion added, with a warning.
TEST(CliTs, ReplaceMotionReSignsOnTheSamePidAndLeavesTheRestAlone) {
  NEED_BINARY();
  ASSERT_EQ(run("generate -o old.baf --seconds 2 --seed 3").code, 0);
  ASSERT_EQ(run("generate -o new.baf --seconds 2 --seed 4").code, 0);
  ASSERT_EQ(run("encode --codec v1 old.baf -o old.sgn").code, 0);
  ASSERT_EQ(run("encode --codec v4 new.baf -o new.sgn").code, 0);
  ASSERT_EQ(run("decode new.sgn -o new_dec.baf").code, 0);
  const CliRun m1 = run("mux '" + kSample + "' --motion old.sgn -o signed.ts --json");
  ASSERT_EQ(m1.code, 0) << m1.err;
  const int pid = static_cast<int>(json_number(m1.out, "pid"));
  const int pmt_pid = static_cast<int>(json_number(m1.out, "pmt_pid"));
  auto bytes = [](const std::string& name) {
    return signts::core::read_file((scratch() / name).string()).value();
  };
  auto pid_of = [](const std::vector<std::uint8_t>& b, std::size_t at) {
    return ((b[at + 1] & 0x1F) << 8) | b[at + 2];
  };
  for (const char* mode : {"", " --insert"}) {
    SCOPED_TRACE(mode);
    const CliRun m2 =
        run(std::string("mux signed.ts --motion new.sgn --replace-motion -o resigned.ts --json") + mode);
    ASSERT_EQ(m2.code, 0) << m2.err;
    EXPECT_EQ(static_cast<int>(json_number(m2.out, "pid")), pid);
    EXPECT_NE(m2.out.find("\"replaced_pids\": [\n    " + std::to_string(pid)), std::string::npos) << m2.out;
    EXPECT_GT(json_number(m2.out, "replaced_packets"), 10);
    EXPECT_EQ(m2.err.find("already carries"), std::string::npos) << m2.err;
    EXPECT_NE(m2.err.find("taken out; the new one goes on its PID"), std::string::npos) << m2.err;
    const CliRun d = run("demux resigned.ts --es back_new.sgn --json");
    ASSERT_EQ(d.code, 0) << d.err;
    EXPECT_EQ(static_cast<int>(json_number(d.out, "pid")), pid);
    EXPECT_NE(d.out.find("\"other_motion_pids\": []"), std::string::npos) << d.out;
    EXPECT_EQ(d.err.find("more motion PID"), std::string::npos) << d.err;
    ASSERT_EQ(run("decode back_new.sgn -o back_new_dec.baf").code, 0);
    EXPECT_EQ(bytes("back_new_dec.baf"), bytes("new_dec.baf"));
    // The other packets, in order: the input's, byte for byte.
    const auto in = bytes("signed.ts"), out = bytes("resigned.ts");
    auto others = [&](const std::vector<std::uint8_t>& b) {
      std::vector<std::uint8_t> o;
      for (std::size_t at = 0; at + 188 <= b.size(); at += 188) {
        const int p = pid_of(b, at);
        if (p != pid && p != pmt_pid && p != 0x1FFF) o.insert(o.end(), b.begin() + at, b.begin() + at + 188);
      }
      return o;
    };
    EXPECT_EQ(others(in), others(out));
    EXPECT_GT(others(in).size(), 1000u * 188);
    if (std::string(mode).empty()) {
      EXPECT_EQ(in.size(), out.size());
    }
  }
  // Nothing to replace: added beside nothing, with a warning.
  const CliRun m3 = run("mux '" + kSample + "' --motion new.sgn --replace-motion -o plain.ts --json");
  ASSERT_EQ(m3.code, 0) << m3.err;
  EXPECT_NE(m3.err.find("carries no motion stream"), std::string::npos) << m3.err;
  EXPECT_NE(m3.out.find("\"replaced_pids\": []"), std::string::npos) << m3.out;
}

// docs/format/import.md §4.1: `demux -o CLIP.pose` writes the keypoints frame
// by frame (constant memory), the same bytes as `demux -o CLIP.baf` then
// `export -o CLIP.pose`; a failed run leaves no file.
TEST(CliTs, DemuxWritesPoseKeypointsAsExportDoes) {
  NEED_BINARY();
  ASSERT_EQ(run("generate -o kp.baf --seconds 3 --seed 5").code, 0);
  ASSERT_EQ(run("mux '" + kSample + "' --motion kp.baf --codec v4 -o kp.ts -q").code, 0);
  const CliRun d = run("demux kp.ts -o kp_direct.pose --json");
  ASSERT_EQ(d.code, 0) << d.err;
  EXPECT_GT(json_number(d.out, "frames"), 60);
  ASSERT_EQ(run("demux kp.ts -o kp_back.baf -q").code, 0);
  ASSERT_EQ(run("export kp_back.baf -o kp_export.pose").code, 0);
  auto bytes = [](const std::string& name) {
    return signts::core::read_file((scratch() / name).string()).value();
  };
  EXPECT_EQ(bytes("kp_direct.pose"), bytes("kp_export.pose"));
  const CliRun info = run("info kp_direct.pose");
  EXPECT_NE(info.out.find("pose v0.2"), std::string::npos) << info.out;
  const CliRun none = run("demux '" + kSample + "' -o none.pose");
  EXPECT_EQ(none.code, 3);
  EXPECT_FALSE(fs::exists(scratch() / "none.pose"));
}

// Decision 0015: --read-ahead on (a thread reads the file, the reader parses
// its blocks in place) gives the same reports and files as off; a pipe is
// read as before (-v says why), and a bad mode is a usage error.
TEST(CliTs, ReadAheadOnAndOffGiveTheSameResults) {
  NEED_BINARY();
  ASSERT_EQ(run("encode --codec v1 " + clip() + " -o ra.sgn").code, 0);
  std::vector<std::string> ins = {kSample};
  if (const std::string s = shared_ts("tsduck-test__test-064.ts"); !s.empty()) ins.push_back(s);
  for (const std::string& in : ins) {
    std::string outs[2], files[2][2];
    const char* modes[2] = {"on", "off"};
    for (int i = 0; i < 2; ++i) {
      const std::string m = std::string(" --read-ahead ") + modes[i];
      const CliRun mux = run("mux '" + in + "' --motion ra.sgn --insert --truncate --copy-path off -o ra" +
                             modes[i] + ".ts --json" + m);
      ASSERT_EQ(mux.code, 0) << mux.err;
      const CliRun br = run("bitrate ra" + std::string(modes[i]) + ".ts --json" + m);
      ASSERT_EQ(br.code, 0) << br.err;
      const CliRun dm =
          run("demux ra" + std::string(modes[i]) + ".ts --es ra" + modes[i] + ".sgn --json" + m);
      ASSERT_EQ(dm.code, 0) << dm.err;
      outs[i] = mux.out + br.out + dm.out;
      for (int k = 0; k < 2; ++k) {
        const auto f = signts::core::read_file(
            (scratch() / (std::string("ra") + modes[i] + (k == 0 ? ".ts" : ".sgn"))).string());
        ASSERT_TRUE(f);
        files[i][k].assign(f->begin(), f->end());
      }
    }
    const auto strip = [](std::string s) {  // the output names differ
      for (const char* from : {"raon", "raoff"})
        for (std::size_t p; (p = s.find(from)) != std::string::npos;) s.replace(p, std::strlen(from), "ra");
      return s;
    };
    EXPECT_EQ(strip(outs[0]), strip(outs[1])) << in;
    EXPECT_TRUE(files[0][0] == files[1][0]) << in << ": mux output differs with --read-ahead on";
    EXPECT_TRUE(files[0][1] == files[1][1]) << in << ": demuxed stream differs with --read-ahead on";
  }
  const CliRun piped = run("bitrate - --read-ahead on -v < '" + kSample + "'");
  EXPECT_EQ(piped.code, 0) << piped.err;  // a redirected regular file: read ahead
  EXPECT_EQ(piped.err.find("read-ahead off"), std::string::npos) << piped.err;
  // (run() redirects the last command of the line: the pipe's reader)
  const CliRun pipe =
      run("--version > /dev/null; cat '" + kSample + "' | '" + SIGNTS_BIN + "' bitrate - --read-ahead on -v");
  EXPECT_EQ(pipe.code, 0) << pipe.err;
  EXPECT_NE(pipe.err.find("read-ahead off: the input is a pipe"), std::string::npos) << pipe.err;
  EXPECT_EQ(run("bitrate '" + kSample + "' --read-ahead maybe").code, 2);
}

// `bitrate --stream --live`: the live mux's packing as the units arrive
// (ts-carriage.md §1.1, where to cut live), on the bundled real clip encoded with v4: a little
// above the file mux's fewest-packet packing of whole units (within 1 kbit/s on
// every real clip), below one PES a unit (--pack-ms 0). The file mux's default,
// split payloads (§1.2), needs fewer packets than either.
TEST(CliTs, BitrateStreamLivePredictsTheLivePacking) {
  NEED_BINARY();
  const std::string pose = std::string(SIGNTS_SOURCE_DIR) + "/samples/sgg_essen.pose";
  const std::string baf = (scratch() / "essen.baf").string(), sgn = (scratch() / "essen_v4.sgn").string();
  ASSERT_EQ(run("import -q --fps 25 '" + pose + "' -o '" + baf + "'").code, 0);
  ASSERT_EQ(run("encode -q '" + baf + "' --codec v4 -o '" + sgn + "'").code, 0);
  const CliRun file = run("bitrate --stream '" + sgn + "' --pack-mode whole --json");
  const CliRun split = run("bitrate --stream '" + sgn + "' --json");
  const CliRun live = run("bitrate --stream '" + sgn + "' --live --pack-mode whole --json");
  const CliRun unpacked = run("bitrate --stream '" + sgn + "' --pack-ms 0 --json");
  ASSERT_EQ(file.code, 0) << file.err;
  ASSERT_EQ(split.code, 0) << split.err;
  ASSERT_EQ(live.code, 0) << live.err;
  ASSERT_EQ(unpacked.code, 0) << unpacked.err;
  const double f = json_number(file.out, "ts_kbps"), l = json_number(live.out, "ts_kbps"),
               u = json_number(unpacked.out, "ts_kbps"), s = json_number(split.out, "ts_kbps");
  EXPECT_GE(l, f);
  EXPECT_LE(l, f + 1.0);
  EXPECT_LT(l, u * 0.7) << "packing saves a third or more";
  EXPECT_EQ(json_number(live.out, "payload_kbps"), json_number(file.out, "payload_kbps"));
  EXPECT_LT(s, f * 0.95) << "split payloads fill the packets";
  EXPECT_NE(split.out.find("\"pack_mode\": \"split\""), std::string::npos) << split.out;
  EXPECT_NE(file.out.find("\"pack_mode\": \"whole\""), std::string::npos) << file.out;
  EXPECT_NE(unpacked.out.find("\"pack_mode\": null"), std::string::npos) << unpacked.out;
  // Live, split payloads too (the default), near the file's split packing.
  const CliRun live_split = run("bitrate --stream '" + sgn + "' --live --pack-mode split --json");
  ASSERT_EQ(live_split.code, 0) << live_split.err;
  const double ls = json_number(live_split.out, "ts_kbps");
  EXPECT_GE(ls, s);
  EXPECT_LE(ls, s + 0.5);
  const CliRun bad = run("bitrate --stream '" + sgn + "' --pack-mode half");
  EXPECT_EQ(bad.code, 2) << bad.err;
  // Without --stream they mean nothing: said, not ignored.
  const CliRun lone = run("bitrate '" + kSample + "' --live");
  EXPECT_EQ(lone.code, 2);
  EXPECT_NE(lone.err.find("--live goes with --stream"), std::string::npos) << lone.err;
}

// A split payload whose first_unit_offset points past its PES (a damaged or
// hostile stream): demux goes on, skips its units, and says so in one line that
// names the file and the packet where that PES starts, and in the JSON.
TEST(CliTs, DemuxNamesTheFileAndPacketOfABadSplitPayload) {
  NEED_BINARY();
  ASSERT_EQ(run("encode --codec v4 " + clip() + " -o split.sgn").code, 0);
  ASSERT_EQ(run("mux '" + kSample + "' --motion split.sgn -o split.ts -q").code, 0);
  auto ts = signts::core::read_file((scratch() / "split.ts").string());
  ASSERT_TRUE(ts);
  const CliRun clean = run("demux split.ts --es clean.sgn --json");
  ASSERT_EQ(clean.code, 0) << clean.err;
  const auto pid = static_cast<std::uint16_t>(json_number(clean.out, "pid"));
  std::size_t starts = 0, hit = 0;
  for (std::size_t i = 0; i + 188 <= ts->size(); i += 188) {
    std::uint8_t* p = ts->data() + i;
    const auto this_pid = static_cast<std::uint16_t>(((p[1] & 0x1F) << 8) | p[2]);
    // The 5th PES start without an adaptation field: the offset follows its 14-byte PES header.
    if (this_pid != pid || (p[1] & 0x40) == 0 || (p[3] & 0x30) != 0x10 || ++starts != 5) continue;
    ASSERT_NE(p[4 + 14] & 0x80, 0) << "a split payload";
    p[4 + 14] = 0xFF;  // offset 0x7FFE: past the end of the PES
    p[4 + 15] = 0xFE;
    hit = i / 188;
    break;
  }
  ASSERT_GT(hit, 0u);
  ASSERT_TRUE(signts::core::write_file_atomic((scratch() / "bad.ts").string(), *ts));
  const CliRun bad = run("demux bad.ts --es bad.sgn --json");
  EXPECT_EQ(bad.code, 0) << bad.err;
  EXPECT_EQ(json_number(bad.out, "bad_split"), 1);
  EXPECT_EQ(json_number(bad.out, "first_bad_split_packet"), static_cast<double>(hit));
  const std::string line = "bad.ts: 1 split payloads do not fit the unit before them";
  EXPECT_NE(bad.err.find(line), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("packet " + std::to_string(hit)), std::string::npos) << bad.err;
  EXPECT_LT(json_number(bad.out, "frames"), json_number(clean.out, "frames"));
}

// v4 units after a lost one cannot decode until the next key frame (v4.md §7):
// the decoder holds the last pose for them, but demux -o writes only what
// decoded, so that an archive holds no invented frames (a join's held units
// even repeated the previous recording's pose). Every frame written is the
// undamaged stream's frame at the same PTS, and the held units are counted.
TEST(CliTs, DemuxLeavesOutTheFramesAV4DecoderHeldOverALoss) {
  NEED_BINARY();
  ASSERT_TRUE(make_stream("held4", 4, "v4"));
  ASSERT_EQ(run("mux '" + kSample + "' --motion held4.sgn -o held4.ts").code, 0);
  ASSERT_EQ(run("demux held4.ts -o held4_good.baf").code, 0);
  const auto ts = signts::core::read_file((scratch() / "held4.ts").string());
  ASSERT_TRUE(ts);
  // Drop the 8th motion PES (PID 0x102) whole: mid-second, not a key frame's.
  std::vector<std::uint8_t> cut;
  int pes = 0;
  for (std::size_t i = 0; i + 188 <= ts->size(); i += 188) {
    const std::uint8_t* p = ts->data() + i;
    if ((((p[1] & 0x1F) << 8) | p[2]) == 0x102) {
      if (p[1] & 0x40) ++pes;
      if (pes == 8) continue;
    }
    cut.insert(cut.end(), p, p + 188);
  }
  ASSERT_GT(pes, 12);
  ASSERT_TRUE(signts::core::write_file_atomic((scratch() / "held4_cut.ts").string(), cut));
  const CliRun d = run("demux held4_cut.ts -o held4_cut.baf --json");
  ASSERT_EQ(d.code, 0) << d.err;
  EXPECT_GE(json_number(d.out, "held_units"), 1) << d.out;
  EXPECT_NE(d.err.find("their frames are left out, not held"), std::string::npos) << d.err;
  const auto good = signts::codec::read_baf((scratch() / "held4_good.baf").string());
  const auto back = signts::codec::read_baf((scratch() / "held4_cut.baf").string());
  ASSERT_TRUE(good && back);
  EXPECT_EQ(static_cast<double>(back->frames.size()), json_number(d.out, "frames"));
  EXPECT_LT(back->frames.size() + static_cast<std::size_t>(json_number(d.out, "held_units")),
            good->frames.size() + 1);
  std::map<std::int64_t, const signts::codec::Frame*> by_pts;
  for (const auto& f : good->frames) by_pts[f.pts_90k.value_or(-1)] = &f;
  for (const auto& f : back->frames) {
    const auto it = by_pts.find(f.pts_90k.value_or(-2));
    ASSERT_NE(it, by_pts.end()) << "a frame at PTS " << f.pts_90k.value_or(-2) << " the stream never had";
    EXPECT_EQ(it->second->bones, f.bones) << "PTS " << *f.pts_90k;
  }
}

namespace {
// The PTS field of the motion PES (PID 0x102) that starts in packet `p`, or null.
std::uint8_t* motion_pts_field(std::uint8_t* p) {
  if ((((p[1] & 0x1F) << 8) | p[2]) != 0x102 || (p[1] & 0x40) == 0) return nullptr;
  std::size_t k = 4 + ((p[3] & 0x20) != 0 ? 1u + p[4] : 0u);
  if (k + 14 > 188 || p[k] != 0 || p[k + 1] != 0 || p[k + 2] != 1 || (p[k + 7] & 0x80) == 0) return nullptr;
  return p + k + 9;
}
std::int64_t get_pts(const std::uint8_t* b) {
  return (static_cast<std::int64_t>(b[0] & 0x0E) << 29) | (b[1] << 22) | ((b[2] & 0xFE) << 14) | (b[3] << 7) |
         (b[4] >> 1);
}
void set_pts(std::uint8_t* b, std::int64_t v) {
  v &= (std::int64_t{1} << 33) - 1;
  b[0] = static_cast<std::uint8_t>((b[0] & 0xF0) | ((v >> 29) & 0x0E) | 1);
  b[1] = static_cast<std::uint8_t>(v >> 22);
  b[2] = static_cast<std::uint8_t>(((v >> 14) & 0xFE) | 1);
  b[3] = static_cast<std::uint8_t>(v >> 7);
  b[4] = static_cast<std::uint8_t>(((v << 1) & 0xFE) | 1);
}
std::vector<std::int64_t> frame_pts(const std::string& baf) {
  std::vector<std::int64_t> out;
  const auto clip = signts::codec::read_baf((scratch() / baf).string());
  if (clip)
    for (const auto& f : clip->frames) out.push_back(f.pts_90k.value_or(-1));
  return out;
}
}  // namespace

// One flipped bit in one PES's PTS (nothing protects the 33 bits) put a frame
// 49 minutes away and made render's video 50 minutes long; it is now rebuilt
// from the PES around it, with a warning. A real jump (recordings joined), which
// the PES after it confirm, is taken and said.
TEST(CliTs, DemuxRebuildsACorruptPtsAndFollowsAJoin) {
  NEED_BINARY();
  ASSERT_TRUE(make_stream("ptsbit", 3, "v1"));
  ASSERT_EQ(run("mux '" + kSample + "' --motion ptsbit.sgn -o ptsbit.ts").code, 0);
  ASSERT_EQ(run("demux ptsbit.ts -o ptsbit_good.baf").code, 0);
  auto ts = signts::core::read_file((scratch() / "ptsbit.ts").string());
  ASSERT_TRUE(ts);
  std::vector<std::uint8_t> flipped = *ts, shifted = *ts;
  int pes = 0;
  for (std::size_t i = 0; i + 188 <= ts->size(); i += 188) {
    if (std::uint8_t* f = motion_pts_field(flipped.data() + i); f != nullptr && ++pes == 30)
      f[1] ^= 0x40;  // PTS bit 28: 49.7 minutes
    if (std::uint8_t* f = motion_pts_field(shifted.data() + i))
      set_pts(f, get_pts(f) + 60 * 90000);  // the second recording: a minute later
  }
  ASSERT_GT(pes, 40);
  ASSERT_TRUE(signts::core::write_file_atomic((scratch() / "ptsbit_flip.ts").string(), flipped));
  const CliRun d = run("demux ptsbit_flip.ts -o ptsbit_flip.baf --json");
  ASSERT_EQ(d.code, 0) << d.err;
  EXPECT_EQ(json_number(d.out, "pts_outliers"), 1) << d.out;
  EXPECT_EQ(json_number(d.out, "pts_jumps"), 0) << d.out;
  EXPECT_NE(d.err.find("a corrupt PTS"), std::string::npos) << d.err;
  const auto good = frame_pts("ptsbit_good.baf");
  ASSERT_GT(good.size(), 40u);
  EXPECT_EQ(frame_pts("ptsbit_flip.baf"), good);
  // Joined: the same recording, then one a minute later.
  std::vector<std::uint8_t> joined = *ts;
  joined.insert(joined.end(), shifted.begin(), shifted.end());
  ASSERT_TRUE(signts::core::write_file_atomic((scratch() / "ptsbit_join.ts").string(), joined));
  const CliRun j = run("demux ptsbit_join.ts -o ptsbit_join.baf --json");
  ASSERT_EQ(j.code, 0) << j.err;
  EXPECT_EQ(json_number(j.out, "pts_outliers"), 0) << j.out;
  EXPECT_EQ(json_number(j.out, "pts_jumps"), 1) << j.out;
  const auto both = frame_pts("ptsbit_join.baf");
  ASSERT_EQ(both.size(), 2 * good.size());
  for (std::size_t k = 0; k < good.size(); ++k) {
    EXPECT_EQ(both[k], good[k]) << k;
    EXPECT_EQ(both[good.size() + k], good[k] + 60 * 90000) << k;
  }
  // An undamaged stream has neither.
  const CliRun g = run("demux ptsbit.ts -o ptsbit_again.baf --json");
  EXPECT_EQ(json_number(g.out, "pts_outliers"), 0);
  EXPECT_EQ(json_number(g.out, "pts_jumps"), 0);
}

// Null packets that stop (here: moved to another PID after packet 1500) fail a
// v1 mux; the message said "needs about 123 kbit/s, null packets give 532
// kbit/s", which reads as a contradiction. It now says the nulls of the second
// before gave that, too few came since, and what to try; --insert carries it.
TEST(CliTs, NullPacketsThatStopAreSaidAsSuch) {
  NEED_BINARY();
  auto ts = signts::core::read_file(kSample);
  ASSERT_TRUE(ts);
  for (std::size_t k = 0, i = 0; i + 188 <= ts->size(); ++k, i += 188) {
    std::uint8_t* p = ts->data() + i;
    if (k > 1500 && (((p[1] & 0x1F) << 8) | p[2]) == 0x1FFF) p[2] = 0xFE;  // PID 0x1FFE
  }
  ASSERT_TRUE(signts::core::write_file_atomic((scratch() / "fewnull.ts").string(), *ts));
  ASSERT_TRUE(make_stream("fewnull", 3, "v1"));
  const CliRun m = run("mux fewnull.ts --motion fewnull.sgn -o fewnull_out.ts");
  EXPECT_EQ(m.code, 3) << m.err;
  EXPECT_NE(m.err.find("too few came since"), std::string::npos) << m.err;
  EXPECT_NE(m.err.find("try --insert"), std::string::npos) << m.err;
  EXPECT_FALSE(fs::exists(scratch() / "fewnull_out.ts"));
  EXPECT_EQ(run("mux fewnull.ts --motion fewnull.sgn --insert -o fewnull_ins.ts").code, 0);
}

// --pack-ms and --pack-mode shape v4 carriage only; given for v1 they were
// taken in silence.
TEST(CliTs, PackingOptionsForAV1StreamAreWarnedOfAsIgnored) {
  NEED_BINARY();
  ASSERT_TRUE(make_stream("pack1", 2, "v1"));
  const CliRun m = run("mux '" + kSample + "' --motion pack1.sgn --pack-ms 50 -o pack1.ts");
  EXPECT_EQ(m.code, 0) << m.err;
  EXPECT_NE(m.err.find("--pack-ms applies to v4 streams"), std::string::npos) << m.err;
}

// The encoder's options given with a signts stream as the motion were taken in
// silence: the stream is carried as it is (its own codec), and that is said;
// the stream's own codec named is not a mistake.
TEST(CliTs, EncoderOptionsForAStreamAreWarnedOfAsIgnored) {
  NEED_BINARY();
  ASSERT_TRUE(make_stream("enc2", 2, "v2"));
  CliRun m = run("mux '" + kSample + "' --motion enc2.sgn -c v4 --max-error-mm 2 -o enc2.ts");
  EXPECT_EQ(m.code, 0) << m.err;
  EXPECT_NE(m.err.find("enc2.sgn: --codec, --max-error-mm applies to a motion file encoded here, not to a signts "
                       "stream (v2), which is carried as it is: ignored"),
            std::string::npos)
      << m.err;
  m = run("mux '" + kSample + "' --motion enc2.sgn -c v2 -o enc2b.ts");
  EXPECT_EQ(m.code, 0) << m.err;
  EXPECT_EQ(m.err.find("carried as it is"), std::string::npos) << m.err;
  m = run("bitrate --stream enc2.sgn --codec v4");
  EXPECT_EQ(m.code, 0) << m.err;
  EXPECT_NE(m.err.find("--codec applies to a motion file encoded here"), std::string::npos) << m.err;
}
