// SPDX-License-Identifier: MIT
// .pose export (docs/format/import.md §4.1): the file is pose-format v0.2 in
// the MediaPipe Holistic layout, its points are the skeleton's joints as an
// orthographic camera sees them, an uncaptured group is confidence 0, and
// importing it back gives the motion again.
#include "signts/import/pose_export.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <glm/geometric.hpp>

#include "import_test_util.hpp"
#include "signts/codec/bone_set.hpp"
#include "signts/codec/generator.hpp"
#include "signts/core/file.hpp"
#include "signts/import/importer.hpp"
#include "signts/import/keypoints.hpp"

namespace signts::import {
namespace {

namespace fs = std::filesystem;

using test::generated;

glm::vec3 tip(const codec::BoneSet& g, std::size_t b) {
  return g.bone(b).position + g.bone(b).y_axis * g.bone(b).length;
}

TEST(PoseExport, IsHolisticV02WithTheJointsAsACameraSeesThem) {
  codec::Clip clip = generated(2);
  clip.frames[7].valid &= static_cast<std::uint8_t>(~(1u << static_cast<unsigned>(codec::Group::RightHand)));
  auto bytes = format_pose(clip);
  ASSERT_TRUE(bytes.ok()) << bytes.error().message();
  auto pose = parse_pose(*bytes);
  ASSERT_TRUE(pose.ok()) << pose.error().message();
  EXPECT_EQ(pose->format, "pose v0.2");
  EXPECT_EQ(pose->width, 1280u);
  EXPECT_EQ(pose->height, 720u);
  EXPECT_FLOAT_EQ(static_cast<float>(pose->fps), 25.0f);
  ASSERT_EQ(pose->frame_count(), clip.frames.size());
  const KeypointComponent* body = pose->find("POSE_LANDMARKS");
  const KeypointComponent* face = pose->find("FACE_LANDMARKS");
  const KeypointComponent* left = pose->find("LEFT_HAND_LANDMARKS");
  const KeypointComponent* right = pose->find("RIGHT_HAND_LANDMARKS");
  ASSERT_TRUE(body && face && left && right && pose->find("POSE_WORLD_LANDMARKS"));
  EXPECT_EQ(body->points.size(), 33u);
  EXPECT_EQ(body->points[15], "LEFT_WRIST");
  EXPECT_EQ(face->points.size(), 468u);
  EXPECT_EQ(left->points[8], "INDEX_FINGER_TIP");
  // Pixels: x = 640 + X / s, y = (top - Y) / s, one scale s for both axes.
  const auto& sk = clip.skeleton;
  const std::size_t l_index_tip = codec::finger_bone(codec::Group::LeftHand, 1, 3);
  const std::size_t r_index_tip = codec::finger_bone(codec::Group::RightHand, 1, 3);
  double scale = 0;
  for (std::size_t f = 0; f < clip.frames.size(); ++f) {
    codec::BoneSet g(sk, clip.frames[f].bones);
    g.to_global();
    const glm::vec3 a = tip(g, l_index_tip), w = g.bone(codec::wrist_bone(codec::Group::LeftHand)).position;
    const Keypoint &ka = pose->at(f, left->first + 8), &kw = pose->at(f, left->first + 0);
    ASSERT_GT(ka.confidence, 0) << f;
    const double s = glm::length(glm::dvec2(a.x - w.x, a.y - w.y)) / std::hypot(ka.x - kw.x, ka.y - kw.y);
    if (f == 0) scale = s;
    EXPECT_NEAR(s, scale, 1e-3 * scale) << f;
    EXPECT_NEAR((ka.x - kw.x) * scale, a.x - w.x, 0.01) << f;     // x: the avatar's left
    EXPECT_NEAR((ka.y - kw.y) * scale, -(a.y - w.y), 0.01) << f;  // y: down
    EXPECT_NEAR(ka.z * scale, -(a.z - w.z), 0.01) << f;           // z from the wrist, away from the camera
    // The face point of the forehead sits at FaceMesh index 10.
    EXPECT_GT(pose->at(f, face->first + 10).confidence, 0);
    EXPECT_EQ(pose->at(f, face->first + 11).confidence, 0);
    const bool right_seen = f != 7;
    EXPECT_EQ(pose->at(f, right->first + 8).confidence > 0, right_seen) << f;
    if (right_seen) {
      const glm::vec3 r = tip(g, r_index_tip);
      EXPECT_NEAR((pose->at(f, right->first + 8).x - ka.x) * scale, r.x - a.x, 0.01) << f;
    }
  }
  EXPECT_NEAR(scale, 1.5, 1e-3);  // the standard rest pose's framing: 1080 mm of upper body in 720 px
}

// A MediaPipe .pose without the face mesh (the holistic model run without it)
// was labelled openpose-137; its component names say MediaPipe.
TEST(PoseExport, AMediaPipeFileWithoutItsFaceIsStillNamedMediaPipe) {
  auto bytes = format_pose(generated(2));
  ASSERT_TRUE(bytes.ok()) << bytes.error().message();
  const std::string face = "FACE_LANDMARKS";
  auto at = std::search(bytes->begin(), bytes->end(), face.begin(), face.end());
  ASSERT_NE(at, bytes->end());
  std::copy_n("FACE_UNUSED___", face.size(), at);  // no face component of a name we read
  const fs::path path = fs::temp_directory_path() / "signts_pose_no_face.pose";
  ASSERT_TRUE(core::write_file_atomic(path.string(), *bytes).ok());
  auto clip = import_file(path.string());
  ASSERT_TRUE(clip.ok()) << clip.error().message();
  EXPECT_EQ(clip->meta_value("source"), "signts_pose_no_face.pose (pose v0.2, mediapipe-holistic)");
  EXPECT_FALSE(clip->frames[1].group_valid(codec::Group::Face));
  EXPECT_TRUE(clip->frames[1].group_valid(codec::Group::RightHand));
  fs::remove(path);
}

TEST(PoseExport, ImportingItBackGivesTheMotionAgain) {
  const codec::Clip clip = generated(4);
  const fs::path dir = fs::temp_directory_path() / "signts_pose_export";
  fs::create_directories(dir);
  const std::string path = (dir / "clip.pose").string();
  ASSERT_TRUE(export_pose(clip, path).ok());
  auto back = import_file(path);
  ASSERT_TRUE(back.ok()) << back.error().message();
  ASSERT_EQ(back->frames.size(), clip.frames.size());
  EXPECT_NE(back->meta_value("source").find("mediapipe-holistic"), std::string::npos);
  const std::size_t head = static_cast<std::size_t>(clip.skeleton.find("head"));
  double hand = 0, body = 0, face = 0, head_deg = 0;
  for (std::size_t f = 0; f < clip.frames.size(); ++f) {
    codec::BoneSet a(clip.skeleton, clip.frames[f].bones), b(back->skeleton, back->frames[f].bones);
    a.to_global();
    b.to_global();
    auto in_head = [&](const codec::BoneSet& g, std::size_t k) {
      const codec::Bone& h = g.bone(head);
      const glm::vec3 d = tip(g, k) - h.position;
      return glm::vec3(glm::dot(d, h.x_axis), glm::dot(d, h.y_axis), glm::dot(d, h.z_axis));
    };
    for (std::size_t k = 0; k < codec::kBoneCount; ++k) {
      const auto g = clip.skeleton.bones[k].group;
      if (g == codec::Group::Face)
        face = std::max(face, double(glm::length(in_head(a, k) - in_head(b, k))));
      else if (g != codec::Group::Body)
        hand = std::max(hand, double(glm::length(tip(a, k) - tip(b, k))));
      else if (k != head)
        body = std::max(body, double(glm::length(tip(a, k) - tip(b, k))));
    }
    const double c = std::clamp(double(glm::dot(a.bone(head).y_axis, b.bone(head).y_axis)), -1.0, 1.0);
    head_deg = std::max(head_deg, std::acos(c) * 180 / 3.14159265358979);
  }
  // Measured: hands 1.8 mm, the body but the head 6 mm (at the bone tips; no
  // keypoint shows the neck, which the fit turns half way from the chest to the
  // head). The head comes back tilted 4.5 degrees, and the face in its frame 8
  // mm off (turned about its centre): the importer takes chin -> forehead as the
  // head's axis, as on a real face (MediaPipe's canonical model: 0.7 degrees
  // apart), and our avatar's forehead sits 10 mm before its chin (import.md §8).
  EXPECT_LT(hand, 3.0);
  EXPECT_LT(body, 8.0);
  EXPECT_LT(face, 10.0);
  EXPECT_LT(head_deg, 5.0);
  fs::remove_all(dir);
}

// Without a face (a tracker that gives only the body), the head is fitted from
// the eyes over the shoulders, turned against the rest avatar's: it comes back
// within 3 degrees (measured 2.4: the neck, which no point shows, bends the
// eyes against the shoulders too; before, 20.3 degrees: the eyes sit before
// the shoulders).
TEST(PoseExport, AHeadWithoutAFaceComesBackFromTheEyesAndShoulders) {
  codec::Clip clip = generated(2);
  for (auto& f : clip.frames)
    f.valid &= static_cast<std::uint8_t>(~(1u << static_cast<unsigned>(codec::Group::Face)));
  auto bytes = format_pose(clip);
  ASSERT_TRUE(bytes.ok());
  const fs::path dir = fs::temp_directory_path() / "signts_pose_export_noface";
  fs::create_directories(dir);
  const std::string path = (dir / "noface.pose").string();
  ASSERT_TRUE(core::write_file_atomic(path, *bytes).ok());
  auto back = import_file(path);
  ASSERT_TRUE(back.ok()) << back.error().message();
  const std::size_t head = static_cast<std::size_t>(clip.skeleton.find("head"));
  double worst = 0;
  for (std::size_t f = 0; f < clip.frames.size(); ++f) {
    codec::BoneSet a(clip.skeleton, clip.frames[f].bones), b(back->skeleton, back->frames[f].bones);
    a.to_global();
    b.to_global();
    const double c = std::clamp(double(glm::dot(a.bone(head).y_axis, b.bone(head).y_axis)), -1.0, 1.0);
    worst = std::max(worst, std::acos(c) * 180 / 3.14159265358979);
  }
  EXPECT_LT(worst, 3.0);
  fs::remove_all(dir);
}

// Real signing (the bundled MediaPipe clip) imported, exported and imported
// again. The chest takes the measured shoulders' direction and the spine bends
// by a third and two thirds of it, so the avatar's lean comes back at about 0.6
// of itself (import.md §8) and with it where the arms hang; what the keypoints
// fix on their own comes back: each hand's shape in its wrist's frame and the
// face in the head's, within 2 mm wherever they were captured (measured 1.0
// and 0.4 mm).
TEST(PoseExport, RealSigningComesBackThroughPose) {
  auto clip = import_file(std::string(SIGNTS_SOURCE_DIR) + "/samples/sgg_essen.pose");
  ASSERT_TRUE(clip.ok()) << clip.error().message();
  const fs::path dir = fs::temp_directory_path() / "signts_pose_export_real";
  fs::create_directories(dir);
  const std::string path = (dir / "essen.pose").string();
  ASSERT_TRUE(export_pose(*clip, path).ok());
  auto back = import_file(path);
  ASSERT_TRUE(back.ok()) << back.error().message();
  ASSERT_EQ(back->frames.size(), clip->frames.size());
  const auto& sk = clip->skeleton;
  const std::size_t head = static_cast<std::size_t>(sk.find("head"));
  auto in_frame_of = [](const codec::BoneSet& g, std::size_t frame_bone, std::size_t k) {
    const codec::Bone& c = g.bone(frame_bone);
    const glm::vec3 d = g.bone(k).position + g.bone(k).y_axis * g.bone(k).length - c.position;
    return glm::vec3(glm::dot(d, c.x_axis), glm::dot(d, c.y_axis), glm::dot(d, c.z_axis));
  };
  double hands = 0, face = 0;
  std::size_t compared = 0;
  for (std::size_t f = 0; f < clip->frames.size(); ++f) {
    const codec::Frame& a = clip->frames[f];
    codec::BoneSet ga(sk, a.bones), gb(back->skeleton, back->frames[f].bones);
    ga.to_global();
    gb.to_global();
    for (std::size_t k = 0; k < codec::kBoneCount; ++k) {
      const codec::Group g = sk.bones[k].group;
      if (g == codec::Group::Body || !a.group_valid(g) || !back->frames[f].group_valid(g)) continue;
      const std::size_t frame_bone = g == codec::Group::Face ? head : codec::wrist_bone(g);
      const double d = glm::length(in_frame_of(ga, frame_bone, k) - in_frame_of(gb, frame_bone, k));
      (g == codec::Group::Face ? face : hands) = std::max(g == codec::Group::Face ? face : hands, d);
      ++compared;
    }
  }
  EXPECT_GT(compared, 2000u);
  EXPECT_LT(hands, 2.0);
  EXPECT_LT(face, 2.0);
  fs::remove_all(dir);
}

// The stream writer (demux, receive) writes the bytes format_pose() gives,
// frame by frame; without finish() nothing appears under the name.
TEST(PoseExport, TheStreamWriterGivesTheSameFile) {
  const codec::Clip clip = generated(2);
  const fs::path dir = fs::temp_directory_path() / "signts_pose_stream";
  fs::create_directories(dir);
  const std::string path = (dir / "stream.pose").string();
  {
    const codec::Skeleton copy = clip.skeleton;  // the writer keeps its own
    auto w = PoseStreamWriter::create(path, copy, clip.rate);
    ASSERT_TRUE(w.ok()) << w.error().message();
    for (const auto& f : clip.frames) ASSERT_TRUE(w->add(f).ok());
    EXPECT_EQ(w->frames(), clip.frames.size());
    EXPECT_FALSE(fs::exists(path));
    ASSERT_TRUE(w->finish().ok());
  }
  EXPECT_EQ(core::read_file(path).value(), format_pose(clip).value());
  {
    auto w = PoseStreamWriter::create((dir / "unfinished.pose").string(), clip.skeleton, clip.rate);
    ASSERT_TRUE(w.ok());
    ASSERT_TRUE(w->add(clip.frames[0]).ok());
  }
  EXPECT_FALSE(fs::exists(dir / "unfinished.pose"));
  EXPECT_EQ(PoseStreamWriter::create("-", clip.skeleton, clip.rate).error().code,
            core::ErrorCode::InvalidArgument);
  fs::remove_all(dir);
}

TEST(PoseExport, RefusesWhatItCannotWrite) {
  codec::Clip clip = generated(1);
  clip.rate = {0, 1};
  EXPECT_EQ(format_pose(clip).error().code, core::ErrorCode::InvalidArgument);
  clip = generated(1);
  clip.frames[3].bones.pop_back();
  EXPECT_EQ(format_pose(clip).error().code, core::ErrorCode::InvalidArgument);
}

}  // namespace
}  // namespace signts::import
