// SPDX-License-Identifier: MIT
// signts import as a user runs it: guessed rig maps (-v, --print-map, --map)
// and files of no known format (docs/format/import.md §1, §3.1, §3.2).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "test_data.hpp"

namespace signts::test {
namespace {

namespace fs = std::filesystem;

void write(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// "MOTION", `frames` lines at 25 fps: the root's six values, then `value` for each other channel.
std::string motion_section(int frames, const std::string& root, int others, const std::string& value) {
  std::string m = "MOTION\nFrames: " + std::to_string(frames) + "\nFrame Time: 0.04\n";
  for (int f = 0; f < frames; ++f) {
    m += root;
    for (int c = 0; c < others; ++c) m += value;
    m += "\n";
  }
  return m;
}

// A T-pose rig with Unity-style names, two frames.
std::string unity_rig() {
  std::string h =
      "HIERARCHY\nROOT Hips\n{\nOFFSET 0 100 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation "
      "Xrotation Yrotation\n";
  int channels = 6;
  auto joint = [&](const std::string& name, const char* offset) {
    h += "JOINT " + name + "\n{\nOFFSET " + offset + "\nCHANNELS 3 Zrotation Xrotation Yrotation\n";
    channels += 3;
  };
  joint("Spine", "0 10 0");
  joint("Chest", "0 20 0");
  joint("Neck", "0 13 0");
  joint("Head", "0 10 0");
  h += "End Site\n{\nOFFSET 0 22 0\n}\n}\n}\n";
  for (const char* s : {"L", "R"}) {
    const bool l = s[0] == 'L';
    joint(std::string("Shoulder_") + s, l ? "2.5 10 2" : "-2.5 10 2");
    joint(std::string("UpperArm_") + s, l ? "15.5 2 -2" : "-15.5 2 -2");
    joint(std::string("LowerArm_") + s, l ? "29 0 0" : "-29 0 0");
    joint(std::string("Hand_") + s, l ? "26 0 0" : "-26 0 0");
    h += std::string("End Site\n{\nOFFSET ") + (l ? "9 0 0" : "-9 0 0") + "\n}\n}\n}\n}\n}\n";
  }
  return h + "}\n}\n}\n" + motion_section(2, "0 100 0 0 0 0", channels - 6, " 0");
}

// A ManipNet-style one-hand rig (WRIST root, THUMB_CMC_FE, INDEX_MCP, ...), two frames.
std::string one_hand_rig() {
  std::string h =
      "HIERARCHY\nROOT WRIST\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation "
      "Xrotation Yrotation\n";
  int channels = 6;
  const std::vector<std::vector<std::string>> fingers = {
      {"THUMB_CMC_FE", "THUMB_CMC_AA", "THUMB_MCP_FE", "THUMB_IP_FE"},
      {"INDEX_MCP", "INDEX_PIP_FE", "INDEX_DIP_FE"},
      {"MIDDLE_MCP", "MIDDLE_PIP_FE", "MIDDLE_DIP_FE"},
      {"RING_MCP", "RING_PIP_FE", "RING_DIP_FE"},
      {"PINKY_MCP", "PINKY_PIP_FE", "PINKY_DIP_FE"}};
  int k = 0;
  for (const auto& finger : fingers) {
    for (std::size_t j = 0; j < finger.size(); ++j) {
      h += "JOINT " + finger[j] + "\n{\nOFFSET " + (j == 0 ? std::to_string(2 * k - 4) + " 8 0" : "0 3 0") +
           "\nCHANNELS 3 Zrotation Xrotation Yrotation\n";
      channels += 3;
    }
    h += "End Site\n{\nOFFSET 0 2 0\n}\n";
    for (std::size_t j = 0; j < finger.size(); ++j) h += "}\n";
    ++k;
  }
  return h + "}\n" + motion_section(2, "0 0 0 0 0 0", channels - 6, " 5");
}

// A motion file on standard input was spooled to /tmp/signts-stdin-XXXXXX:
// its warnings and meta "source" named that temporary, and a signal during
// the import left it behind. It is now a file "-" in a private directory that
// the run (or the signal) removes. A one-hand rig's side, which only its file
// name says, is warned of when the name says neither.
TEST(CliImport, StandardInputIsNamedDashAndLeavesNoTemporary) {
  ScratchDir dir("cli_import_stdin");
  write(dir.file("cup_rightHand.bvh"), one_hand_rig());
  fs::create_directories(dir.path() / "tmp");
  const std::string cmd = "cd '" + dir.path().string() + "' && TMPDIR='" + dir.file("tmp") +
                          "' '" SIGNTS_BIN "' import - -o piped.baf <cup_rightHand.bvh >out.txt 2>err.txt";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(dir.file("err.txt"));
  const std::string err = slurp(dir.file("err.txt"));
  EXPECT_EQ(err.find("signts-stdin"), std::string::npos) << err;
  EXPECT_NE(
      err.find("-: a one-hand rig, and the file name says neither left nor right: taken as the left hand"),
      std::string::npos)
      << err;
  EXPECT_TRUE(fs::is_empty(dir.path() / "tmp"));
  const std::string baf = slurp(dir.file("piped.baf"));
  EXPECT_NE(baf.find("- (bvh, rig manipnet-left)"), std::string::npos);
  EXPECT_EQ(baf.find("signts-stdin"), std::string::npos);
  // Named, the file says its side, and nothing is warned.
  auto named = run_signts(dir, "import cup_rightHand.bvh -o named.baf");
  ASSERT_EQ(named.exit_code, 0) << named.err;
  EXPECT_EQ(named.err.find("one-hand rig"), std::string::npos) << named.err;
  EXPECT_NE(slurp(dir.file("named.baf")).find("cup_rightHand.bvh (bvh, rig manipnet-right)"),
            std::string::npos);
}

// Blank lines between BVH frame lines were refused ("frame 0 has 0 values");
// Blender's reader skips them. A BVH of 0 frames imported as an empty clip
// (exit 0) that every later command refused; it is refused at once.
TEST(CliImport, BlankLinesBetweenBvhFramesAreSkippedAndNoFramesIsRefused) {
  ScratchDir dir("cli_import_blank");
  std::string rig = unity_rig();
  const std::size_t at = rig.find("Frame Time: 0.04\n") + std::string("Frame Time: 0.04\n").size();
  std::string spaced = rig.substr(0, at) + "\n";
  for (std::size_t from = at, nl; (nl = rig.find('\n', from)) != std::string::npos; from = nl + 1)
    spaced += rig.substr(from, nl + 1 - from) + "  \n";
  write(dir.file("spaced.bvh"), spaced);
  write(dir.file("plain.bvh"), rig);
  auto a = run_signts(dir, "import spaced.bvh -o spaced.baf");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(run_signts(dir, "import plain.bvh -o plain.baf").exit_code, 0);
  auto info = run_signts(dir, "info spaced.baf");
  EXPECT_NE(info.out.find("2 frames"), std::string::npos) << info.out;
  std::string none = rig.substr(0, at);
  none.replace(none.find("Frames: 2"), 9, "Frames: 0");
  write(dir.file("none.bvh"), none);
  auto z = run_signts(dir, "import none.bvh -o none.baf");
  EXPECT_EQ(z.exit_code, 3) << z.err;
  EXPECT_NE(z.err.find("none.bvh: the file holds no frames: nothing to import"), std::string::npos) << z.err;
  EXPECT_FALSE(fs::exists(dir.file("none.baf")));
  // An upper-case extension names a .pose file too (a BVH was written into x.POSE).
  ASSERT_EQ(run_signts(dir, "export spaced.baf -o x.POSE").exit_code, 0);
  EXPECT_NE(run_signts(dir, "info x.POSE").out.find("pose motion file"), std::string::npos);
  // A rate of 1e-7 fps made one frame of 11.6 days; rates start at 0.01 fps.
  auto slow = run_signts(dir, "import spaced.bvh --fps 0.0000001 -o slow.baf");
  EXPECT_EQ(slow.exit_code, 2) << slow.err;
  EXPECT_NE(slow.err.find("--fps must be a rate of 0.01 to 1000 frames/s"), std::string::npos) << slow.err;
}

TEST(CliImport, UnknownRigIsGuessedPrintedAndReadBack) {
  ScratchDir dir("cli_import_rig");
  write(dir.file("rig.bvh"), unity_rig());
  auto r = run_signts(dir, "import rig.bvh -o out.baf -v --print-map rig.map");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("bone map (rig auto)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("LowerArm_L"), std::string::npos) << r.err;
  ASSERT_TRUE(fs::exists(dir.file("out.baf")));
  const std::string map = slurp(dir.file("rig.map"));
  EXPECT_NE(map.find("rig auto"), std::string::npos) << map;
  EXPECT_NE(map.find("bone l_forearm"), std::string::npos) << map;
  EXPECT_NE(map.find("# not mapped: "), std::string::npos) << map;  // this rig has no legs and no fingers
  // The printed map, edited, goes back in with --map.
  write(dir.file("edited.map"), map + "option fixed_root\n");
  auto back = run_signts(dir, "import rig.bvh --map edited.map -o back.baf");
  ASSERT_EQ(back.exit_code, 0) << back.err;
  EXPECT_NE(slurp(dir.file("back.baf")).find("rig auto"), std::string::npos);
  // --print-map alone writes only the map; for a non-BVH input it is a usage error.
  auto only = run_signts(dir, "import rig.bvh --print-map only.map");
  EXPECT_EQ(only.exit_code, 0) << only.err;
  EXPECT_EQ(slurp(dir.file("only.map")), map);
  const std::string sample = std::string(SIGNTS_SOURCE_DIR) + "/samples/sgg_essen.pose";
  auto pose = run_signts(dir, "import '" + sample + "' --print-map pose.map");
  EXPECT_EQ(pose.exit_code, 2) << pose.err;
  EXPECT_FALSE(fs::exists(dir.file("pose.map")));
}

// Every command refuses an output that is its input (it was overwritten).
// info gives a BVH the rate import gives it (a frame time of 0.016667 read
// as 59.999 fps, and the text line cut it to 59.998); --aspect, which only
// keypoints take, says it is ignored for a BVH.
TEST(CliImport, InfoGivesABvhTheRateImportGivesIt) {
  ScratchDir dir("cli_import_rate");
  write(dir.file("rig.bvh"), unity_rig());
  std::string text = slurp(dir.file("rig.bvh"));
  const auto at = text.find("Frame Time:");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, text.find('\n', at) - at, "Frame Time: 0.016667");
  write(dir.file("rig60.bvh"), text);
  auto info = run_signts(dir, "info rig60.bvh");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find("at 60.000 fps"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("fps: 60\n"), std::string::npos) << info.out;
  auto imp = run_signts(dir, "import rig60.bvh --aspect 16:9 -o r.baf");
  ASSERT_EQ(imp.exit_code, 0) << imp.err;
  EXPECT_NE(imp.err.find("--aspect applies to keypoints"), std::string::npos) << imp.err;
}

// BVH options given for keypoints said nothing: a --map that does not even
// exist was taken in silence.
TEST(CliImport, BvhOptionsForKeypointsAreWarnedOfAsIgnored) {
  ScratchDir dir("cli_import_bvh_opts");
  auto imp = run_signts(dir, "import '" + signts::test::sample_path("sgg_essen.pose") +
                                 "' --map nonexistent.map --fixed-root -o k.baf");
  ASSERT_EQ(imp.exit_code, 0) << imp.err;
  EXPECT_NE(imp.err.find("--map applies to BVH, not to pose: ignored"), std::string::npos) << imp.err;
  EXPECT_NE(imp.err.find("--fixed-root applies to BVH"), std::string::npos) << imp.err;
}

TEST(CliImport, AnOutputThatIsTheInputIsRefused) {
  ScratchDir dir("cli_import_same");
  write(dir.file("rig.bvh"), unity_rig());
  for (const char* cmd : {"import rig.bvh -o rig.bvh", "import rig.bvh -o ./rig.bvh",
                          "export rig.bvh -o rig.bvh", "import rig.bvh --print-map rig.bvh"}) {
    auto r = run_signts(dir, cmd);
    EXPECT_EQ(r.exit_code, 2) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("is the input file"), std::string::npos) << cmd << ": " << r.err;
    EXPECT_EQ(slurp(dir.file("rig.bvh")), unity_rig()) << cmd;
  }
  EXPECT_EQ(run_signts(dir, "import rig.bvh -o rig.baf").exit_code, 0);
  // eval -o, train, bitrate --csv, render and view --screenshot turned their input into their
  // output, exit 0 (the decoded clip, a tables file, a CSV, a video).
  const std::string ts = std::string(SIGNTS_SOURCE_DIR) + "/samples/broadcast_cbr.ts";
  ASSERT_EQ(run_signts(dir, "mux '" + ts + "' --motion rig.baf -o in.ts").exit_code, 0);
  const std::string baf = slurp(dir.file("rig.baf")), muxed = slurp(dir.file("in.ts"));
  for (const char* cmd :
       {"eval rig.baf -o rig.baf", "train rig.baf -o ./rig.baf", "bitrate in.ts --csv in.ts",
        "render in.ts --frames 0:2 -o in.ts", "render rig.baf --compare in.ts -o in.ts",
        "view rig.baf --frames 2 --screenshot rig.baf"}) {
    auto r = run_signts(dir, cmd);
    EXPECT_EQ(r.exit_code, 2) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("is the input file"), std::string::npos) << cmd << ": " << r.err;
  }
  EXPECT_EQ(slurp(dir.file("rig.baf")), baf);
  EXPECT_EQ(slurp(dir.file("in.ts")), muxed);
}

using Json = nlohmann::json;

// import, export and generate have a --json report, as every report does:
// the clip as imported (frames, rate, the groups' valid share, the rig) and
// the importer's warnings.
TEST(CliImport, ImportExportAndGenerateReportInJson) {
  ScratchDir dir("cli_import_json");
  write(dir.file("rig.bvh"), unity_rig());
  auto r = run_signts(dir, "import rig.bvh -o rig.baf --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json j = Json::parse(r.out);
  EXPECT_EQ(j["command"], "import");
  EXPECT_EQ(j["input"], "rig.bvh");
  EXPECT_EQ(j["output"], "rig.baf");
  EXPECT_GT(j["frames"].get<int>(), 0);
  EXPECT_TRUE(j["groups_valid"].contains("right_hand"));
  EXPECT_DOUBLE_EQ(j["groups_valid"]["body"].get<double>(), 1.0);
  EXPECT_TRUE(j["rig"].is_string());
  EXPECT_TRUE(j["warnings"].is_array());
  EXPECT_EQ(run_signts(dir, "import rig.bvh -o - --json").exit_code, 2);
  auto e = run_signts(dir, "export rig.baf -o back.pose --json");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  EXPECT_EQ(Json::parse(e.out)["format"], "pose");
  auto g = run_signts(dir, "generate --seconds 2 -o g.baf --json");
  ASSERT_EQ(g.exit_code, 0) << g.err;
  EXPECT_EQ(Json::parse(g.out)["frames"], 50);
}

// info, export, eval and encode take a directory of OpenPose frames, as import does
// (before: "read failed: Is a directory").
TEST(CliImport, EveryCommandTakesADirectoryOfOpenPoseFrames) {
  ScratchDir dir("cli_import_openpose_dir");
  fs::create_directories(dir.file("frames"));
  std::string pose;
  for (int i = 0; i < 25; ++i)
    pose += (i ? "," : "") + std::to_string(900 + 10 * i) + "," + std::to_string(300 + 20 * i) + ",0.9";
  for (int k = 0; k < 3; ++k)
    write(dir.file("frames/take_" + std::to_string(k) + "_keypoints.json"),
          "{\"people\":[{\"pose_keypoints_2d\":[" + pose + "]}]}");
  for (const char* cmd : {"info frames", "export frames -o f.bvh", "eval -q frames", "encode frames -o f.sgn",
                          "import frames -o f.baf"}) {
    auto r = run_signts(dir, cmd);
    EXPECT_EQ(r.exit_code, 0) << cmd << ": " << r.err;
    EXPECT_EQ(r.err.find("Is a directory"), std::string::npos) << cmd << ": " << r.err;
  }
  EXPECT_NE(run_signts(dir, "info frames").out.find("openpose-json"), std::string::npos);
}

TEST(CliImport, NoHumanoidChainNamesTheMissingChains) {
  ScratchDir dir("cli_import_crane");
  write(dir.file("crane.bvh"),
        "HIERARCHY\nROOT Base\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\nJOINT Boom\n{\n"
        "OFFSET 0 10 0\nCHANNELS 3 Zrotation Xrotation Yrotation\nEnd Site\n{\nOFFSET 0 10 0\n}\n}\n}\n"
        "MOTION\nFrames: 1\nFrame Time: 0.04\n0 0 0 0 0 0\n");
  auto r = run_signts(dir, "import crane.bvh -o out.baf");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("crane.bvh: no humanoid chain found"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("left arm"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("spine to head"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.file("out.baf")));
}

TEST(CliImport, FilesOfNoFormatGetOneMessage) {
  ScratchDir dir("cli_import_format");
  write(dir.file("notes.baf"), "this is text, not a clip\n");
  write(dir.file("empty.bvh"), "");
  for (const char* cmd :
       {"import notes.baf -o out.baf", "import empty.bvh -o out.baf", "encode notes.baf -o out.sgn"}) {
    auto r = run_signts(dir, cmd);
    EXPECT_EQ(r.exit_code, 3) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("not a BAF, .pose, BVH or JSON file"), std::string::npos) << cmd << ": " << r.err;
    const std::string file = std::string(cmd).substr(std::string(cmd).find(' ') + 1);
    EXPECT_NE(r.err.find(file.substr(0, file.find(' ')) + ": "), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir.file("out.baf")));
  EXPECT_FALSE(fs::exists(dir.file("out.sgn")));
}

}  // namespace
}  // namespace signts::test
