// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include "signts/import/importer.hpp"
#include "signts/import/keypoints.hpp"

namespace signts::import {
namespace {

using core::ErrorCode;

std::string openpose_frame(float x) {
  std::string pose = "[";
  for (int i = 0; i < 25; ++i) pose += (i ? "," : "") + std::to_string(x + i) + ",2,0.9";
  return "{\"version\":1.3,\"people\":[{\"person_id\":[-1],\n\"pose_keypoints_2d\":" + pose +
         "],\"face_keypoints_2d\":[],\"hand_left_keypoints_2d\":[],\"hand_right_keypoints_2d\":[]}]}";
}

TEST(OpenPoseJson, ReadsFramesIntoBody25Components) {
  KeypointData d;
  ASSERT_TRUE(parse_openpose_frame(openpose_frame(1), d).ok());
  ASSERT_TRUE(parse_openpose_frame("{\"version\":1.3,\"people\":[]}", d).ok());  // nobody: all missing
  ASSERT_TRUE(parse_openpose_frame(openpose_frame(5), d).ok());
  EXPECT_EQ(d.frame_count(), 3u);
  EXPECT_EQ(d.components[0].points[2], "RShoulder");
  EXPECT_FLOAT_EQ(d.at(2, 3).x, 8.0f);
  EXPECT_FLOAT_EQ(d.at(2, 3).confidence, 0.9f);
  EXPECT_FLOAT_EQ(d.at(1, 3).confidence, 0.0f);
  EXPECT_FLOAT_EQ(d.at(0, 30).confidence, 0.0f);  // face absent
}

// 3-D keypoints (OpenPose --3d) where the 2-D array is empty are not read:
// counted, so that the importer says so (the body went missing silently).
TEST(OpenPoseJson, CountsFramesWithOnly3dKeypoints) {
  KeypointData d;
  std::string k3;
  for (int i = 0; i < 25; ++i) k3 += std::string(i ? "," : "") + "1,2,3,0.9";
  ASSERT_TRUE(parse_openpose_frame(
      "{\"people\":[{\"pose_keypoints_2d\":[],\"pose_keypoints_3d\":[" + k3 + "]}]}", d));
  ASSERT_TRUE(parse_openpose_frame("{\"people\":[{\"pose_keypoints_3d\":[" + k3 + "]}]}", d));
  ASSERT_TRUE(parse_openpose_frame("{\"people\":[{\"pose_keypoints_2d\":[],\"pose_keypoints_3d\":[]}]}", d));
  EXPECT_EQ(d.frame_count(), 3u);
  EXPECT_EQ(d.frames_3d_only, 2u);
}

TEST(OpenPoseJson, MalformedFramesGiveLineColumnOrPath) {
  struct Case {
    const char* name;
    std::string text;
    ErrorCode code;
    std::uint32_t line;
  };
  const Case cases[] = {
      {"syntax", "{\"people\":[\n{,}]}", ErrorCode::Syntax, 2},
      {"truncated", openpose_frame(1).substr(0, 60), ErrorCode::Truncated, 2},
      {"not an object", "[1,2]", ErrorCode::BadValue, 0},
      {"no people", "{\"version\":1.3}", ErrorCode::BadValue, 0},
      {"non-numeric", "{\"people\":[{\"pose_keypoints_2d\":[1,\"x\",3]}]}", ErrorCode::BadValue, 0},
      {"not triples", "{\"people\":[{\"pose_keypoints_2d\":[1,2]}]}", ErrorCode::BadValue, 0},
  };
  for (const auto& c : cases) {
    KeypointData d;
    auto r = parse_openpose_frame(c.text, d);
    ASSERT_FALSE(r.ok()) << c.name;
    EXPECT_EQ(r.error().code, c.code) << c.name << ": " << r.error().message();
    EXPECT_EQ(r.error().where.line, c.line) << c.name << ": " << r.error().message();
  }
  KeypointData d;
  ASSERT_TRUE(parse_openpose_frame(openpose_frame(1), d).ok());
  auto r = parse_openpose_frame("{\"people\":[{\"pose_keypoints_2d\":[1,2,3]}]}", d);  // 1 point after 25
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().detail.find("/people/0/pose_keypoints_2d"), std::string::npos) << r.error().detail;
}

TEST(OpenPoseJson, EveryTruncationFailsCleanly) {
  const std::string full = openpose_frame(1);
  for (std::size_t n = 0; n + 1 < full.size(); ++n) {
    KeypointData d;
    EXPECT_FALSE(parse_openpose_frame(full.substr(0, n), d).ok()) << n;
  }
}

std::string mmpose_list(int frames) {
  std::string s = "[";
  for (int f = 0; f < frames; ++f) {
    std::string kp, sc;
    for (int i = 0; i < 133; ++i) {
      kp += (i ? "," : "") + std::string("[") + std::to_string(i) + "," + std::to_string(f) + "]";
      sc += (i ? "," : "") + std::string(i == 7 ? "0" : "0.8");
    }
    s += (f ? "," : "") + std::string("{\"frame_id\":") + std::to_string(f) +
         ",\"instances\":[{\"keypoints\":[" + kp + "],\"keypoint_scores\":[" + sc + "]}]}";
  }
  return s + "]";
}

// Python's json.dump writes NaN, Infinity and -Infinity for floats that are not
// finite (an MMPose score or coordinate of a lost point): not JSON, read as
// missing points and counted (the importer warns); in strings they stay text;
// a later syntax error keeps the file's column.
TEST(MmposeJson, NanAndInfinityTokensAreMissingPoints) {
  std::string text = mmpose_list(2);
  const auto replace_nth_number = [&](std::size_t from, const std::string& token) {
    const std::size_t at = text.find("[10,", from);  // keypoint 10 of a frame
    text.replace(at + 1, 2, token);
    return at;
  };
  const std::size_t f0 = replace_nth_number(0, "NaN");  // x of point 10, frame 0
  replace_nth_number(f0 + 10, "-Infinity");             // x of point 10, frame 1
  const std::size_t scores = text.find("keypoint_scores");
  text.replace(text.find("0.8", scores), 3, "Infinity");  // the score of point 0, frame 0
  auto r = parse_mmpose_json(text);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r->non_finite_numbers, 3u);
  EXPECT_FLOAT_EQ(r->at(0, 10).confidence, 0.0f);
  EXPECT_FLOAT_EQ(r->at(1, 10).confidence, 0.0f);
  EXPECT_FLOAT_EQ(r->at(0, 0).confidence, 0.0f);
  EXPECT_FLOAT_EQ(r->at(0, 11).confidence, 0.8f);
  EXPECT_EQ(parse_mmpose_json(mmpose_list(2))->non_finite_numbers, 0u);

  auto in_string = parse_mmpose_json("[{\"frame_id\":0,\"note\":\"NaN Infinity\",\"instances\":[]}]");
  ASSERT_TRUE(in_string.ok()) << in_string.error().message();
  EXPECT_EQ(in_string->non_finite_numbers, 0u);
  // NaN is 3 bytes, read as 5: the error after it still names the file's column.
  const std::string bad = "[{\"instances\":[{\"keypoints\":[[NaN,NaN]],\"keypoint_scores\":[0.5 0.7]}]}]";
  const std::string same = "[{\"instances\":[{\"keypoints\":[[1.0,1.0]],\"keypoint_scores\":[0.5 0.7]}]}]";
  auto e1 = parse_mmpose_json(bad), e2 = parse_mmpose_json(same);
  ASSERT_FALSE(e1.ok());
  ASSERT_FALSE(e2.ok());
  EXPECT_EQ(e1.error().where.column, e2.error().where.column) << e1.error().message();
  EXPECT_EQ(e1.error().code, ErrorCode::Syntax);
  // Words that only start like one are not numbers.
  EXPECT_FALSE(
      parse_mmpose_json("[{\"instances\":[{\"keypoints\":[[NaNa,1]],\"keypoint_scores\":[1]}]}]").ok());
}

TEST(OpenPoseJson, NanTokensMakeTheirPointMissing) {
  std::string frame = openpose_frame(1);
  const std::size_t at = frame.find("3.000000,2,0.9");  // x of point 2
  frame.replace(at, 8, "NaN");
  KeypointData d;
  ASSERT_TRUE(parse_openpose_frame(frame, d).ok());
  EXPECT_EQ(d.non_finite_numbers, 1u);
  EXPECT_FLOAT_EQ(d.at(0, 2).confidence, 0.0f);  // its confidence 0.9 is dropped with it
  EXPECT_FLOAT_EQ(d.at(0, 3).confidence, 0.9f);
}

TEST(MmposeJson, ReadsWholeBodyInstances) {
  auto r = parse_mmpose_json(mmpose_list(2));
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r->frame_count(), 2u);
  ASSERT_EQ(r->components.size(), 4u);
  EXPECT_EQ(r->components[0].points[5], "left_shoulder");
  EXPECT_FLOAT_EQ(r->at(1, 100).x, 100.0f);
  EXPECT_FLOAT_EQ(r->at(1, 100).y, 1.0f);
  EXPECT_FLOAT_EQ(r->at(0, 7).confidence, 0.0f);
}

// MMPose 1.x demos (--save-predictions) wrap the list: {"meta_info": ...,
// "instance_info": [...]} (a video), or the instances themselves (an image).
// It was refused as "not an OpenPose frame (no \"people\" array)".
TEST(MmposeJson, ReadsTheMmpose1xWrapperForAVideoAndAnImage) {
  const std::string list = mmpose_list(2);
  const std::string video =
      "{\"meta_info\": {\"dataset_name\": \"coco_wholebody\"},\n \"instance_info\": " + list + "}";
  auto bare = parse_mmpose_json(list);
  auto wrapped = parse_mmpose_json(video);
  ASSERT_TRUE(bare.ok() && wrapped.ok()) << (wrapped.ok() ? "" : wrapped.error().message());
  ASSERT_EQ(wrapped->frame_count(), 2u);
  for (std::size_t f = 0; f < 2; ++f)
    for (std::size_t k = 0; k < 133; ++k) {
      EXPECT_EQ(wrapped->at(f, k).x, bare->at(f, k).x);
      EXPECT_EQ(wrapped->at(f, k).confidence, bare->at(f, k).confidence);
    }
  const auto head = [](const std::string& t) {
    return std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(t.data()),
                                         std::min<std::size_t>(t.size(), 64));
  };
  EXPECT_EQ(detect_format_bytes(head(video), ".json"), MotionFormat::MmposeJson);
  EXPECT_EQ(detect_format_bytes(head("{\"people\": []}"), ".json"), MotionFormat::OpenPoseJson);
  const std::size_t from = list.find("\"instances\":") + 12, to = list.find("]}]}", from) + 3;
  const std::string image = "{\"meta_info\": {}, \"instance_info\": " + list.substr(from, to - from) + "}";
  auto one = parse_mmpose_json(image);
  ASSERT_TRUE(one.ok()) << one.error().message() << "\n" << image.substr(0, 200);
  EXPECT_EQ(one->frame_count(), 1u);
  EXPECT_EQ(one->at(0, 100).x, bare->at(0, 100).x);
}

TEST(MmposeJson, RejectsWrongShapes) {
  EXPECT_EQ(parse_mmpose_json("{}").error().code, ErrorCode::BadValue);
  EXPECT_EQ(
      parse_mmpose_json("[{\"instances\":[{\"keypoints\":[[1,2]],\"keypoint_scores\":[1]}]}]").error().code,
      ErrorCode::BadValue);
  EXPECT_EQ(parse_mmpose_json("[{\"frame_id\":0,").error().code, ErrorCode::Truncated);
}

}  // namespace
}  // namespace signts::import
