// SPDX-License-Identifier: MIT
#include "signts/import/importer.hpp"

#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include "import_test_util.hpp"
#include "signts/codec/baf.hpp"
#include "test_data.hpp"

namespace signts::import {
namespace {

namespace fs = std::filesystem;

void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

// An OpenPose frame of a signer facing the camera, arms down, elbows slightly
// bent; `raise_right` lifts the right forearm (wrist above the elbow), `drop`
// leaves out those body points (confidence 0: out of frame).
// `turned`: the picture stored turned clockwise by that many quarter turns
// (a 1000 x 1000 picture: (x, y) -> (1000 - y, x) per quarter), as a phone's
// portrait video is when the player's rotation is lost.
// `points`: body points set to (x, y, confidence) after the rest.
struct BodyPointSet {
  int i;
  float x, y, c;
};
std::string frame(int k, bool raise_right = false, std::initializer_list<int> drop = {}, int turned = 0,
                  std::initializer_list<BodyPointSet> points = {}) {
  float body[25][3] = {};
  auto set = [&](int i, float x, float y) {
    body[i][0] = x;
    body[i][1] = y;
    body[i][2] = 0.9f;
  };
  set(0, 500, 200);
  set(1, 500, 300);  // nose, neck
  set(2, 410, 300);
  set(3, 400, 420);
  set(4, 420 + k, 520);  // right shoulder, elbow, wrist
  set(5, 590, 300);
  set(6, 600, 420);
  set(7, 580 - k, 520);  // left
  set(15, 480, 185);
  set(16, 520, 185);
  set(17, 460, 195);
  set(18, 540, 195);  // eyes, ears
  if (raise_right) set(4, 400 + k, 320);
  for (const int i : drop) body[i][2] = 0;
  for (const auto& b : points) {
    body[b.i][0] = b.x;
    body[b.i][1] = b.y;
    body[b.i][2] = b.c;
  }
  for (int q = 0; q < turned; ++q)
    for (auto& b : body)
      if (b[2] > 0) b[0] = 1000 - std::exchange(b[1], b[0]);
  std::string pose;
  for (int i = 0; i < 25; ++i)
    for (int c = 0; c < 3; ++c) pose += (i || c ? "," : "") + std::to_string(body[i][c]);
  return "{\"version\":1.3,\"people\":[{\"pose_keypoints_2d\":[" + pose + "]}]}";
}

TEST(Importer, ReadsADirectoryOfOpenPoseFrames) {
  const fs::path dir = fs::temp_directory_path() / "signts_openpose_dir";
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (int k = 0; k < 10; ++k)
    write(dir / ("take_00000000000" + std::to_string(k) + "_keypoints.json"), frame(k));
  EXPECT_EQ(detect_format(dir.string()), MotionFormat::OpenPoseJson);
  ImportOptions o;
  o.source_fps = 30;
  auto clip = import_file(dir.string(), o);
  ASSERT_TRUE(clip.ok()) << clip.error().message();
  EXPECT_EQ(clip->frames.size(), 10u);
  EXPECT_EQ(clip->rate, (codec::FrameRate{30, 1}));
  EXPECT_TRUE(clip->frames[3].group_valid(codec::Group::Body));
  EXPECT_FALSE(clip->frames[3].group_valid(codec::Group::LeftHand));  // no hand arrays: missing, held at rest
  EXPECT_EQ(clip->frames[3].bones[40], clip->skeleton.rest[40]);
  EXPECT_NE(clip->meta_value("source").find("openpose-json"), std::string::npos);
  auto info = probe_motion_file(dir.string());
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->frames, 10u);
  EXPECT_NE(describe_motion_file(*info).find("format: openpose-json"), std::string::npos);
  write(dir / "take_000000000010_keypoints.json", "{\"people\":[{\"pose_keypoints_2d\":[1,2]}]}");
  auto bad = import_file(dir.string(), o);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message().find("take_000000000010_keypoints.json"), std::string::npos)
      << bad.error().message();
  fs::remove_all(dir);
}

// docs/format/import.md §9: keypoints of which no frame fits anything (no person in
// any frame, or every confidence 0) are refused, not imported into a clip at rest
// flagged invalid throughout; one frame with a person is enough.
// OpenPose writes both hands for every person, with confidences of 0.01-0.2
// where it found no hand: such a hand (its median point under 0.2) is
// missing, not fitted from noise; a hand it saw imports.
TEST(Importer, AnOpenPoseHandOfNoiseLevelConfidencesIsMissing) {
  const fs::path dir = fs::temp_directory_path() / "signts_openpose_hand_conf";
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (int k = 0; k < 10; ++k) {
    std::string hand;
    const float c = k < 5 ? 0.6f : 0.05f;
    for (int i = 0; i < 21; ++i) {
      const int finger = i == 0 ? 0 : (i - 1) / 4, seg = i == 0 ? 0 : (i - 1) % 4 + 1;
      const float x = 420.0f + (i == 0 ? 0.0f : (finger - 2) * 10.0f), y = 520.0f + seg * 12.0f;
      hand += (i ? "," : "") + std::to_string(x) + "," + std::to_string(y) + "," + std::to_string(c);
    }
    std::string text = frame(0);
    text.insert(text.rfind("]}]}") + 1, ",\"hand_right_keypoints_2d\":[" + hand + "]");
    write(dir / ("take_00000000000" + std::to_string(k) + "_keypoints.json"), text);
  }
  ImportOptions o;
  o.source_fps = 25;
  auto clip = import_file(dir.string(), o);
  ASSERT_TRUE(clip.ok()) << clip.error().message();
  ASSERT_EQ(clip->frames.size(), 10u);
  for (std::size_t f = 0; f < 10; ++f)
    EXPECT_EQ(clip->frames[f].group_valid(codec::Group::RightHand), f < 5) << f;
  fs::remove_all(dir);
}

TEST(Importer, KeypointsWithNoOneInAnyFrameAreRefused) {
  const fs::path dir = fs::temp_directory_path() / "signts_openpose_nobody";
  // Every confidence 0: the same points, unseen.
  auto unseen = [](std::string text) {
    const std::size_t open = text.find('[', text.find("pose_keypoints_2d"));
    const std::size_t close = text.find(']', open);
    std::istringstream values(text.substr(open + 1, close - open - 1));
    std::string v, out;
    for (int i = 0; std::getline(values, v, ','); ++i) out += (i ? "," : "") + (i % 3 == 2 ? "0" : v);
    return text.substr(0, open + 1) + out + text.substr(close);
  };
  for (int conf0 = 0; conf0 < 2; ++conf0) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    for (int k = 0; k < 5; ++k)
      write(dir / ("take_" + std::to_string(k) + "_keypoints.json"),
            conf0 ? unseen(frame(k)) : "{\"version\":1.3,\"people\":[]}");
    auto clip = import_file(dir.string());
    ASSERT_FALSE(clip.ok()) << conf0;
    EXPECT_EQ(clip.error().code, core::ErrorCode::NotFound);
    EXPECT_NE(clip.error().message().find("no person in any of 5 frames"), std::string::npos)
        << clip.error().message();
  }
  write(dir / "take_5_keypoints.json", frame(5));
  EXPECT_TRUE(import_file(dir.string()).ok());
  fs::remove_all(dir);
}

// docs/format/import.md §9: an arm the tracker does not see (out of frame)
// is filled like any gap while the torso, the head and the other arm are
// seen, and the body stays valid, so the tracked arm holds its hand up where
// it signs (fingerspelling crops show one arm). Without the torso, or with
// neither arm, the body is invalid.
TEST(Importer, ABodyWithOneArmOutOfFrameStaysValid) {
  const fs::path dir = fs::temp_directory_path() / "signts_openpose_one_arm";
  struct Case {
    std::initializer_list<int> drop;
    bool body_valid;
  };
  for (const Case c :
       {Case{{6, 7}, true}, Case{{}, true}, Case{{5, 6, 7}, false}, Case{{3, 4, 6, 7}, false}}) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    for (int k = 0; k < 6; ++k)
      write(dir / ("take_00000000000" + std::to_string(k) + "_keypoints.json"), frame(k, true, c.drop));
    ImportOptions o;
    o.source_fps = 25;
    ImportDetails d;
    auto clip = import_file(dir.string(), o, &d);
    ASSERT_TRUE(clip.ok()) << clip.error().message();
    std::string what = "dropped:";
    for (const int i : c.drop) what += " " + std::to_string(i);
    for (const auto& fr : clip->frames) EXPECT_EQ(fr.group_valid(codec::Group::Body), c.body_valid) << what;
    // Nothing else in these frames: a body never fitted is said (import.md §9).
    EXPECT_EQ(d.warnings.size() == 1 &&
                  d.warnings[0].find("nothing fitted in any of 6 frames") != std::string::npos,
              !c.body_valid)
        << what;
    if (!c.body_valid) continue;
    // The right forearm points up (image y down: the wrist above the elbow).
    const auto fb = static_cast<std::size_t>(clip->skeleton.find("r_forearm"));
    const auto pos = test::joint_positions(*clip, clip->frames[3]);
    EXPECT_GT(test::bone_tip(*clip, clip->frames[3], fb).y, pos[fb].y + 100) << what;
    const auto lb = static_cast<std::size_t>(clip->skeleton.find("l_forearm"));
    if (c.drop.size() == 2) {  // the unseen left arm: a leading gap, at rest
      EXPECT_EQ(clip->frames[3].bones[lb], clip->skeleton.rest[lb]) << what;
    }
  }
  fs::remove_all(dir);
}

// docs/format/import.md §8: an elbow the tracker is unsure of (0.1 < c <=
// 0.3, at the picture's edge) joins a shoulder and a wrist it sees, when both
// segments are within reach of our arm; a weaker one, or one out of reach,
// leaves the arm unseen (filled like a gap, at rest here).
TEST(Importer, AnUnsureElbowJoinsASeenShoulderAndWrist) {
  const fs::path dir = fs::temp_directory_path() / "signts_openpose_unsure_elbow";
  struct Case {
    float c, x, y;
    bool arm_fitted;
  };
  for (const Case c : {Case{0.2f, 400, 420, true}, Case{0.05f, 400, 420, false}, Case{0.2f, 100, 900, false},
                       Case{0.9f, 400, 420, true}}) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    for (int k = 0; k < 6; ++k)
      write(dir / ("take_00000000000" + std::to_string(k) + "_keypoints.json"),
            frame(k, true, {}, 0, {{3, c.x, c.y, c.c}}));
    ImportOptions o;
    o.source_fps = 25;
    auto clip = import_file(dir.string(), o);
    ASSERT_TRUE(clip.ok()) << clip.error().message();
    const std::string what =
        "elbow c " + std::to_string(c.c) + " at " + std::to_string(c.x) + "," + std::to_string(c.y);
    for (const auto& fr : clip->frames)
      EXPECT_TRUE(fr.group_valid(codec::Group::Body)) << what;  // the left arm
    const auto fb = static_cast<std::size_t>(clip->skeleton.find("r_forearm"));
    const auto pos = test::joint_positions(*clip, clip->frames[3]);
    const bool raised = test::bone_tip(*clip, clip->frames[3], fb).y > pos[fb].y + 100;  // wrist above elbow
    EXPECT_EQ(raised, c.arm_fitted) << what;
    if (!c.arm_fitted) {
      EXPECT_EQ(clip->frames[3].bones[fb], clip->skeleton.rest[fb]) << what;
    }
  }
  fs::remove_all(dir);
}

// docs/format/import.md §7.1: a picture stored turned (the head points to
// the side or down in most frames) is turned upright before fitting, by
// itself or as asked, and the clip says so; an upright one is left alone.
TEST(Importer, ASignerLyingOnThePicturesSideIsTurnedUpright) {
  const fs::path dir = fs::temp_directory_path() / "signts_openpose_turned";
  auto import_turned = [&](int turned, int rotate_cw, ImportDetails* d) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    for (int k = 0; k < 6; ++k)
      write(dir / ("take_00000000000" + std::to_string(k) + "_keypoints.json"), frame(k, true, {}, turned));
    ImportOptions o;
    o.source_fps = 25;
    o.rotate_cw = rotate_cw;
    return import_file(dir.string(), o, d);
  };
  ImportDetails d;
  const auto upright = import_turned(0, -1, &d);
  ASSERT_TRUE(upright.ok()) << upright.error().message();
  EXPECT_EQ(upright->meta_value("upright"), "");
  EXPECT_TRUE(d.warnings.empty());
  EXPECT_EQ(d.rotated_cw, 0);
  const auto ref = test::joint_positions(*upright, upright->frames[3]);
  auto max_apart = [&](const codec::Clip& c) {
    const auto pos = test::joint_positions(c, c.frames[3]);
    double m = 0;
    for (std::size_t b = 0; b < pos.size(); ++b) m = std::max(m, double(glm::length(pos[b] - ref[b])));
    return m;
  };
  for (int turned = 1; turned < 4; ++turned) {
    const int back = (4 - turned) % 4 * 90;
    const auto automatic = import_turned(turned, -1, &d);
    ASSERT_TRUE(automatic.ok()) << automatic.error().message();
    EXPECT_LT(max_apart(*automatic), 1e-3) << "turned " << turned;
    EXPECT_EQ(d.rotated_cw, back);
    EXPECT_EQ(automatic->meta_value("upright").rfind(std::to_string(back) + " degrees clockwise (auto: ", 0),
              0u)
        << automatic->meta_value("upright");
    ASSERT_EQ(d.warnings.size(), 1u);
    EXPECT_NE(d.warnings[0].find("in 6 of 6 frames"), std::string::npos) << d.warnings[0];
    const auto asked = import_turned(turned, back, &d);
    ASSERT_TRUE(asked.ok());
    EXPECT_LT(max_apart(*asked), 1e-3);
    EXPECT_TRUE(d.warnings.empty());
    EXPECT_NE(asked->meta_value("upright").find("asked for"), std::string::npos);
    // Kept as stored, the signer is fitted lying down: the body is far from the upright one.
    const auto kept = import_turned(turned, 0, &d);
    ASSERT_TRUE(kept.ok());
    EXPECT_GT(max_apart(*kept), 100.0) << "turned " << turned;
  }
  const auto bad = import_turned(1, 45, &d);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, core::ErrorCode::InvalidArgument);
  fs::remove_all(dir);
}

// An OpenPose frame of the signer from its COCO model (18 body points), the
// right forearm raised (wrist above the elbow) when asked.
std::string openpose_coco18(bool raise_right) {
  const std::array<std::array<float, 2>, 18> p = {{{500, 200},
                                                   {500, 300},
                                                   {410, 300},
                                                   {400, 420},
                                                   {420, 520},
                                                   {590, 300},
                                                   {600, 420},
                                                   {580, 520},
                                                   {440, 600},
                                                   {440, 750},
                                                   {440, 900},
                                                   {560, 600},
                                                   {560, 750},
                                                   {560, 900},
                                                   {480, 185},
                                                   {520, 185},
                                                   {460, 195},
                                                   {540, 195}}};
  std::string pose;
  for (std::size_t i = 0; i < p.size(); ++i)
    pose += (pose.empty() ? "" : ",") + std::to_string(p[i][0]) + "," +
            std::to_string(i == 4 && raise_right ? 320.0f : p[i][1]) + ",0.9";
  return "{\"people\":[{\"pose_keypoints_2d\":[" + pose + "]}]}";
}

// A signer facing the camera in MS COCO's 17 body points (image x, y),
// the right forearm raised (wrist above the elbow) when asked.
std::vector<std::array<float, 2>> coco17(bool raise_right) {
  return {{500, 200},
          {520, 185},
          {480, 185},
          {540, 195},
          {460, 195},
          {590, 300},
          {410, 300},
          {600, 420},
          {400, 420},
          {580, 520},
          {raise_right ? 400.0f : 420.0f, raise_right ? 320.0f : 520.0f},
          {560, 600},
          {440, 600},
          {560, 750},
          {440, 750},
          {560, 900},
          {440, 900}};
}

// The points of an n-point set (17 COCO body, 26 Halpe body, 136 Halpe,
// 133 COCO-WholeBody): the body first, the rest spread out at score 0.9.
std::vector<std::array<float, 2>> keypoints_of(std::size_t n, bool raise_right) {
  auto p = coco17(raise_right);
  for (std::size_t i = 17; i < n; ++i)
    p.push_back({300.0f + float(i % 20) * 10, 100.0f + float(i / 20) * 10});
  return p;
}

bool right_forearm_raised(const codec::Clip& clip, std::size_t f) {
  const auto fb = static_cast<std::size_t>(clip.skeleton.find("r_forearm"));
  const auto pos = test::joint_positions(clip, clip.frames[f]);
  return test::bone_tip(clip, clip.frames[f], fb).y > pos[fb].y + 100;
}

// docs/format/import.md §6: MMPose predictions with COCO-WholeBody (133),
// Halpe (136, 26) or COCO body (17) instances; another count is an error
// naming the place.
TEST(Importer, MmposePredictionsOfEveryKeypointSetImport) {
  const fs::path path = fs::temp_directory_path() / "signts_mmpose_sets.json";
  for (const std::size_t n : {17u, 26u, 133u, 136u}) {
    std::string text = "[";
    for (int f = 0; f < 4; ++f) {
      std::string kp, sc;
      for (const auto& p : keypoints_of(n, true)) {
        kp += (kp.empty() ? "[" : ",[") + std::to_string(p[0]) + "," + std::to_string(p[1]) + "]";
        sc += (sc.empty() ? "" : ",") + std::string("0.9");
      }
      text += (f ? "," : "") + std::string("{\"frame_id\":") + std::to_string(f) +
              ",\"instances\":[{\"keypoints\":[" + kp + "],\"keypoint_scores\":[" + sc + "]}]}";
    }
    write(path, text + "]");
    auto clip = import_file(path.string());
    ASSERT_TRUE(clip.ok()) << n << ": " << clip.error().message();
    ASSERT_EQ(clip->frames.size(), 4u);
    EXPECT_TRUE(clip->frames[2].group_valid(codec::Group::Body)) << n;
    EXPECT_TRUE(right_forearm_raised(*clip, 2)) << n;
    EXPECT_EQ(clip->frames[2].group_valid(codec::Group::LeftHand), n > 100) << n;
    // The meta names the keypoint set (it said coco-wholebody for every one).
    const char* set = n == 17 ? "coco-17" : n == 26 ? "halpe-26" : n == 133 ? "coco-wholebody" : "halpe-136";
    EXPECT_NE(clip->meta_value("source").find(std::string("mmpose-json, ") + set + ")"), std::string::npos)
        << n << ": " << clip->meta_value("source");
  }
  write(path, "[{\"instances\":[{\"keypoints\":[[1,2],[3,4]],\"keypoint_scores\":[1,1]}]}]");
  auto bad = import_file(path.string());
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message().find("/0/instances/0/keypoints: holds 2 points, not 133 (COCO-WholeBody)"),
            std::string::npos)
      << bad.error().message();
  fs::remove(path);
}

// MMPose JSON with NaN (Python's json.dump of a lost point's coordinate or
// score) imports as the same file with those points missing, with a warning.
TEST(Importer, MmposeNanValuesImportAsMissingPointsWithAWarning) {
  const fs::path path = fs::temp_directory_path() / "signts_mmpose_nan.json";
  const auto text = [](const char* lost) {
    std::string t = "[";
    for (int f = 0; f < 4; ++f) {
      std::string kp, sc;
      std::size_t i = 0;
      for (const auto& p : keypoints_of(133, true)) {
        const bool gone = f == 2 && i == 9;  // the right wrist of frame 2
        kp += (kp.empty() ? "[" : ",[") +
              (gone && lost[0] == 'x' ? std::string("NaN") : std::to_string(p[0])) + "," +
              std::to_string(p[1]) + "]";
        sc += (sc.empty() ? "" : ",") +
              (gone ? std::string(lost[0] == 'x' ? "0.9" : lost) : std::string("0.9"));
        ++i;
      }
      t += (f ? "," : "") + std::string("{\"frame_id\":") + std::to_string(f) +
           ",\"instances\":[{\"keypoints\":[" + kp + "],\"keypoint_scores\":[" + sc + "]}]}";
    }
    return t + "]";
  };
  write(path, text("0"));
  const auto missing = import_file(path.string());
  ASSERT_TRUE(missing.ok()) << missing.error().message();
  for (const char* lost : {"x", "NaN", "-Infinity"}) {
    write(path, text(lost));
    ImportDetails d;
    const auto clip = import_file(path.string(), {}, &d);
    ASSERT_TRUE(clip.ok()) << lost << ": " << clip.error().message();
    EXPECT_EQ(clip->frames, missing->frames) << lost;
    ASSERT_EQ(d.warnings.size(), 1u) << lost;
    EXPECT_NE(
        d.warnings[0].find("1 NaN or Infinity values (not JSON; Python's json.dump writes them) are read as "
                           "out of range: a point holding one is missing"),
        std::string::npos)
        << d.warnings[0];
  }
  fs::remove(path);
}

// AlphaPose results: one entry per person and image; frames by the number in
// the image name (an image without a person is a missing frame), the person
// with the highest score in each; OpenPose's COCO model (18 points) too.
// A NaN in one person's point (AlphaPose results written by Python) makes that
// point unseen for the choice of the signer too: it put that person's centre
// 1e300 away, and the bystander was followed for the rest of the clip. A NaN
// score wins nothing.
TEST(Importer, AlphaPoseNanPointsDoNotHandTheSignerOver) {
  const fs::path path = fs::temp_directory_path() / "signts_alphapose_nan.json";
  auto entry = [](int image, const std::string& score, bool raise, bool nan_wrist) {
    std::string kp;
    std::size_t i = 0;
    for (const auto& p : keypoints_of(17, raise)) {
      const bool nan = nan_wrist && i == 9;  // COCO left_wrist
      kp += (kp.empty() ? "" : ",") + (nan ? std::string("NaN") : std::to_string(p[0])) + "," +
            std::to_string(p[1]) + ",0.9";
      ++i;
    }
    return "{\"image_id\":\"frame_000" + std::to_string(image) + ".jpg\",\"keypoints\":[" + kp +
           "],\"score\":" + score + "}";
  };
  std::string text = "[";
  for (int f = 0; f < 5; ++f)
    text += std::string(f ? "," : "") + entry(f, "2.9", true, f == 2) + "," +
            entry(f, f == 0 ? "NaN" : "1.0", false, false);
  write(path, text + "]");
  ImportDetails d;
  auto clip = import_file(path.string(), {}, &d);
  ASSERT_TRUE(clip.ok()) << clip.error().message();
  ASSERT_EQ(clip->frames.size(), 5u);
  for (std::size_t f : {0u, 1u, 3u, 4u}) EXPECT_TRUE(right_forearm_raised(*clip, f)) << f;
  fs::remove(path);
}

TEST(Importer, AlphaPoseResultsAndOpenPoseCocoImport) {
  const fs::path path = fs::temp_directory_path() / "signts_alphapose.json";
  auto entry = [](const std::string& image, double score, bool raise, std::size_t n) {
    std::string kp;
    for (const auto& p : keypoints_of(n, raise))
      kp += (kp.empty() ? "" : ",") + std::to_string(p[0]) + "," + std::to_string(p[1]) + ",0.9";
    return "{\"image_id\":\"" + image + "\",\"category_id\":1,\"keypoints\":[" + kp +
           "],\"score\":" + std::to_string(score) + "}";
  };
  for (const std::size_t n : {17u, 136u}) {
    // Image 2 has no one; image 1 two people, the signer (raised arm) scoring higher.
    write(path, "[" + entry("frame_0000.jpg", 2.5, true, n) + "," + entry("frame_0001.jpg", 1.0, false, n) +
                    "," + entry("frame_0001.jpg", 2.9, true, n) + "," +
                    entry("frame_0003.jpg", 2.7, true, n) + "]");
    auto clip = import_file(path.string());
    ASSERT_TRUE(clip.ok()) << clip.error().message();
    ASSERT_EQ(clip->frames.size(), 4u);
    EXPECT_NE(clip->meta_value("source").find("alphapose-json"), std::string::npos);
    const auto info = probe_motion_file(path.string());
    ASSERT_TRUE(info.ok());
    EXPECT_NE(describe_motion_file(*info).find("format: alphapose-json"), std::string::npos);
    EXPECT_TRUE(clip->frames[1].group_valid(codec::Group::Body));
    EXPECT_TRUE(right_forearm_raised(*clip, 1));
    EXPECT_FALSE(clip->frames[2].group_valid(codec::Group::Body));  // no one in image 2: a gap
    EXPECT_EQ(clip->frames[3].group_valid(codec::Group::RightHand), n == 136);
  }
  write(path, "[" + entry("a.jpg", 1, true, 17) + ",{\"image_id\":\"b.jpg\",\"keypoints\":[1,2,3]}]");
  auto bad = import_file(path.string());
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message().find("/1/keypoints: holds 3 numbers, earlier entries 51"),
            std::string::npos)
      << bad.error().message();
  fs::remove(path);
  // OpenPose JSON from its COCO model: 18 body points.
  const fs::path dir = fs::temp_directory_path() / "signts_openpose_coco18";
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (int k = 0; k < 3; ++k)
    write(dir / ("take_00000000000" + std::to_string(k) + "_keypoints.json"), openpose_coco18(true));
  auto op = import_file(dir.string());
  ASSERT_TRUE(op.ok()) << op.error().message();
  EXPECT_TRUE(op->frames[1].group_valid(codec::Group::Body));
  EXPECT_TRUE(right_forearm_raised(*op, 1));
  fs::remove_all(dir);
}

// A source rate under 1 fps stays a valid rate (millionths) that the BAF
// reader takes back; resampling it to 25 fps, which would make tens of
// thousands of frames from three, is refused with the reason.
TEST(Importer, ASlowSourceRateIsKeptAndItsHugeResamplingRefused) {
  const fs::path path = fs::temp_directory_path() / "signts_slow.bvh";
  write(
      path,
      "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation "
      "Yrotation\n JOINT Head\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  End Site\n "
      " "
      "{\n   OFFSET 0 10 0\n  }\n }\n}\nMOTION\nFrames: 3\nFrame Time: 3599\n0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 "
      "0 "
      "0 0\n0 0 0 0 0 0 0 0 0\n");
  auto clip = import_file(path.string());
  ASSERT_TRUE(clip.ok()) << clip.error().message();
  EXPECT_EQ(clip->rate, (codec::FrameRate{1, 3599}));  // 139/500000 before the simplest fraction
  auto back = codec::parse_baf(codec::format_baf(*clip));
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(back->rate, clip->rate);
  ImportOptions o;
  o.fps = 25;
  auto huge = import_file(path.string(), o);
  ASSERT_FALSE(huge.ok());
  EXPECT_EQ(huge.error().code, core::ErrorCode::BadValue);
  EXPECT_NE(huge.error().message().find("signts_slow.bvh: resampling 3 frames at 0.000277855 fps to 25 fps"),
            std::string::npos)
      << huge.error().message();
  fs::remove(path);
}

// docs/format/import.md §6: a tool lists people in the order it finds them,
// which changes from frame to frame (OpenPose; MMPose by score). The signer is
// the person nearest the one taken before; at the start, the most confident.
// Here the signer (right forearm raised, scores 0.9) and a presenter beside them
// (arms down, 300 px to the right, scores 0.6) swap places in the lists after
// frame 2.
// An OpenPose BODY_25 frame of a signer facing the camera in a 1920x1080
// picture (a person's proportions: shoulders 360 px apart, 500 px over the
// hips and 240 px under the eyes), in pixels or, as OpenPose writes with
// --keypoint_scale 3, normalised by the picture's width and height.
std::string openpose_1080p(int k, bool normalised, float width = 1920, float zoom = 1,
                           bool ankles_below = false) {
  std::array<std::array<float, 3>, 25> b{};
  auto set = [&](int i, float x, float y) { b[static_cast<std::size_t>(i)] = {x, y, 0.9f}; };
  if (ankles_below) set(11, 900, 1242), set(14, 1020, 1242);  // ankles under the picture (y 1.15)
  set(0, 960, 290);                                           // nose
  set(1, 960, 500);                                           // neck
  set(2, 780, 500);
  set(3, 760, 700);
  set(4, 820 + 4.0f * k, 860 - 6.0f * k);  // right shoulder, elbow, wrist
  set(5, 1140, 500);
  set(6, 1160, 700);
  set(7, 1100 - 3.0f * k, 860);  // left
  set(8, 960, 1000);
  set(9, 860, 1000);
  set(12, 1060, 1000);  // mid-hip, hips
  set(15, 930, 260);
  set(16, 990, 260);
  set(17, 900, 275);
  set(18, 1020, 275);  // eyes, ears
  std::string pose;
  for (const auto& p : b)
    for (int c = 0; c < 3; ++c) {
      const float at = c == 0 && p[2] > 0 ? p[c] + (width - 1920) / 2 : p[c];  // the picture's middle
      const float v = normalised && c < 2 && p[2] > 0 ? zoom * at / (c == 0 ? width : 1080.0f) : at;
      pose += (pose.empty() ? "" : ",") + std::to_string(v);
    }
  return "{\"people\":[{\"pose_keypoints_2d\":[" + pose + "]}]}";
}

// docs/format/import.md §7.2: keypoints normalised to the picture in a file
// without its size get one scale for x and y by the picture's aspect,
// estimated from the body (with a warning) or given (--aspect): the same
// motion as the frames in pixels. In pixels, --aspect is ignored, with a warning.
TEST(Importer, KeypointsNormalisedToThePictureImportAsInPixels) {
  const fs::path base = fs::temp_directory_path() / "signts_normalised";
  fs::remove_all(base);
  for (const char* d : {"px", "norm", "norm43"}) fs::create_directories(base / d);
  for (int k = 0; k < 12; ++k) {
    const std::string name = "take_" + std::to_string(k) + "_keypoints.json";
    write(base / "px" / name, openpose_1080p(k, false));
    write(base / "norm" / name, openpose_1080p(k, true));
    write(base / "norm43" / name, openpose_1080p(k, true, 1440));  // the same signer in a 4:3 picture
  }
  auto px = import_file((base / "px").string());
  ASSERT_TRUE(px.ok()) << px.error().message();
  EXPECT_EQ(px->meta_value("aspect"), "");
  auto same = [&](const codec::Clip& c) {
    double worst = 0;
    for (std::size_t f = 0; f < c.frames.size(); ++f) {
      const auto a = test::joint_positions(*px, px->frames[f]), b = test::joint_positions(c, c.frames[f]);
      for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, double(glm::length(a[i] - b[i])));
    }
    return worst;
  };
  ImportDetails d;
  auto est = import_file((base / "norm").string(), {}, &d);
  ASSERT_TRUE(est.ok()) << est.error().message();
  EXPECT_EQ(est->meta_value("aspect").rfind("16:9 (estimated from the body", 0), 0u)
      << est->meta_value("aspect");
  EXPECT_DOUBLE_EQ(d.aspect, 16.0 / 9);
  ASSERT_EQ(d.warnings.size(), 1u);
  EXPECT_NE(d.warnings[0].find("normalised to the picture"), std::string::npos) << d.warnings[0];
  EXPECT_LT(same(*est), 0.5);
  auto est43 = import_file((base / "norm43").string());
  ASSERT_TRUE(est43.ok());
  EXPECT_EQ(est43->meta_value("aspect").rfind("4:3 (estimated", 0), 0u) << est43->meta_value("aspect");
  EXPECT_LT(same(*est43), 0.5);
  ImportOptions o;
  o.aspect = 16.0 / 9;
  ImportDetails given;
  auto told = import_file((base / "norm").string(), o, &given);
  ASSERT_TRUE(told.ok());
  EXPECT_EQ(told->meta_value("aspect"), "16:9 (given)");
  EXPECT_TRUE(given.warnings.empty());
  EXPECT_LT(same(*told), 0.5);
  o.aspect = 4.0 / 3;  // a wrong aspect squeezes the signer: the arms come out elsewhere
  EXPECT_GT(same(import_file((base / "norm").string(), o).value()), 20.0);
  ImportDetails ignored;
  ASSERT_TRUE(import_file((base / "px").string(), o, &ignored).ok());
  ASSERT_EQ(ignored.warnings.size(), 1u);
  EXPECT_NE(ignored.warnings[0].find("--aspect is for keypoints normalised"), std::string::npos);
  fs::remove_all(base);
}

// docs/format/import.md §7.2: a few points just outside the picture (ankles at
// y 1.15) do not make normalised keypoints pixels, so --aspect is used; keypoints
// neither clearly normalised nor in pixels (0..2) are taken as pixels with a
// warning, and as normalised with a warning when --aspect asks.
TEST(Importer, NormalisedKeypointsWithPointsJustOutsideThePictureStayNormalised) {
  const fs::path base = fs::temp_directory_path() / "signts_normalised_outside";
  fs::remove_all(base);
  for (const char* d : {"px", "out", "zoom"}) fs::create_directories(base / d);
  for (int k = 0; k < 12; ++k) {
    const std::string name = "take_" + std::to_string(k) + "_keypoints.json";
    write(base / "px" / name, openpose_1080p(k, false, 1920, 1, true));
    write(base / "out" / name, openpose_1080p(k, true, 1920, 1, true));
    write(base / "zoom" / name, openpose_1080p(k, true, 1920, 2));
  }
  auto px = import_file((base / "px").string());
  ASSERT_TRUE(px.ok()) << px.error().message();
  ImportOptions o;
  o.aspect = 16.0 / 9;
  ImportDetails d;
  auto out = import_file((base / "out").string(), o, &d);
  ASSERT_TRUE(out.ok()) << out.error().message();
  EXPECT_EQ(out->meta_value("aspect"), "16:9 (given)");
  EXPECT_TRUE(d.warnings.empty()) << d.warnings[0];
  double worst = 0;
  for (std::size_t f = 0; f < px->frames.size(); ++f) {
    const auto a = test::joint_positions(*px, px->frames[f]), b = test::joint_positions(*out, out->frames[f]);
    for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, double(glm::length(a[i] - b[i])));
  }
  EXPECT_LT(worst, 0.5);
  auto est = import_file((base / "out").string());
  ASSERT_TRUE(est.ok());
  EXPECT_EQ(est->meta_value("aspect").rfind("16:9 (estimated", 0), 0u) << est->meta_value("aspect");
  ImportDetails as_pixels;
  auto zoom = import_file((base / "zoom").string(), {}, &as_pixels);
  ASSERT_TRUE(zoom.ok());
  EXPECT_EQ(zoom->meta_value("aspect"), "");
  ASSERT_EQ(as_pixels.warnings.size(), 1u);
  EXPECT_NE(as_pixels.warnings[0].find("taken as pixels (--aspect"), std::string::npos)
      << as_pixels.warnings[0];
  ImportDetails asked;
  auto zoom_given = import_file((base / "zoom").string(), o, &asked);
  ASSERT_TRUE(zoom_given.ok());
  EXPECT_EQ(zoom_given->meta_value("aspect"), "16:9 (given)");
  ASSERT_EQ(asked.warnings.size(), 1u);
  EXPECT_NE(asked.warnings[0].find("taken as normalised, as --aspect asks"), std::string::npos)
      << asked.warnings[0];
  fs::remove_all(base);
}

TEST(Importer, TheSignerIsFollowedWhenPeopleChangeOrder) {
  auto person = [](bool signer) {
    std::string pose;
    const std::string frame_text = frame(0, signer);
    // frame() gives one person's JSON; take its array and shift the presenter.
    const auto a = frame_text.find("keypoints_2d\":[") + 15, b = frame_text.find(']', a);
    std::stringstream in(frame_text.substr(a, b - a));
    std::string v;
    for (int i = 0; std::getline(in, v, ','); ++i) {
      double x = std::stod(v);
      if (!signer && i % 3 == 0 && x > 0) x += 300;
      if (!signer && i % 3 == 2 && x > 0) x = 0.6;
      pose += (i ? "," : "") + std::to_string(x);
    }
    return "{\"pose_keypoints_2d\":[" + pose + "]}";
  };
  const fs::path dir = fs::temp_directory_path() / "signts_openpose_two_people";
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (int k = 0; k < 6; ++k)
    write(dir / ("take_00000000000" + std::to_string(k) + "_keypoints.json"),
          "{\"people\":[" +
              (k < 3 ? person(false) + "," + person(true) : person(true) + "," + person(false)) + "]}");
  ImportOptions o;
  o.source_fps = 25;
  auto clip = import_file(dir.string(), o);
  ASSERT_TRUE(clip.ok()) << clip.error().message();
  for (std::size_t f = 0; f < 6; ++f) EXPECT_TRUE(right_forearm_raised(*clip, f)) << "frame " << f;
  fs::remove_all(dir);
  // MMPose predictions: the same two people, the order swapped after frame 1.
  const fs::path path = fs::temp_directory_path() / "signts_mmpose_two_people.json";
  auto instance = [](bool signer) {
    std::string kp, sc;
    for (const auto& p : coco17(signer)) {
      kp += (kp.empty() ? "[" : ",[") + std::to_string(p[0] + (signer ? 0 : 300)) + "," +
            std::to_string(p[1]) + "]";
      sc += (sc.empty() ? "" : ",") + std::string(signer ? "0.9" : "0.6");
    }
    return "{\"keypoints\":[" + kp + "],\"keypoint_scores\":[" + sc + "]}";
  };
  std::string text = "[";
  for (int f = 0; f < 4; ++f)
    text += (f ? "," : "") + std::string("{\"instances\":[") +
            (f < 2 ? instance(false) + "," + instance(true) : instance(true) + "," + instance(false)) + "]}";
  write(path, text + "]");
  auto mm = import_file(path.string());
  ASSERT_TRUE(mm.ok()) << mm.error().message();
  for (std::size_t f = 0; f < 4; ++f) EXPECT_TRUE(right_forearm_raised(*mm, f)) << "mmpose frame " << f;
  fs::remove(path);
}

// docs/format/import.md §6: OpenPose frame files go by the number in their
// names (without leading zeros too: take_10 after take_9), a missing file is a
// missing frame, and a first frame with nobody does not fix the layout (here
// the COCO model's 18 body points follow it).
TEST(Importer, OpenPoseFramesGoByTheNumberInTheirNames) {
  const fs::path dir = fs::temp_directory_path() / "signts_openpose_numbered";
  fs::remove_all(dir);
  fs::create_directories(dir);
  write(dir / "take_1_keypoints.json", "{\"people\":[]}");
  for (const int k : {2, 3, 4, 6, 7, 8, 9, 10, 11})
    write(dir / ("take_" + std::to_string(k) + "_keypoints.json"), openpose_coco18(k >= 10));
  ImportOptions o;
  o.source_fps = 25;
  auto clip = import_file(dir.string(), o);
  ASSERT_TRUE(clip.ok()) << clip.error().message();
  ASSERT_EQ(clip->frames.size(), 11u);                            // take_1 .. take_11
  EXPECT_FALSE(clip->frames[0].group_valid(codec::Group::Body));  // nobody
  EXPECT_FALSE(clip->frames[4].group_valid(codec::Group::Body));  // take_5 is missing
  for (const std::size_t f : {1u, 2u, 3u, 5u, 6u, 7u, 8u}) {
    EXPECT_TRUE(clip->frames[f].group_valid(codec::Group::Body)) << f;
    EXPECT_FALSE(right_forearm_raised(*clip, f)) << f;
  }
  EXPECT_TRUE(right_forearm_raised(*clip, 9));
  EXPECT_TRUE(right_forearm_raised(*clip, 10));
  fs::remove_all(dir);
}

TEST(Importer, DescribesRealFiles) {
  const fs::path p = fs::path(signts::test::shared_dir()) / "data/motion/manipnet/cup1_leftHand.bvh";
  if (!fs::exists(p)) GTEST_SKIP() << "no shared data";
  auto info = probe_motion_file(p.string());
  ASSERT_TRUE(info.ok()) << info.error().message();
  EXPECT_EQ(info->frames, 4000u);
  EXPECT_EQ(info->joints, 17u);
  EXPECT_EQ(info->channels, 54u);
  EXPECT_EQ(info->rig, "manipnet-left");
  const fs::path pose =
      fs::path(signts::test::shared_dir()) / "data/motion/slp-pose/viewer_holistic_v02.pose";
  auto pi = probe_motion_file(pose.string());
  ASSERT_TRUE(pi.ok());
  EXPECT_EQ(pi->version, "0.2");
  EXPECT_EQ(pi->components.size(), 5u);
  EXPECT_EQ(pi->components[4], "POSE_WORLD_LANDMARKS 33xXYZC");
}

TEST(Importer, BundledSampleImports) {
  const fs::path p = fs::path(SIGNTS_SOURCE_DIR) / "samples/sgg_essen.pose";
  ImportOptions o;
  o.fps = 25;
  auto clip = import_file(p.string(), o);
  ASSERT_TRUE(clip.ok()) << clip.error().message();
  EXPECT_EQ(clip->frames.size(), 76u);  // 73 frames at 24 fps = 3.0 s -> t = 0 .. 3.0 s at 25 fps
  EXPECT_EQ(clip->meta_value("source"), "sgg_essen.pose (pose v0.1, mediapipe-reduced)");
}

TEST(Importer, UnknownFilesAndBadOptionsAreErrors) {
  const fs::path p = fs::temp_directory_path() / "signts_not_motion.txt";
  write(p, "hello");
  EXPECT_EQ(detect_format(p.string()), MotionFormat::Unknown);
  EXPECT_EQ(import_file(p.string()).error().code, core::ErrorCode::BadMagic);
  EXPECT_EQ(import_file((p.string() + ".missing")).error().code, core::ErrorCode::Io);
  fs::remove(p);
}

// Files of none of the formats get one message naming the file, whatever their
// extension says, and never a parse error from another format's reader.
TEST(Importer, FilesOfNoFormatAreNamedAsSuch) {
  std::string random(256, '\0');
  std::uint32_t x = 12345;
  for (char& c : random) {
    x = x * 1664525u + 1013904223u;
    c = static_cast<char>(x >> 24);
  }
  const std::string pose_version(reinterpret_cast<const char*>("\xCD\xCC\xCC\x3D"), 4);  // 0.1f
  struct Case {
    const char* name;
    std::string bytes;
  };
  const Case cases[] = {
      {"empty.baf", ""},
      {"empty.bvh", ""},
      {"random.baf", random},
      {"random.pose", random},
      {"random.json", random},
      {"notes.baf", "this is a text file, not a clip\n"},
      {"notes.bvh", "hierarchy is lower case here\nROOT x\n"},
      {"notes.json", "[section]\nkey = value\n"},
      {"notes.txt", "{ not json }\n"},
      {"magic.baf", "BA"},
      {"magic.bvh", "HIERAR"},
      {"magic.pose", pose_version.substr(0, 2)},
      {"header.pose", pose_version + std::string("\x01\x00", 2)},
      {"zeros.baf", std::string(64, '\0')},
  };
  const fs::path dir = fs::temp_directory_path() / "signts_no_format";
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const auto& c : cases) {
    const fs::path p = dir / c.name;
    write(p, c.bytes);
    EXPECT_EQ(detect_format(p.string()), MotionFormat::Unknown) << c.name;
    auto r = import_file(p.string());
    ASSERT_FALSE(r.ok()) << c.name;
    EXPECT_EQ(r.error().code, core::ErrorCode::BadMagic) << c.name << ": " << r.error().message();
    const std::string msg = r.error().message();
    EXPECT_NE(msg.find("not a BAF, .pose, BVH or JSON file"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.name), std::string::npos) << msg;
    auto info = probe_motion_file(p.string());
    ASSERT_FALSE(info.ok());
    EXPECT_EQ(info.error().code, core::ErrorCode::BadMagic) << c.name;
  }
  // Content decides over the name: a BVH named .baf is read as BVH.
  write(dir / "walk.baf",
        "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\nMOTION\nFrames: 1\nFrame Time: 0.04\n");
  EXPECT_EQ(detect_format((dir / "walk.baf").string()), MotionFormat::Bvh);
  // ... and the name only helps a .pose header whose version we don't know reach its reader.
  write(dir / "v3.pose", std::string("\x9A\x99\x99\x3E\0\0\0\0\0\0\x01\0\x01\0", 14));  // 0.3f
  auto v3 = import_file((dir / "v3.pose").string());
  ASSERT_FALSE(v3.ok());
  EXPECT_EQ(v3.error().code, core::ErrorCode::UnsupportedVersion) << v3.error().message();
  fs::remove_all(dir);
}

TEST(Importer, BafClipsPassThrough) {
  const fs::path p = fs::temp_directory_path() / "signts_pass.baf";
  codec::Clip clip;
  clip.rate = {50, 1};
  for (int k = 0; k < 10; ++k) clip.frames.push_back(codec::rest_frame(clip.skeleton));
  ASSERT_TRUE(codec::write_baf(p.string(), clip).ok());
  EXPECT_EQ(detect_format(p.string()), MotionFormat::Baf);
  ImportOptions o;
  o.fps = 25;
  auto back = import_file(p.string(), o);
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(back->rate, (codec::FrameRate{25, 1}));
  EXPECT_EQ(back->frames.size(), 5u);
  fs::remove(p);
}

}  // namespace
}  // namespace signts::import
