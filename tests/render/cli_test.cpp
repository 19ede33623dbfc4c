// SPDX-License-Identifier: MIT
// signts render end to end: outputs, JSON summary, exit codes, and that a
// failed run leaves no output file.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "render_test_util.hpp"
#include "signts/codec/baf.hpp"
#include "signts/codec/generator.hpp"
#include "signts/core/file.hpp"

namespace signts::render {
namespace {

class RenderCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::ScratchDir("cli");
    ASSERT_TRUE(codec::write_baf(dir_->file("clip.baf"), codec::generate_motion({1.0, {25, 1}, 2})));
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string in() { return dir_->file("clip.baf"); }
  static int signts(const std::string& args, std::string* out = nullptr) {
    return test::run_command(std::string("'") + SIGNTS_BIN + "' render " + args, out);
  }
  // The bundled sample signed with the clip, written to `out` (mux's exit code).
  static int mux_sample(const std::string& out) {
    return test::run_command(std::string("'") + SIGNTS_BIN + "' mux -q '" + SIGNTS_SOURCE_DIR +
                             "/samples/broadcast_cbr.ts' --motion '" + in() + "' -o '" + out + "'");
  }
  static test::ScratchDir* dir_;
};
test::ScratchDir* RenderCli::dir_ = nullptr;

std::string read_all(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

TEST_F(RenderCli, HelpExitsZero) {
  std::string out;
  EXPECT_EQ(signts("--help", &out), 0);
  EXPECT_NE(out.find("--camera-location"), std::string::npos);
}

TEST_F(RenderCli, WritesAnMp4WithTheClipsRateAndAJsonSummary) {
  const std::string out_path = dir_->file("a.mp4");
  std::string out;
  ASSERT_EQ(signts("'" + in() + "' --size 160x120 --supersample 1 --frames 0:20 --json -o '" + out_path + "'",
                   &out),
            0);
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["schema_version"], 1);
  EXPECT_EQ(j["command"], "render");
  EXPECT_EQ(j["frames"], 20);
  EXPECT_EQ(j["width"], 160);
  EXPECT_EQ(j["height"], 120);
  EXPECT_EQ(j["frame_rate"], "25/1");
  EXPECT_EQ(j["seconds"], 0.8);
  EXPECT_EQ(j["format"], "h264");
  if (!test::have_ffprobe()) GTEST_SKIP() << "ffprobe not installed";
  const std::string info = test::ffprobe_stream(out_path);
  EXPECT_NE(info.find("nb_read_frames=20"), std::string::npos) << info;
  EXPECT_NE(info.find("r_frame_rate=25/1"), std::string::npos) << info;
}

TEST_F(RenderCli, WritesOnePngPerFrameNumberedFromTheRangeStart) {
  test::ScratchDir out("cli_png");
  ASSERT_EQ(signts("'" + in() + "' --size 80x60 --frames 3:8 -o '" + out.file("f/%03d.png") + "'"), 0);
  EXPECT_EQ(out.count_files(), 5u);
  EXPECT_TRUE(read_png(out.file("f/003.png")));
  EXPECT_TRUE(read_png(out.file("f/007.png")));
}

TEST_F(RenderCli, CompareRendersTwoViewsSideBySide) {
  test::ScratchDir out("cli_cmp");
  ASSERT_EQ(signts("'" + in() + "' --compare '" + in() + "' --size 80x60 --frames 5 -o '" +
                   out.file("c.png") + "'"),
            0);
  auto img = read_png(out.file("c.png"));
  ASSERT_TRUE(img);
  EXPECT_EQ(img->width, 160);
  EXPECT_EQ(img->height, 60);
}

// Clips of another rate or length are paired by index: said (it was silent).
TEST_F(RenderCli, CompareSaysWhenTheClipsDifferInRateOrLength) {
  test::ScratchDir out("cli_cmp_rate");
  ASSERT_EQ(test::run_command(std::string("'") + SIGNTS_BIN + "' generate -s 1 --fps 24 -o '" +
                              out.file("c24.baf") + "'"),
            0);
  std::string said;  // stderr, through stdout (run_command drops stderr)
  ASSERT_EQ(test::run_command("{ '" + std::string(SIGNTS_BIN) + "' render '" + in() + "' --compare '" +
                                  out.file("c24.baf") + "' --size 80x60 --frames 0:2 -o '" +
                                  out.file("c.png") + "' 2>&1; }",
                              &said),
            0);
  EXPECT_NE(said.find("its frame rate (24/1) is not the input's"), std::string::npos) << said;
  EXPECT_NE(said.find("frames: the video ends with the shorter"), std::string::npos) << said;
}

// A --pid that is not the motion's said "no decodable motion frames in the range".
TEST_F(RenderCli, AWrongPidSaysWhatItHolds) {
  test::ScratchDir out("cli_wrong_pid");
  const std::string bin = std::string("'") + SIGNTS_BIN + "'";
  ASSERT_EQ(mux_sample(out.file("s.ts")), 0);
  for (const auto& [pid, says] :
       {std::pair<const char*, const char*>{"0x100", "PID 0x0100 carries no signts motion stream"},
        {"0x999", "PID 0x0999 has no packets"}}) {
    std::string said;
    EXPECT_EQ(test::run_command("{ " + bin + " render '" + out.file("s.ts") + "' --pid " + pid + " -o '" +
                                    out.file("x.png") + "' 2>&1; }",
                                &said),
              3);
    EXPECT_NE(said.find(says), std::string::npos) << said;
  }
}

// A TS input reports what a clip input does (format, size, rate, seconds), and
// warns of the losses demux reports: the avatar holds over them, which a user
// should not have to find out by watching.
TEST_F(RenderCli, ATsInputReportsItsVideoAndWarnsOfLosses) {
  test::ScratchDir out("cli_ts_json");
  const std::string bin = std::string("'") + SIGNTS_BIN + "'";
  ASSERT_EQ(mux_sample(out.file("s.ts")), 0);
  // A copy without two consecutive packets of the motion PID (0x102), halfway;
  // another with bit 28 of one PES's PTS flipped (50 minutes: the video was).
  const std::string ts = read_all(out.file("s.ts"));
  std::string cut, flipped = ts;
  int seen = 0, pes = 0;
  for (std::size_t i = 0; i + 188 <= ts.size(); i += 188) {
    const int pid =
        ((static_cast<unsigned char>(ts[i + 1]) & 0x1F) << 8) | static_cast<unsigned char>(ts[i + 2]);
    if (pid == 0x102 && (ts[i + 1] & 0x40) != 0 && ++pes == 10) {
      const std::size_t k =
          i + 4 + ((ts[i + 3] & 0x20) != 0 ? 1u + static_cast<unsigned char>(ts[i + 4]) : 0u);
      ASSERT_EQ(ts.substr(k, 3), std::string("\0\0\1", 3));
      flipped[k + 10] = static_cast<char>(flipped[k + 10] ^ 0x40);
    }
    if (pid == 0x102 && (++seen == 12 || seen == 13)) continue;
    cut.append(ts, i, 188);
  }
  ASSERT_GT(seen, 13);
  ASSERT_GE(pes, 10);
  {
    std::ofstream f(out.file("cut.ts"), std::ios::binary);
    f << cut;
    std::ofstream g(out.file("flip.ts"), std::ios::binary);
    g << flipped;
  }
  {
    std::string said;
    ASSERT_EQ(test::run_command("{ " + bin + " render '" + out.file("flip.ts") + "' --size 64x48 -o '" +
                                    out.file("flip.mkv") + "' --json 2>/dev/null; }",
                                &said),
              0);
    const auto j = nlohmann::json::parse(said);
    EXPECT_NEAR(j.at("seconds").get<double>(), 1.0, 0.05) << said;
    ASSERT_FALSE(j.at("warnings").empty()) << said;
    EXPECT_NE(j.at("warnings")[0].get<std::string>().find("a corrupt PTS"), std::string::npos) << said;
  }
  for (const std::string name : {"s.ts", "cut.ts"}) {
    std::string said;
    ASSERT_EQ(test::run_command("{ " + bin + " render '" + out.file(name) + "' --size 64x48 -f png -o '" +
                                    out.file("p_%03d.png") + "' --json 2>'" + out.file("err") + "'; }",
                                &said),
              0)
        << name;
    const auto j = nlohmann::json::parse(said);
    EXPECT_EQ(j.at("format"), "png_sequence") << said;
    EXPECT_EQ(j.at("width"), 64);
    EXPECT_EQ(j.at("height"), 48);
    EXPECT_EQ(j.at("frame_rate"), "25/1");
    EXPECT_EQ(j.at("first_frame"), 0);
    EXPECT_EQ(j.at("pid"), 0x102);
    EXPECT_GT(j.at("seconds").get<double>(), 0.9) << said;
    const std::string err = read_all(out.file("err"));
    if (name == "s.ts") {
      EXPECT_EQ(j.at("cc_errors"), 0);
      EXPECT_TRUE(j.at("warnings").empty()) << said;
      EXPECT_EQ(err, "");
    } else {
      EXPECT_EQ(j.at("cc_errors"), 1) << said;
      ASSERT_EQ(j.at("warnings").size(), 1u) << said;
      EXPECT_NE(j.at("warnings")[0].get<std::string>().find("holds its last pose"), std::string::npos)
          << said;
      EXPECT_NE(err.find("warning: " + out.file("cut.ts") + ": 1 CC errors"), std::string::npos) << err;
    }
  }
}

TEST_F(RenderCli, SceneAndCameraOptionsAreApplied) {
  test::ScratchDir out("cli_scene");
  const std::string scene = out.file("s.scene");
  ASSERT_TRUE(core::write_text_atomic(scene, "background #ff0000\nlights clear\nlight a type directional\n"));
  std::string text;
  ASSERT_EQ(signts("--scene '" + scene +
                       "' --fov 30 --camera-location 0,1500,3000 --light 'b type global' "
                       "--print-scene",
                   &text),
            0);
  EXPECT_NE(text.find("background 1 0 0"), std::string::npos) << text;
  EXPECT_NE(text.find("camera location 0 1500 3000"), std::string::npos) << text;
  EXPECT_NE(text.find("fov 30"), std::string::npos) << text;
  EXPECT_NE(text.find("light b type global"), std::string::npos) << text;
  ASSERT_EQ(signts("'" + in() + "' --scene '" + scene + "' --size 32x24 -o '" + out.file("s.png") + "'"), 0);
  EXPECT_EQ(read_png(out.file("s.png"))->pixel(0, 0)[0], 255);  // background from the scene file
}

TEST_F(RenderCli, BadOptionsExitTwoAndLeaveNoOutput) {
  test::ScratchDir out("cli_bad");
  const std::string o = " -o '" + out.file("x.mp4") + "'";
  for (const std::string& args :
       {"'" + in() + "' --size 0x0" + o, "'" + in() + "' --size big" + o, "'" + in() + "' --frames 9:3" + o,
        "'" + in() + "' --frames 100:200" + o, "'" + in() + "' --background pink" + o,
        "'" + in() + "' --fov 0" + o, "'" + in() + "' --camera-up 0,0,0" + o,
        "'" + in() + "' --light 'k type laser'" + o, "'" + in() + "' --supersample 9" + o,
        "'" + in() + "' --no-such-option" + o, "'" + in() + "'",
        "'" + in() + "' -o '" + out.file("x.avi_unknown") + "'",
        "'" + in() + "' -o '" + out.file("%s.png") + "'", "'" + in() + "' '" + in() + "'" + o})
    EXPECT_EQ(signts(args), 2) << args;
  EXPECT_EQ(out.count_files(), 0u);
}

TEST_F(RenderCli, UnreadableInputExitsThreeAndLeavesNoOutput) {
  test::ScratchDir out("cli_input");
  ASSERT_TRUE(core::write_text_atomic(out.file("bad.baf"), "not a baf file\n"));
  ASSERT_TRUE(core::write_text_atomic(out.file("bad.scene"), "camera zoom 3\n"));
  const std::string o = " -o '" + out.file("x.mp4") + "'";
  EXPECT_EQ(signts("'" + out.file("missing.baf") + "'" + o), 3);
  EXPECT_EQ(signts("'" + out.file("bad.baf") + "'" + o), 3);
  EXPECT_EQ(signts("'" + in() + "' --compare '" + out.file("missing.baf") + "'" + o), 3);
  EXPECT_EQ(signts("'" + in() + "' --scene '" + out.file("bad.scene") + "'" + o), 3);
  EXPECT_EQ(out.count_files(), 2u);  // only the two inputs
}

// mpegts holds H.264 (avformat_query_codec cannot tell for it: not a "no"),
// by name and by -f, to a file and to a pipe.
TEST_F(RenderCli, WritesMpegTs) {
  const std::string o = " --size 32x24 --supersample 1 --frames 0:5 ";
  EXPECT_EQ(signts("'" + in() + "'" + o + "-o '" + dir_->file("a.ts") + "'"), 0);
  EXPECT_EQ(signts("'" + in() + "'" + o + "-f mpegts -o '" + dir_->file("a.video") + "'"), 0);
  EXPECT_EQ(signts("'" + in() + "'" + o + "-f ts -o '" + dir_->file("b.video") + "'"), 0);  // as -o x.ts
  std::string out;
  EXPECT_EQ(signts("'" + in() + "'" + o + "-f mpegts -o -", &out), 0);
  for (const std::string& bytes : {out, read_all(dir_->file("a.ts")), read_all(dir_->file("a.video")),
                                   read_all(dir_->file("b.video"))}) {
    ASSERT_GE(bytes.size(), 188u * 4);
    EXPECT_EQ(bytes[0], 0x47);
    EXPECT_EQ(bytes[188], 0x47);
  }
}

// -f takes the extension users type for Matroska, as -o x.mkv does; a muxer
// that cannot hold H.264 is a usage error that says so.
TEST_F(RenderCli, FormatTakesMkvAndRefusesAContainerWithoutH264) {
  const std::string o = " --size 32x24 --supersample 1 --frames 0:5 ";
  EXPECT_EQ(signts("'" + in() + "'" + o + "-f mkv -o '" + dir_->file("m.video") + "'"), 0);
  EXPECT_EQ(read_all(dir_->file("m.video")).substr(0, 4), "\x1A\x45\xDF\xA3");  // EBML
  std::string said;
  EXPECT_EQ(test::run_command("{ '" + std::string(SIGNTS_BIN) + "' render '" + in() + "'" + o +
                                  "-f gif -o '" + dir_->file("g.video") + "' 2>&1; }",
                              &said),
            2);
  EXPECT_NE(said.find("container 'gif' cannot hold H.264"), std::string::npos) << said;
}

// mp4 cannot go to a pipe: the message says so and names the containers that can.
TEST_F(RenderCli, Mp4ToAPipeSaysToUseAStreamableContainer) {
  const std::string err = dir_->file("pipe.err");
  test::run_command("'" + std::string(SIGNTS_BIN) + "' render '" + in() +
                    "' --size 32x24 --supersample 1 --frames 0:5 -f mp4 -o - 2>'" + err +
                    "' | cat >/dev/null");
  const std::string text = read_all(err);
  EXPECT_NE(text.find("mp4 cannot be written to a pipe (it is not streamable): use -f matroska or mpegts"),
            std::string::npos)
      << text;
}

TEST_F(RenderCli, UnwritableOutputExitsFour) {
  EXPECT_EQ(signts("'" + in() + "' --size 32x24 --frames 0:2 -o /proc/no/such/dir/x.mp4"), 4);
}

}  // namespace
}  // namespace signts::render
