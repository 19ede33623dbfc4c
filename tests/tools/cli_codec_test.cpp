// SPDX-License-Identifier: MIT
// CLI cases for generate, encode, decode, eval and info.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "signts/codec/baf.hpp"
#include "signts/codec/stream.hpp"
#include "test_data.hpp"

using signts::test::run_signts;
using signts::test::ScratchDir;
using Json = nlohmann::json;

namespace {
int count_lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }
}  // namespace

TEST(Cli, HelpAndVersionExitZero) {
  ScratchDir d("cli_help");
  auto r = run_signts(d, "--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("Commands:"), std::string::npos);
  for (const char* cmd : {"generate", "encode", "decode", "eval", "info"}) {
    auto h = run_signts(d, std::string(cmd) + " --help");
    EXPECT_EQ(h.exit_code, 0) << cmd;
    EXPECT_NE(h.out.find("Usage: signts " + std::string(cmd)), std::string::npos) << cmd;
  }
  auto v = run_signts(d, "--version");
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_NE(v.out.find("stream format 1"), std::string::npos);
}

TEST(Cli, BadOptionOrCommandIsAUsageError) {
  ScratchDir d("cli_usage");
  auto r = run_signts(d, "encode --no-such-option x.baf -o y.sgn");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unknown option --no-such-option"), std::string::npos);
  EXPECT_EQ(run_signts(d, "frobnicate").exit_code, 2);
  EXPECT_EQ(run_signts(d, "eval --codec v9 x.baf").exit_code, 2);
  EXPECT_EQ(run_signts(d, "generate --seconds -3 -o x.baf").exit_code, 2);
  // Options another codec would take were accepted and ignored; a range error
  // names its option.
  ASSERT_EQ(run_signts(d, "generate --seconds 1 -o g.baf").exit_code, 0);
  for (const char* cmd :
       {"encode --codec v4 --kbps 5 --max-error-mm 2 g.baf -o y.sgn",
        "encode --codec v1 --threshold 0.1 g.baf -o y.sgn", "eval --codec v4 --zero-interval 0.1 g.baf"}) {
    auto u = run_signts(d, cmd);
    EXPECT_EQ(u.exit_code, 2) << cmd << ": " << u.err;
  }
  auto range = run_signts(d, "encode --codec v4 --max-error-mm 100 g.baf -o y.sgn");
  EXPECT_EQ(range.exit_code, 2);
  EXPECT_NE(range.err.find("--max-error-mm: max error must be in"), std::string::npos) << range.err;
}

TEST(Cli, GenerateEncodeDecodeEvalWorkAsWritten) {
  ScratchDir d("cli_chain");
  ASSERT_EQ(run_signts(d, "generate --seconds 10 -o clip.baf").exit_code, 0);
  ASSERT_EQ(run_signts(d, "encode --codec v1 clip.baf -o clip.sgn").exit_code, 0);
  EXPECT_EQ(std::filesystem::file_size(d.file("clip.sgn")),
            250 * 503 + 10 * 1270u);  // AUs + a header each second
  ASSERT_EQ(run_signts(d, "decode clip.sgn -o out.baf").exit_code, 0);
  auto e = run_signts(d, "eval --codec v1 clip.baf --json");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const Json j = Json::parse(e.out);
  for (const char* key : {"codec", "frames", "fps", "es_kbps_mean", "es_kbps_peak", "orient_deg_max",
                          "tip_mm_max", "tip_mm_p99", "shell_mm_max", "shell_mm_p99", "face_mm_max",
                          "encode_us_per_frame", "decode_us_per_frame", "groups"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["codec"], "v1");
  EXPECT_EQ(j["frames"], 250);
  EXPECT_DOUBLE_EQ(j["es_kbps_mean"].get<double>(), 100.0);
  EXPECT_LT(j["orient_deg_max"].get<double>(), 1.0);
  for (const char* g : {"body", "face", "left_hand", "right_hand"}) {
    EXPECT_TRUE(j["groups"].contains(g)) << g;
    EXPECT_GT(j["groups"][g]["input_step_mm_rms"].get<double>(), 0.0) << g;  // the generator moves everything
    EXPECT_GT(j["groups"][g]["input_accel_mm_rms"].get<double>(), 0.0) << g;
  }
  EXPECT_TRUE(j["es_kbps_split"].is_null());  // v1 cannot tell
  auto t = run_signts(d, "eval clip.baf");
  EXPECT_EQ(t.exit_code, 0);
  EXPECT_NE(t.out.find("100.000 kbit/s mean"), std::string::npos);
}

// info --json names each file and keeps to the report rules: schema_version
// and command first, and for several files an array in their order, a file
// that failed as {"input", "error"} (the objects had neither the name nor the
// schema, and a failed file shifted the array).
TEST(Cli, InfoJsonNamesEveryFileAndKeepsTheOrderWhenOneFails) {
  ScratchDir d("cli_info_json");
  ASSERT_EQ(run_signts(d, "generate --seconds 1 -o a.baf").exit_code, 0);
  ASSERT_EQ(run_signts(d, "encode --codec v4 a.baf -o a.sgn").exit_code, 0);
  const auto one = run_signts(d, "info --json a.baf");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const Json j = Json::parse(one.out);
  EXPECT_EQ(j["schema_version"], 1);
  EXPECT_EQ(j["command"], "info");
  EXPECT_EQ(j["input"], "a.baf");
  const auto three = run_signts(d, "info --json a.baf missing.sgn a.sgn");
  EXPECT_EQ(three.exit_code, 3);
  const Json a = Json::parse(three.out);
  ASSERT_TRUE(a.is_array());
  ASSERT_EQ(a.size(), 3u);
  EXPECT_EQ(a[0]["input"], "a.baf");
  EXPECT_EQ(a[1]["input"], "missing.sgn");
  EXPECT_TRUE(a[1].contains("error"));
  EXPECT_EQ(a[2]["input"], "a.sgn");
  EXPECT_FALSE(a[2].contains("error"));
  // The other reports name their input too, right after the command.
  for (const char* cmd : {"encode --codec v1 a.baf -o b.sgn --json", "decode a.sgn -o b.baf --json",
                          "eval --codec v1 a.baf --json", "bitrate --stream a.sgn --json"}) {
    const auto r = run_signts(d, cmd);
    ASSERT_EQ(r.exit_code, 0) << cmd << ": " << r.err;
    const Json o = Json::parse(r.out);
    EXPECT_TRUE(o.contains("input")) << cmd;
    // In the text: "schema_version", "command", then "input".
    const auto command = r.out.find("\"command\"");
    EXPECT_EQ(r.out.find('"', r.out.find('\n', command) + 1), r.out.find("\"input\"")) << cmd << r.out;
  }
}

TEST(Cli, EncodingIsByteIdenticalAcrossRuns) {
  ScratchDir d("cli_determinism");
  ASSERT_EQ(run_signts(d, "generate --seconds 3 --seed 4 -o a.baf").exit_code, 0);
  ASSERT_EQ(run_signts(d, "encode a.baf -o 1.sgn").exit_code, 0);
  ASSERT_EQ(run_signts(d, "encode a.baf -o 2.sgn").exit_code, 0);
  EXPECT_EQ(signts::test::slurp(d.file("1.sgn")), signts::test::slurp(d.file("2.sgn")));
  ASSERT_EQ(run_signts(d, "decode 1.sgn -o 1.baf").exit_code, 0);
  ASSERT_EQ(run_signts(d, "decode 2.sgn -o 2.baf").exit_code, 0);
  EXPECT_EQ(signts::test::slurp(d.file("1.baf")), signts::test::slurp(d.file("2.baf")));
}

TEST(Cli, CorruptInputGivesOneLocatedLineAndNoOutputFile) {
  ScratchDir d("cli_corrupt");
  ASSERT_EQ(run_signts(d, "generate --seconds 1 -o clip.baf").exit_code, 0);
  std::string text = signts::test::slurp(d.file("clip.baf"));
  text.replace(text.find("frame 3 BFLR\n100"), 16, "frame 3 BFLR\nxyz");
  std::ofstream(d.file("bad.baf")) << text;
  const std::size_t before = d.entries();
  auto r = run_signts(d, "encode bad.baf -o out.sgn");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("signts encode: error: bad.baf:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("found 'xyz'"), std::string::npos) << r.err;
  EXPECT_EQ(d.entries(), before);  // no out.sgn, no temporary left behind

  ASSERT_EQ(run_signts(d, "encode clip.baf -o good.sgn").exit_code, 0);
  std::string sgn = signts::test::slurp(d.file("good.sgn"));
  sgn.resize(sgn.size() - 100);  // cut inside the last access unit
  std::ofstream(d.file("cut.sgn"), std::ios::binary) << sgn;
  auto c = run_signts(d, "decode cut.sgn -o out.baf");
  EXPECT_EQ(c.exit_code, 3);
  EXPECT_NE(c.err.find("cut.sgn: byte "), std::string::npos) << c.err;
  EXPECT_FALSE(std::filesystem::exists(d.file("out.baf")));
  // Cut to 192 bytes: the header's 'G' (0x47, at byte 4) and 188 bytes after it
  // passed for one TS packet: "this is an MPEG-2 transport stream".
  std::ofstream(d.file("c192.sgn"), std::ios::binary) << sgn.substr(0, 192);
  auto t = run_signts(d, "decode c192.sgn -o out.baf");
  EXPECT_EQ(t.exit_code, 3);
  EXPECT_NE(t.err.find("c192.sgn: byte 0: unit of"), std::string::npos) << t.err;
  auto m = run_signts(d, "decode missing.sgn -o out.baf");
  EXPECT_EQ(m.exit_code, 3);
  EXPECT_NE(m.err.find("missing.sgn"), std::string::npos);
}

// decode given a motion file instead of a stream says what it is, not
// "byte 0: unknown unit_type 66".
TEST(Cli, DecodeOfAMotionFileSaysItIsNotAStream) {
  ScratchDir d("cli_decode_clip");
  ASSERT_EQ(run_signts(d, "generate --seconds 1 -o clip.baf").exit_code, 0);
  auto r = run_signts(d, "decode clip.baf -o out.baf");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("clip.baf: this is a BAF motion clip, not a signts stream (.sgn): encode it first"),
            std::string::npos)
      << r.err;
  ASSERT_EQ(run_signts(d, "export clip.baf -o clip.bvh").exit_code, 0);
  r = run_signts(d, "decode clip.bvh -o out.baf");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("clip.bvh: this is a bvh motion file, not a signts stream"), std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(d.file("out.baf")));
  // A transport stream likewise (it said "byte 0: unknown unit_type 71"), in mux's --motion too.
  const std::string ts = std::string(SIGNTS_SOURCE_DIR) + "/samples/broadcast_cbr.ts";
  auto t = run_signts(d, "decode '" + ts + "' -o out.baf");
  EXPECT_EQ(t.exit_code, 3);
  EXPECT_NE(t.err.find("this is an MPEG-2 transport stream, not a signts stream (.sgn): signts demux"),
            std::string::npos)
      << t.err;
  auto m = run_signts(d, "mux '" + ts + "' --motion '" + ts + "' -o out.ts");
  EXPECT_EQ(m.exit_code, 3);
  EXPECT_NE(m.err.find("not a motion file: an MPEG-2 transport stream"), std::string::npos) << m.err;
}

// signts info tells where the bits of a v4 stream go only when every access
// unit decodes: a damaged unit would leave its bits out.
TEST(Cli, InfoSplitsTheBitsOnlyOfAStreamThatDecodes) {
  ScratchDir d("cli_info_split");
  ASSERT_EQ(run_signts(d, "generate --seconds 1 -o clip.baf").exit_code, 0);
  ASSERT_EQ(run_signts(d, "encode --codec v4 clip.baf -o clip.sgn").exit_code, 0);
  const std::string good = signts::test::slurp(d.file("clip.sgn"));
  const auto bytes = std::vector<std::uint8_t>(good.begin(), good.end());
  auto units = signts::codec::split_units(bytes);
  ASSERT_TRUE(units);
  std::vector<std::uint8_t> bad;
  std::size_t aus = 0;
  for (const auto& u : *units) {
    std::vector<std::uint8_t> payload(u.payload.begin(), u.payload.end());
    if (u.type == signts::codec::UnitType::AccessUnit && ++aus == 3)
      payload.push_back(0xAB);  // a byte past its end
    signts::codec::append_unit(bad, u.type, payload);
  }
  std::ofstream(d.file("bad.sgn"), std::ios::binary)
      .write(reinterpret_cast<const char*>(bad.data()), static_cast<std::streamsize>(bad.size()));
  auto g = run_signts(d, "info --json clip.sgn");
  ASSERT_EQ(g.exit_code, 0) << g.err;
  EXPECT_TRUE(Json::parse(g.out)["es_kbps_split"].is_object());
  auto b = run_signts(d, "info --json bad.sgn");
  ASSERT_EQ(b.exit_code, 0) << b.err;  // info describes it all the same
  EXPECT_TRUE(Json::parse(b.out)["es_kbps_split"].is_null());
  auto t = run_signts(d, "info bad.sgn");
  EXPECT_NE(t.out.find("where the bits go: not told (an access unit does not decode)"), std::string::npos)
      << t.out;
}

TEST(Cli, InfoDescribesClipsAndStreams) {
  ScratchDir d("cli_info");
  ASSERT_EQ(run_signts(d, "generate --seconds 2 -o clip.baf").exit_code, 0);
  ASSERT_EQ(run_signts(d, "encode clip.baf -o clip.sgn").exit_code, 0);
  auto b = run_signts(d, "info clip.baf --json");
  ASSERT_EQ(b.exit_code, 0);
  EXPECT_EQ(Json::parse(b.out)["type"], "baf");
  EXPECT_EQ(Json::parse(b.out)["frames"], 50);
  auto s = run_signts(d, "info clip.sgn --json");
  ASSERT_EQ(s.exit_code, 0);
  const Json j = Json::parse(s.out);
  EXPECT_EQ(j["type"], "sgn");
  EXPECT_EQ(j["codec"], "v1");
  EXPECT_EQ(j["access_units"], 50);
  EXPECT_DOUBLE_EQ(j["es_kbps_mean"].get<double>(), 100.0);
  std::ofstream(d.file("junk.bin")) << "hello";
  auto u = run_signts(d, "info junk.bin");
  EXPECT_EQ(u.exit_code, 3);
  EXPECT_NE(u.err.find("unknown file type"), std::string::npos);
}

TEST(Cli, InfoDescribesTransportStreamsAndMotionFiles) {
  ScratchDir d("cli_info_ts");
  const std::string sample = std::string(SIGNTS_SOURCE_DIR) + "/samples/broadcast_cbr.ts";
  auto t = run_signts(d, "info '" + sample + "' --json");
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const Json j = Json::parse(t.out);
  EXPECT_EQ(j["type"], "ts");
  EXPECT_EQ(j["packets"], 3988);
  EXPECT_EQ(j["motion_pids"], 0);
  EXPECT_NEAR(j["ts_kbps"].get<double>(), 1200.0, 1.0);
  EXPECT_EQ(j["packet_size"], 188);
  EXPECT_TRUE(j["warnings"].empty());
  // Junk in front and a cut last packet are said, as bitrate says them (info
  // said only "MPEG-2 transport stream, N packets").
  const std::string bytes = signts::test::slurp(sample);
  std::ofstream(d.file("junk.ts"), std::ios::binary)
      << std::string(1000, 'x') << bytes << bytes.substr(0, 77);
  auto g = run_signts(d, "info junk.ts --json");
  ASSERT_EQ(g.exit_code, 0) << g.err;
  const Json gj = Json::parse(g.out);
  ASSERT_EQ(gj["warnings"].size(), 2u) << g.out;
  EXPECT_NE(gj["warnings"][0].get<std::string>().find("1000 bytes skipped"), std::string::npos);
  EXPECT_NE(gj["warnings"][1].get<std::string>().find("cut packet: its 77 bytes"), std::string::npos);
  EXPECT_NE(run_signts(d, "info junk.ts").out.find("warning: 1000 bytes skipped"), std::string::npos);
  auto p = run_signts(d, "info '" + std::string(SIGNTS_SOURCE_DIR) + "/samples/sgg_essen.pose' --json");
  ASSERT_EQ(p.exit_code, 0) << p.err;
  EXPECT_EQ(Json::parse(p.out)["frames"], 73);
  EXPECT_EQ(Json::parse(p.out)["points"], 178);  // keypoints: "joints" named them as a BVH's
  EXPECT_FALSE(Json::parse(p.out).contains("joints"));
}

TEST(Cli, V4EverywhereACodecIsAccepted) {
  ScratchDir d("cli_v4");
  ASSERT_EQ(run_signts(d, "generate --seconds 3 -o clip.baf").exit_code, 0);
  ASSERT_EQ(
      run_signts(d, "encode --codec v4 --max-error-mm 0.5 --key-interval 10 clip.baf -o clip.sgn").exit_code,
      0);
  ASSERT_EQ(run_signts(d, "decode clip.sgn -o out.baf").exit_code, 0);
  auto i = run_signts(d, "info --json clip.sgn");
  ASSERT_EQ(i.exit_code, 0) << i.err;
  const Json info = Json::parse(i.out);
  EXPECT_EQ(info["codec"], "v4");
  EXPECT_EQ(info["header_bytes"], 34);
  EXPECT_EQ(info["v4"]["revision"], 4);
  EXPECT_EQ(info["v4"]["root_position_scale"], 8);
  EXPECT_EQ(info["stream_headers"], 8);  // before every key frame: 75 frames, one every 10
  EXPECT_DOUBLE_EQ(info["v4"]["max_error_mm"].get<double>(), 0.5);
  EXPECT_EQ(info["v4"]["key_interval"], 10);
  EXPECT_EQ(info["v4"]["mode"], "error");
  double info_parts = 0;  // info says where the bits go too, from the stream alone
  for (const char* k : {"body", "face", "left_hand", "right_hand", "unit_flags", "headers"})
    info_parts += info["es_kbps_split"][k].get<double>();
  EXPECT_NEAR(info_parts, info["es_kbps_total_mean"].get<double>(), 0.01);
  auto e = run_signts(d, "eval --codec v4 --kbps 12 --json clip.baf");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const Json j = Json::parse(e.out);
  EXPECT_EQ(j["codec"], "v4");
  EXPECT_EQ(j["delay_frames"], 0);
  EXPECT_LE(j["es_kbps_total_mean"].get<double>(), 12.0);
  EXPECT_EQ(j["v4"]["mode"], "rate");
  EXPECT_DOUBLE_EQ(j["v4"]["target_kbps"].get<double>(), 12.0);
  EXPECT_GT(j["v4"]["max_error_mm"].get<double>(), 0.0);
  // Where the bits go: the groups, the rest of the units and the headers add
  // up to the rate with headers.
  double parts = 0;
  for (const char* k : {"body", "face", "left_hand", "right_hand", "unit_flags", "headers"}) {
    ASSERT_TRUE(j["es_kbps_split"].contains(k)) << k;
    EXPECT_GT(j["es_kbps_split"][k].get<double>(), 0.0) << k;
    parts += j["es_kbps_split"][k].get<double>();
  }
  EXPECT_NEAR(parts, j["es_kbps_total_mean"].get<double>(), 0.01);
  auto t = run_signts(d, "eval --codec v4 clip.baf");
  EXPECT_EQ(t.exit_code, 0);
  EXPECT_NE(t.out.find("v4: tolerance 1.000 mm (as asked)"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("where the bits go, kbit/s: body "), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("input motion, RMS step / second difference per frame, mm: body "), std::string::npos)
      << t.out;
  EXPECT_EQ(run_signts(d, "eval --codec v1 --max-error-mm 2 clip.baf").exit_code, 2);
  EXPECT_EQ(run_signts(d, "eval --codec v4 --max-error-mm 0 clip.baf").exit_code, 2);
  EXPECT_EQ(run_signts(d, "eval --codec v4 --kbps -3 clip.baf").exit_code, 2);
}

// What v4 cannot do as asked is said, on stderr and in the JSON: a --kbps that
// even the coarsest tolerance misses (it was met silently at 65 mm, exit 0),
// and a --header-interval that puts headers where no decoder starts (v4
// decoders join at a key frame a header precedes: a stream cut at key frame 25
// of one with headers every 50 frames skipped 25 units).
TEST(Cli, V4SaysWhatItCannotDoAsAsked) {
  ScratchDir d("cli_v4_cannot");
  ASSERT_EQ(run_signts(d, "generate --seconds 4 -o clip.baf").exit_code, 0);
  auto e = run_signts(d, "eval --codec v4 --kbps 0.5 --json clip.baf");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  Json j = Json::parse(e.out);
  EXPECT_GT(j["es_kbps_total_mean"].get<double>(), 0.5);
  ASSERT_EQ(j["warnings"].size(), 1u) << e.out;
  EXPECT_NE(
      j["warnings"][0].get<std::string>().find("--kbps 0.5 cannot be met: the coarsest tolerance, 65 mm"),
      std::string::npos);
  EXPECT_NE(e.err.find("signts eval: warning: clip.baf: --kbps 0.5 cannot be met"), std::string::npos)
      << e.err;
  auto met = run_signts(d, "eval --codec v4 --kbps 20 --json clip.baf");
  ASSERT_EQ(met.exit_code, 0) << met.err;
  EXPECT_TRUE(Json::parse(met.out)["warnings"].empty());
  EXPECT_EQ(met.err.find("warning"), std::string::npos) << met.err;

  auto k = run_signts(d, "encode --codec v4 --kbps 0.5 --json clip.baf -o k.sgn");
  ASSERT_EQ(k.exit_code, 0) << k.err;
  j = Json::parse(k.out);
  EXPECT_EQ(j["v4"]["mode"], "rate");
  EXPECT_DOUBLE_EQ(j["v4"]["max_error_mm"].get<double>(), 65.0);
  EXPECT_EQ(j["warnings"].size(), 1u) << k.out;

  auto h = run_signts(d, "encode --codec v4 --header-interval 30 --json clip.baf -o h.sgn");
  ASSERT_EQ(h.exit_code, 0) << h.err;
  j = Json::parse(h.out);
  EXPECT_EQ(j["header_interval_frames"], 50);  // two key intervals of 25
  ASSERT_EQ(j["warnings"].size(), 2u) << h.out;
  EXPECT_NE(j["warnings"][0].get<std::string>().find("not a multiple of the v4 key interval (25 frames)"),
            std::string::npos);
  EXPECT_NE(j["warnings"][1].get<std::string>().find("one key frame in 2 only"), std::string::npos);
  auto i = run_signts(d, "info --json h.sgn");
  ASSERT_EQ(i.exit_code, 0) << i.err;
  EXPECT_EQ(Json::parse(i.out)["stream_headers"], 2);  // 100 frames: before key frames 0 and 50
  auto plain = run_signts(d, "encode --codec v4 --header-interval 25 --json clip.baf -o p.sgn");
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_TRUE(Json::parse(plain.out)["warnings"].empty());
  auto once = run_signts(d, "encode --codec v4 --header-interval 0 --json clip.baf -o o.sgn");
  ASSERT_EQ(once.exit_code, 0) << once.err;
  EXPECT_TRUE(Json::parse(once.out)["warnings"].empty());  // a file read from its start
  // A tall signer's skeleton (every bone 13 % longer) is sent bone by bone: a
  // 1 030-byte header before every key frame, 8.2 kbit/s, said (it was silent).
  auto clip = signts::codec::read_baf(d.file("clip.baf"));
  ASSERT_TRUE(clip);
  for (auto& f : clip->frames)
    for (auto& b : f.bones) {
      b.length *= 1.13f;
      b.position *= 1.13f;
    }
  for (auto& r : clip->skeleton.rest) {
    r.length *= 1.13f;
    r.position *= 1.13f;
  }
  ASSERT_TRUE(signts::codec::write_baf(d.file("tall.baf"), *clip));
  auto tall = run_signts(d, "encode --codec v4 --json tall.baf -o tall.sgn");
  ASSERT_EQ(tall.exit_code, 0) << tall.err;
  j = Json::parse(tall.out);
  ASSERT_EQ(j["warnings"].size(), 1u) << tall.out;
  EXPECT_NE(j["warnings"][0].get<std::string>().find("the v4 stream header is"), std::string::npos);
  EXPECT_NE(tall.err.find("(over 200), sent before every key frame"), std::string::npos) << tall.err;
}

// A .pose without frames (exported from a clip of none) is a short header of
// floats: info called it "MPEG-2 transport stream, 2 packets of 192 bytes".
TEST(Cli, InfoOfAPoseWithoutFramesSaysPose) {
  ScratchDir d("cli_info_empty_pose");
  ASSERT_EQ(run_signts(d, "generate --seconds 1 -o clip.baf").exit_code, 0);
  const std::string text = signts::test::slurp(d.file("clip.baf"));
  std::ofstream(d.file("none.baf")) << text.substr(0, text.find("end_header") + 11);
  ASSERT_EQ(run_signts(d, "export none.baf -o none.pose").exit_code, 0);
  auto i = run_signts(d, "info none.pose");
  ASSERT_EQ(i.exit_code, 0) << i.err;
  EXPECT_NE(i.out.find("none.pose: pose motion file, 0 frames"), std::string::npos) << i.out;
}

// What a stream leaves out of the clip is said (it was silent, and the decoded
// clip differed by metres): frame lengths other than the skeleton's (no codec
// carries them), a root that moves under v1 (v1-v3 carry no root position),
// and a v4 root past the 1 km its stream carries. -q keeps stderr quiet and
// the JSON still lists them.
TEST(Cli, EncodeAndEvalSayWhatTheStreamLeavesOut) {
  ScratchDir d("cli_left_out");
  ASSERT_EQ(run_signts(d, "generate --seconds 1 -o clip.baf").exit_code, 0);
  auto clip = signts::codec::read_baf(d.file("clip.baf"));
  ASSERT_TRUE(clip);
  auto odd = *clip;
  odd.frames[3].bones[8].length = 0;
  for (auto& f : odd.frames) f.bones[0].position.x += 2.0e6f;  // 2 km to the side
  ASSERT_TRUE(signts::codec::write_baf(d.file("odd.baf"), odd));
  for (const char* codec : {"v1", "v4"}) {
    auto e = run_signts(d, std::string("eval -q --json --codec ") + codec + " odd.baf");
    ASSERT_EQ(e.exit_code, 0) << e.err;
    EXPECT_EQ(e.err.find("warning"), std::string::npos) << "-q: " << e.err;
    const Json w = Json::parse(e.out)["warnings"];
    ASSERT_EQ(w.size(), 2u) << codec << ": " << w.dump();
    EXPECT_NE(w[0].get<std::string>().find("frame bone lengths differ from the skeleton's by up to"),
              std::string::npos);
    EXPECT_NE(w[1].get<std::string>().find(std::string(codec) == "v1" ? "v1 carries no root position"
                                                                      : "past what a v4 stream carries"),
              std::string::npos)
        << w[1];
    auto enc = run_signts(d, std::string("encode --codec ") + codec + " odd.baf -o odd.sgn");
    EXPECT_NE(enc.err.find("frame bone lengths differ"), std::string::npos) << enc.err;
  }
  auto clean = run_signts(d, "eval --json --codec v1 clip.baf");
  EXPECT_TRUE(Json::parse(clean.out)["warnings"].empty()) << clean.out;
}

// A report and data on standard output together: the JSON went into the
// binary stream, exit 0. Refused as import, export, generate, mux and relay do.
TEST(Cli, AReportAndDataAreNeverBothOnStandardOutput) {
  ScratchDir d("cli_json_stdout");
  ASSERT_EQ(run_signts(d, "generate --seconds 1 -o clip.baf").exit_code, 0);
  ASSERT_EQ(run_signts(d, "encode --codec v4 clip.baf -o clip.sgn").exit_code, 0);
  const std::string ts = std::string(SIGNTS_SOURCE_DIR) + "/samples/broadcast_cbr.ts";
  ASSERT_EQ(run_signts(d, "mux '" + ts + "' --motion clip.sgn -o in.ts").exit_code, 0);
  for (const char* cmd : {"encode clip.baf -o - --json", "decode clip.sgn -o - --json",
                          "demux in.ts -o - --json", "demux in.ts --es - --json", "eval clip.baf -o -",
                          "render clip.baf --frames 0:2 -f matroska -o - --json"}) {
    auto r = run_signts(d, cmd);
    EXPECT_EQ(r.exit_code, 2) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("would both write standard output"), std::string::npos) << cmd << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << cmd;
  }
}

// One frame-rate syntax everywhere: import took 12.5 but not 30000/1001,
// generate 25/2 but not 12.5.
TEST(Cli, EveryCommandTakesAFrameRateTheSameWay) {
  ScratchDir d("cli_fps");
  const std::string pose = std::string(SIGNTS_SOURCE_DIR) + "/samples/sgg_essen.pose";
  const std::pair<const char*, const char*> cases[] = {{"12.5", "fps 25/2"},
                                                       {"25/2", "fps 25/2"},
                                                       {"30000/1001", "fps 30000/1001"},
                                                       {"29.97", "fps 30000/1001"},
                                                       {"50", "fps 50/1"}};
  for (const auto& [given, stored] : cases) {
    ASSERT_EQ(run_signts(d, std::string("generate --seconds 1 --fps ") + given + " -o g.baf").exit_code, 0)
        << given;
    EXPECT_NE(signts::test::slurp(d.file("g.baf")).find(stored), std::string::npos) << given;
    ASSERT_EQ(run_signts(d, "import -q '" + pose + "' --fps " + given + " -o i.baf").exit_code, 0) << given;
    EXPECT_NE(signts::test::slurp(d.file("i.baf")).find(stored), std::string::npos) << given;
  }
  for (const char* bad : {"0", "-25", "1001", "25/0", "abc", "nan"}) {
    EXPECT_EQ(run_signts(d, std::string("generate --seconds 1 --fps ") + bad + " -o g.baf").exit_code, 2)
        << bad;
    EXPECT_EQ(run_signts(d, "import '" + pose + "' --fps " + bad + " -o i.baf").exit_code, 2) << bad;
  }
}

TEST(Cli, V4UnitsArePackedIntoFewerPesAndDemuxTheSame) {
  ScratchDir d("cli_v4_pack");
  const std::string ts = "'" + std::string(SIGNTS_SOURCE_DIR) + "/samples/broadcast_cbr.ts'";
  ASSERT_EQ(run_signts(d, "generate --seconds 3 -o clip.baf").exit_code, 0);
  ASSERT_EQ(run_signts(d, "encode --codec v4 clip.baf -o clip.sgn").exit_code, 0);
  auto one = run_signts(d, "mux " + ts + " --motion clip.sgn --pack-ms 0 -o one.ts --json");
  auto packed = run_signts(d, "mux " + ts + " --motion clip.sgn -o packed.ts --json");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(packed.exit_code, 0) << packed.err;
  const Json a = Json::parse(one.out), b = Json::parse(packed.out);
  EXPECT_EQ(a["pes_count"], 75 + 3);  // every unit its own PES: 75 access units, 3 headers
  // 120 ms: at most four frames a PES (75 frames: at least 19 PES), cut where
  // the fewest TS packets are needed, so some PES hold fewer.
  EXPECT_GE(b["pes_count"].get<int>(), (75 + 3) / 4);
  EXPECT_LE(b["pes_count"].get<int>(), 75 / 2 + 3);
  EXPECT_LT(b["motion_packets"].get<int>(), a["motion_packets"].get<int>());
  ASSERT_EQ(run_signts(d, "demux one.ts -o one.baf").exit_code, 0);
  ASSERT_EQ(run_signts(d, "demux packed.ts -o packed.baf").exit_code, 0);
  EXPECT_EQ(signts::test::slurp(d.file("one.baf")), signts::test::slurp(d.file("packed.baf")))
      << "the same frames with the same PTS";
  auto p = run_signts(d, "bitrate --stream clip.sgn --json");
  ASSERT_EQ(p.exit_code, 0) << p.err;
  EXPECT_LT(Json::parse(p.out)["ts_kbps"].get<double>(), 30.0);
}

// A .sgn that begins mid-stream (cut at a unit boundary, or `demux --es` of a
// recording that starts between two headers) is a motion stream wherever one is
// taken, as decode and mux took it: encode, eval, info, export and render called
// it "not a BAF, .pose, BVH or JSON file". The units before the first header
// are skipped with a warning.
TEST(Cli, AStreamThatBeginsMidWayIsTakenEverywhere) {
  ScratchDir d("cli_midway");
  ASSERT_EQ(run_signts(d, "generate --seconds 3 -o clip.baf").exit_code, 0);
  ASSERT_EQ(run_signts(d, "encode --codec v1 clip.baf -o clip.sgn").exit_code, 0);
  std::ifstream f(d.file("clip.sgn"), std::ios::binary);
  const std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const std::size_t first = 3 + ((static_cast<unsigned char>(s[1]) << 8) | static_cast<unsigned char>(s[2]));
  ASSERT_EQ(s[0], 1);  // the stream header
  std::ofstream(d.file("mid.sgn"), std::ios::binary) << s.substr(first);
  for (const std::string args : {"encode --codec v4 mid.sgn -o again.sgn", "eval --codec v1 mid.sgn",
                                 "export mid.sgn -o mid.bvh", "decode mid.sgn -o mid.baf"}) {
    const auto r = run_signts(d, args);
    EXPECT_EQ(r.exit_code, 0) << args << ": " << r.err;
    EXPECT_NE(r.err.find("25 access units before"), std::string::npos) << args << ": " << r.err;
  }
  const auto i = run_signts(d, "info mid.sgn");
  EXPECT_EQ(i.exit_code, 0) << i.err;
  EXPECT_NE(i.out.find("signts motion stream, codec v1"), std::string::npos) << i.out;
  EXPECT_FALSE(signts::codec::looks_like_stream(
      signts::core::ByteSpan(reinterpret_cast<const std::uint8_t*>("BAF 1\n"), 6)));
}

// "-" is standard input wherever a motion file is taken: render, import, mux
// --motion and bitrate --stream said "-: no such file or directory" (they looked
// at the file before reading it, or read it twice). Formats the importers read
// from a path (.pose, BVH, JSON) go through a temporary copy, removed after.
TEST(Cli, StandardInputIsAMotionFileEverywhere) {
  using signts::test::slurp;
  ScratchDir d("cli_stdin");
  ASSERT_EQ(run_signts(d, "generate --seconds 2 -o clip.baf").exit_code, 0);
  ASSERT_EQ(run_signts(d, "encode --codec v4 clip.baf -o clip.sgn").exit_code, 0);
  const std::string pose = signts::test::sample_path("sgg_essen.pose");
  const auto piped = [&](const std::string& file, const std::string& args) {
    const std::string cmd = "cd '" + d.path().string() + "' && '" SIGNTS_BIN "' " + args + " < '" + file +
                            "' > '" + d.file("out") + "' 2> '" + d.file("err") + "'";
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  EXPECT_EQ(piped(d.file("clip.baf"), "render - --frames 0:3 --size 64x48 -o a.mkv"), 0)
      << slurp(d.file("err"));
  EXPECT_EQ(piped(d.file("clip.sgn"), "render - --frames 0 --size 64x48 -o b.png"), 0)
      << slurp(d.file("err"));
  EXPECT_EQ(piped(pose, "import - -o p.baf"), 0) << slurp(d.file("err"));
  EXPECT_EQ(piped(d.file("clip.baf"), "bitrate --stream - --codec v4"), 0) << slurp(d.file("err"));
  EXPECT_NE(slurp(d.file("out")).find("stream: -"), std::string::npos);
  EXPECT_EQ(piped(pose, "encode - --codec v4 -o p.sgn"), 0) << slurp(d.file("err"));
  ASSERT_EQ(
      run_signts(d, "mux '" + signts::test::sample_path("broadcast_cbr.ts") + "' --motion clip.sgn -o m.ts")
          .exit_code,
      0);
  EXPECT_EQ(piped(d.file("m.ts"), "render - --frames 0:3 --size 64x48 -o c.mkv"), 0) << slurp(d.file("err"));
  // Junk on standard input names "-", not the temporary, and leaves none.
  std::ofstream(d.file("junk.txt")) << "junk\n";
  EXPECT_EQ(piped(d.file("junk.txt"), "import - -o j.baf"), 3);
  EXPECT_NE(slurp(d.file("err")).find("-: not a BAF"), std::string::npos) << slurp(d.file("err"));
  for (const char* f : {"a.mkv", "b.png", "p.baf", "p.sgn", "c.mkv"})
    EXPECT_TRUE(std::filesystem::exists(d.file(f))) << f;
}
