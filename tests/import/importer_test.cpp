// SPDX-License-Identifier: MIT
#include "signts/import/importer.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "test_data.hpp"

namespace signts::import {
namespace {

namespace fs = std::filesystem;

void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

// An OpenPose frame of a signer facing the camera, arms down, elbows slightly bent.
std::string frame(int k) {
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

}  // namespace
}  // namespace signts::import
