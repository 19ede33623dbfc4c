// SPDX-License-Identifier: MIT
// Mux -> demux on every real capture in ../shared/data/ts, with the packet,
// PMT, timing and FFmpeg cross-checks. Files that cannot carry motion are
// skipped with the reason (no PCR, no programme, ...).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "cli_run.hpp"
#include "mux_check.hpp"
#include "signts/core/file.hpp"
#include "signts/ts/bitrate.hpp"
#include "signts/ts/carriage.hpp"
#include "test_data.hpp"
#include "tr101290.hpp"

using namespace signts::ts;
using namespace signts::ts::test;
namespace fs = std::filesystem;

namespace {
struct Prepared {
  std::vector<std::uint8_t> input;
  std::vector<MotionUnit> units;
  MuxConfig cfg;
  std::string skip;  // non-empty: why this file cannot carry motion
  std::uint8_t pmt_version = 0;
};

// Sizes the clip from a bitrate pass: a 25 fps clip as long as the file,
// using at most half of the nulls (or insert mode when there are none).
Prepared prepare(const std::string& path) {
  Prepared p;
  auto bytes = signts::core::read_file(path);
  if (!bytes) return p.skip = "cannot read: " + bytes.error().message(), p;
  p.input = std::move(*bytes);
  MemorySource src(p.input);
  auto reader = PacketReader::open(src);
  if (!reader) return p.skip = "not a TS: " + reader.error().detail, p;
  auto rep = analyze_bitrate(*reader, {});
  if (!rep) return p.skip = rep.error().message(), p;
  const double fps = 25;
  if (rep->time_base != TimeBase::Pcr) {  // no PCR: mux times it on PTS/DTS; size unknown, so insert
    p.units = make_units(60, fps, 150);
    p.cfg.mode = MuxMode::Insert;
    p.cfg.truncate_at_end = true;
    p.cfg.max_bitrate_bps = 100'000;
    return p;
  }
  const bool insert = rep->null_bps < 60'000;
  const double room_bps = insert ? 200'000 : rep->null_bps * 0.5;
  const double packets_per_unit = std::max(1.0, room_bps / 1504 / fps);
  const auto max_size = static_cast<std::size_t>(std::max(20.0, packets_per_unit * 184 - 14));
  p.units = make_units(static_cast<std::size_t>(rep->duration_s * fps) + 30, fps,
                       std::min<std::size_t>(max_size, 2000));
  p.cfg.mode = insert ? MuxMode::Insert : MuxMode::ReplaceNulls;
  p.cfg.truncate_at_end = true;  // the clip is a little longer than the file
  p.cfg.max_bitrate_bps = room_bps;
  return p;
}

std::string run_capture(const std::string& cmd) {
  std::string out;
  if (FILE* f = ::popen(cmd.c_str(), "r")) {
    char buf[4096];
    while (std::size_t n = std::fread(buf, 1, sizeof buf, f)) out.append(buf, n);
    ::pclose(f);
  }
  return out;
}

// In a directory removed when the test binary exits.
fs::path scratch(const std::string& name) {
  static const signts::test::ScratchDir dir("mux_real");
  return dir.path() / name;
}

// "codec_type,id" of every stream ffprobe sees (programme listings folded in).
std::set<std::string> probe_streams(const fs::path& f) {
  std::istringstream in(run_capture("ffprobe -v error -show_entries stream=codec_type,id -of csv=p=0 '" +
                                    f.string() + "' 2>/dev/null"));
  std::set<std::string> lines;
  for (std::string l; std::getline(in, l);) {
    while (!l.empty() && l.back() == ',') l.pop_back();
    if (!l.empty()) lines.insert(l);
  }
  return lines;
}

// FFmpeg's view of the audio and video packets ("-map 0:v? -map 0:a?", or
// one stream by PID when FFmpeg cannot copy some stream of the input at all).
std::string framemd5(const fs::path& f, const std::string& map = "-map 0:v? -map 0:a?",
                     const std::string& input_options = "") {
  return run_capture("ffmpeg -v error " + input_options + "-i '" + f.string() + "' " + map +
                     " -c copy -f framemd5 - 2>/dev/null");
}

std::vector<std::string> av_pids(const fs::path& f) {
  std::vector<std::string> out;
  for (const std::string& s : probe_streams(f))
    if (s.rfind("video,", 0) == 0 || s.rfind("audio,", 0) == 0) out.push_back(s.substr(6));
  return out;
}

// The documented reasons a file cannot carry motion (docs/tools/mux.md): no
// clock to time it, or no programme to put it in. Any other error fails.
bool cannot_carry(const signts::core::Error& e) {
  return e.code == signts::core::ErrorCode::NoPcr || e.code == signts::core::ErrorCode::NotFound;
}

// The bundled sample is always there and must carry motion, so every run of
// these tests compares at least one file end to end.
bool must_carry(const std::string& path) { return path == signts::test::sample_path("broadcast_cbr.ts"); }

class RealMux : public ::testing::TestWithParam<std::string> {};
}  // namespace

// Skips with the reason, except for the file that must carry motion.
#define SKIP_UNLESS_REQUIRED(path, why)    \
  do {                                     \
    if (must_carry(path)) FAIL() << (why); \
    GTEST_SKIP() << (why);                 \
  } while (0)

// Declares `p` (the prepared input) and `r` (the mux run) for `path`, or skips
// for a documented reason ("cannot carry"); any other mux error fails.
#define MUX_OR_SKIP(path, name, p, r)                                                   \
  Prepared p = prepare(path);                                                           \
  if (!p.skip.empty()) SKIP_UNLESS_REQUIRED(path, name + ": " + p.skip);                \
  auto r = run_mux(p.input, p.units, p.cfg);                                            \
  if (!r && cannot_carry(r.error()))                                                    \
    SKIP_UNLESS_REQUIRED(path, name + ": cannot carry motion: " + r.error().message()); \
  ASSERT_TRUE(r) << name << ": " << r.error().message()

TEST_P(RealMux, RoundTripLeavesEverythingElseAndMeetsTiming) {
  const std::string path = GetParam();
  const std::string name = fs::path(path).filename().string();
  MUX_OR_SKIP(path, name, p, r);
  if (r->stats.pes_count == 0)
    SKIP_UNLESS_REQUIRED(path, name +
                                   ": the file ends before PTS - 1 s of its first video frame (video PTS "
                                   "runs far ahead of the PCR), so frame 0 cannot be delivered");
  EXPECT_EQ(r->stats.units_skipped + r->stats.pes_count + r->stats.units_left, p.units.size()) << name;
  const bool insert = p.cfg.mode == MuxMode::Insert;
  expect_round_trip(r->bytes, p.units, r->stats, name);
  expect_untouched(p.input, r->bytes, r->stats, insert, name);
  if (r->stats.clock != "pts")  // without PCR in the output there is no arrival time to check
    expect_arrival_window(r->bytes, r->stats, insert ? 0.1 : 0.0, name);
  RecordProperty("mode", insert ? "insert" : "replace");
}

TEST_P(RealMux, FfprobeSeesTheSameStreamsPlusOursAndIdenticalAudioVideo) {
  const std::string path = GetParam();
  const std::string name = fs::path(path).filename().string();
  if (std::system("ffprobe -version >/dev/null 2>&1") != 0) GTEST_SKIP() << "ffprobe not installed";
  MUX_OR_SKIP(path, name, p, r);
  const fs::path out = scratch(name);
  ASSERT_TRUE(signts::core::write_file_atomic(out.string(), r->bytes));
  auto before = probe_streams(path), after = probe_streams(out);
  char ours[32];
  std::snprintf(ours, sizeof ours, "data,0x%x", r->stats.pid);
  before.insert(ours);
  // A damaged capture whose every PMT copy fails its CRC (mux rebuilt it by
  // majority, psi_repaired): FFmpeg guesses the input's streams from its
  // packets, ghosts from damaged headers included, and takes its start time
  // from them. The output carries the repaired PMT, so FFmpeg sees no stream
  // the input lacked, and the same packets at their own timestamps (-copyts).
  const bool damaged_psi = r->stats.psi_repaired > 0;
  if (damaged_psi) {
    for (const std::string& s : after) EXPECT_TRUE(before.count(s)) << name << ": new stream " << s;
  } else {
    EXPECT_EQ(after, before) << name;
  }
  int compared = 0;
  if (const std::string md5_in = damaged_psi ? std::string() : framemd5(path); !md5_in.empty()) {
    EXPECT_EQ(framemd5(out), md5_in) << name << ": FFmpeg demuxes different audio/video packets";
    ++compared;
  } else {  // FFmpeg refuses some stream of this input: compare stream by stream (first 4)
    const std::string opts = damaged_psi ? "-copyts " : "";
    for (const std::string& pid : av_pids(out)) {
      const std::string in_md5 = framemd5(path, "-map 0:i:" + pid, opts);
      if (in_md5.empty()) continue;
      EXPECT_EQ(framemd5(out, "-map 0:i:" + pid, opts), in_md5) << name << " PID " << pid;
      if (++compared == 4) break;
    }
  }
  if (damaged_psi) {
    EXPECT_GT(compared, 0) << name;
  }
  // Some captures hold no audio/video packet FFmpeg can copy (a teletext PID
  // only, say); the bundled sample has both.
  if (must_carry(path)) {
    EXPECT_GT(compared, 0) << name << ": FFmpeg compared no stream";
  }
  RecordProperty("framemd5_compared", compared);
  fs::remove(out);
}

namespace {
// Every capture in ../shared/data/ts, and the bundled sample, which a fresh
// clone always has.
std::vector<std::string> real_files() {
  auto files = shared_ts_files();
  files.push_back(signts::test::sample_path("broadcast_cbr.ts"));
  return files;
}
std::string test_name(const ::testing::TestParamInfo<std::string>& info) {
  std::string n = fs::path(info.param).stem().string();
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}
}  // namespace

// Split payloads (docs/format/ts-carriage.md §1.2) through every real capture:
// the clip's units framed as v4 access units (a stream header every 25), their
// stream cut into PES that fill whole packets. The demuxer gives back a piece of
// the stream that starts and ends at unit boundaries: all of it, or from the
// header the mux could begin at (a late first PMT) to the last unit it could
// send; no unit is cut, and every PES and finished unit is in its window.
TEST_P(RealMux, SplitPayloadsComeBackWholeAndInTime) {
  const std::string path = GetParam();
  const std::string name = fs::path(path).filename().string();
  Prepared p = prepare(path);
  if (!p.skip.empty()) SKIP_UNLESS_REQUIRED(path, name + ": " + p.skip);
  std::vector<MotionUnit> units;
  std::vector<std::uint8_t> stream;
  for (std::size_t i = 0; i < p.units.size(); ++i) {
    const MotionUnit& u = p.units[i];
    if (i % 25 == 0) {
      const std::vector<std::uint8_t> header{1, 0, 6, 'S', 'G', 'N', 'T', 4, static_cast<std::uint8_t>(i)};
      units.push_back({header, u.pts_offset_90k, true});
    }
    std::vector<std::uint8_t> au{2, static_cast<std::uint8_t>(u.payload.size() >> 8),
                                 static_cast<std::uint8_t>(u.payload.size())};
    au.insert(au.end(), u.payload.begin(), u.payload.end());
    units.push_back({std::move(au), u.pts_offset_90k, false});
  }
  for (const MotionUnit& u : units) stream.insert(stream.end(), u.payload.begin(), u.payload.end());
  pack_units_split(units, 120);
  auto r = run_mux(p.input, units, p.cfg);
  if (!r && cannot_carry(r.error()))
    SKIP_UNLESS_REQUIRED(path, name + ": cannot carry motion: " + r.error().message());
  ASSERT_TRUE(r) << name << ": " << r.error().message();
  if (r->stats.pes_count == 0) GTEST_SKIP() << name << ": no frame can be delivered (see above)";
  auto d = run_demux(r->bytes);
  ASSERT_TRUE(d) << name << ": " << d.error().message();
  std::vector<std::uint8_t> got;
  for (const DemuxedUnit& u : d->units) got.insert(got.end(), u.payload.begin(), u.payload.end());
  ASSERT_FALSE(got.empty()) << name;
  EXPECT_EQ(d->stats.bad_split, 0u) << name;
  EXPECT_EQ(d->stats.partial_units_dropped, 0u) << name;
  EXPECT_LE(d->stats.units_cut_at_end, r->stats.units_left > 0 ? 1u : 0u) << name;
  EXPECT_EQ(d->stats.cc_errors, 0u) << name;
  // The unit boundaries of the stream; `got` is the stream from one to a later one.
  std::vector<std::size_t> bounds{0};
  for (std::size_t o = 0; o + 3 <= stream.size();) {
    o += 3 + ((static_cast<std::size_t>(stream[o + 1]) << 8) | stream[o + 2]);
    bounds.push_back(o);
  }
  const auto at = std::search(stream.begin(), stream.end(), got.begin(), got.end());
  ASSERT_NE(at, stream.end()) << name << ": the demuxed units are not a piece of the stream";
  const auto from = static_cast<std::size_t>(at - stream.begin());
  EXPECT_TRUE(std::binary_search(bounds.begin(), bounds.end(), from)) << name;
  EXPECT_TRUE(std::binary_search(bounds.begin(), bounds.end(), from + got.size())) << name;
  if (r->stats.units_skipped == 0) {
    EXPECT_EQ(from, 0u) << name;
  }
  if (r->stats.units_left == 0) {
    EXPECT_EQ(from + got.size(), stream.size()) << name;
  }
  const bool insert = p.cfg.mode == MuxMode::Insert;
  expect_untouched(p.input, r->bytes, r->stats, insert, name);
  if (r->stats.clock != "pts") expect_arrival_window(r->bytes, r->stats, insert ? 0.1 : 0.0, name);
}

INSTANTIATE_TEST_SUITE_P(SharedData, RealMux, ::testing::ValuesIn(real_files()), test_name);

// ETSI TR 101 290 priority 1 and 2 (tests/ts/tr101290.hpp): for every
// indicator, the mux output has no more errors than its input had.
TEST_P(RealMux, AddsNoTr101290ErrorTheInputDidNotHave) {
  const std::string path = GetParam();
  const std::string name = fs::path(path).filename().string();
  MUX_OR_SKIP(path, name, p, r);
  const std::size_t rec = r->stats.format.record_size, pre = r->stats.format.prefix;
  const auto before = check_tr101290(p.input, rec, pre);
  const auto after = check_tr101290(r->bytes, rec, pre);
  const auto b = before.fields(), a = after.fields();
  for (std::size_t k = 0; k < a.size(); ++k)
    EXPECT_LE(a[k].second, b[k].second)
        << name << ": " << a[k].first << "\n  in:  " << before.describe() << "\n  out: " << after.describe();
  EXPECT_EQ(after.timed, before.timed) << name;
  RecordProperty("tr101290_in", before.describe());
}

// Issue 10 item 7: how many of the real captures carry motion end to end, and
// why each of the others cannot (printed; the reasons must be real limits).
TEST(RealMuxSummary, CountsTheFilesThatCarryMotionAndWhyOthersCannot) {
  const auto files = shared_ts_files();
  if (files.empty()) GTEST_SKIP() << "no ../shared/data/ts";
  int carried = 0;
  std::string others;
  for (const std::string& path : files) {
    const std::string name = fs::path(path).filename().string();
    Prepared p = prepare(path);
    std::string why = p.skip;
    if (why.empty()) {
      auto r = run_mux(p.input, p.units, p.cfg);
      if (!r)
        why = r.error().message();
      else if (r->stats.pes_count == 0)
        why = "the file ends before its first reachable frame can be delivered";
      else if (auto d = run_demux(r->bytes); d && d->units.size() == r->stats.pes_count)
        ++carried;
      else
        why = "demux did not give the units back";
    }
    if (!why.empty()) {
      others += "\n  " + name + ": " + why;
      EXPECT_EQ(why.find("demux did not"), std::string::npos) << name;
    }
  }
  std::printf("%d of %zu files carry motion through mux and demux; the others:%s\n", carried, files.size(),
              others.c_str());
  RecordProperty("carried", carried);
  EXPECT_GE(carried, static_cast<int>(files.size()) - 6);
}
