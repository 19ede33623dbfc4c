// SPDX-License-Identifier: MIT
// The avatar renderer: golden images, locality of changes (a moved finger
// changes pixels only around that finger), lights and camera, determinism.
#include "signts/render/renderer.hpp"

#include <gtest/gtest.h>

#include <glm/gtc/quaternion.hpp>

#include "render_test_util.hpp"
#include "signts/codec/bone_set.hpp"
#include "signts/codec/generator.hpp"
#include "signts/render/scene_file.hpp"
#include "signts/render/stream_renderer.hpp"

namespace signts::render {
namespace {

const codec::Clip& clip() {
  static const codec::Clip c = codec::generate_motion({2.0, {25, 1}, 1});
  return c;
}

Image draw(const codec::Frame& f, int w, int h, const Scene& scene = Scene::standard(), int ss = 2) {
  auto r = Renderer::create({w, h, ss});
  EXPECT_TRUE(r) << r.error().message();
  Image img;
  auto ok = r->render(clip().skeleton, f, scene, img);
  EXPECT_TRUE(ok) << ok.error().message();
  return img;
}

/// Rotates local bone `b` of `f` about its own X' axis by `angle` radians.
codec::Frame bend(codec::Frame f, std::size_t b, float angle) {
  codec::Bone& bone = f.bones[b];
  const glm::mat3 m = glm::mat3(bone.x_axis, bone.y_axis, bone.z_axis) *
                      glm::mat3_cast(glm::angleAxis(angle, glm::vec3(1, 0, 0)));
  bone.x_axis = m[0], bone.y_axis = m[1], bone.z_axis = m[2];
  return f;
}

glm::vec3 global_point(const codec::Frame& f, std::size_t b, bool tip) {
  codec::BoneSet set(clip().skeleton, f.bones);
  set.to_global();
  const codec::Bone& g = set.bone(b);
  return tip ? g.position + g.y_axis * g.length : g.position;
}

TEST(RendererGolden, RestPoseAt160x120) {
  test::expect_golden("rest_160x120.png", draw(codec::rest_frame(clip().skeleton), 160, 120));
}

TEST(RendererGolden, SigningFrameAt320x240) {
  test::expect_golden("signing_f30_320x240.png", draw(clip().frames[30], 320, 240));
}

TEST(RendererGolden, SpotAndPositionalLightsAt160x120) {
  Scene s = Scene::standard();
  ASSERT_TRUE(
      apply_scene_text("lights clear\nglobal_light 0.1 0.1 0.1\nbackground #202020\n"
                       "light spot type spot position 0 2400 1200 direction 0 -0.8 -1 cutoff 14 exponent 6 "
                       "diffuse 1 0.9 0.7\n"
                       "light lamp type positional position 600 1300 600 1 diffuse 0.3 0.4 0.8 "
                       "attenuation 0.5 0.0005 0\n",
                       s));
  test::expect_golden("lights_f30_160x120.png", draw(clip().frames[30], 160, 120, s));
}

TEST(Renderer, SameInputGivesIdenticalPixels) {
  EXPECT_EQ(draw(clip().frames[12], 160, 120), draw(clip().frames[12], 160, 120));
}

TEST(Renderer, BendingOneFingerChangesPixelsOnlyAroundThatFinger) {
  const int w = 320, h = 240;
  const codec::Frame& base = clip().frames[30];
  const std::size_t proximal = codec::finger_bone(codec::Group::RightHand, 1, 1);  // right index finger
  const std::size_t distal = codec::finger_bone(codec::Group::RightHand, 1, 3);
  const codec::Frame bent = bend(base, proximal, 0.9f);
  const auto box = test::diff_box(draw(base, w, h), draw(bent, w, h));
  ASSERT_GT(box.count, 15) << "the finger did not move on screen";
  // Everything that changed lies between the knuckle and both fingertips.
  const Camera cam = Scene::standard().camera;
  float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
  for (const auto& p : {global_point(base, proximal, false), global_point(base, distal, true),
                        global_point(bent, distal, true)}) {
    auto q = project_point(cam, w, h, p);
    ASSERT_TRUE(q);
    x0 = std::min(x0, q->x), y0 = std::min(y0, q->y), x1 = std::max(x1, q->x), y1 = std::max(y1, q->y);
  }
  const float margin = 10;  // finger radius (9 mm ~ 3 px) plus shading of the neighbours
  EXPECT_GE(box.x0, x0 - margin);
  EXPECT_LE(box.x1, x1 + margin);
  EXPECT_GE(box.y0, y0 - margin);
  EXPECT_LE(box.y1, y1 + margin);
}

TEST(Renderer, OpeningTheMouthChangesPixelsOnlyAroundTheMouth) {
  const int w = 320, h = 240;
  codec::Frame open = codec::rest_frame(clip().skeleton);
  const codec::Frame closed = open;
  for (const char* name : {"face_chin", "face_lip_lower_outer", "face_lip_lower_inner"})
    open.bones[static_cast<std::size_t>(clip().skeleton.find(name))].position.y -= 10;
  const auto box = test::diff_box(draw(closed, w, h), draw(open, w, h));
  ASSERT_GT(box.count, 10);
  codec::BoneSet set(clip().skeleton, closed.bones);
  set.to_global();
  const glm::vec3 mouth =
      set.bone(static_cast<std::size_t>(clip().skeleton.find("face_lip_lower_outer"))).position;
  auto q = project_point(Scene::standard().camera, w, h, mouth);
  ASSERT_TRUE(q);
  EXPECT_LT(std::abs((box.x0 + box.x1) / 2.0f - q->x), 10);
  EXPECT_LT(box.x1 - box.x0, 50);  // the jaw moves too; the shoulders are ~150 px wide here
  EXPECT_LT(box.y1 - box.y0, 30);
}

TEST(Renderer, BlinkingChangesTheEyes) {
  codec::Frame blink = codec::rest_frame(clip().skeleton);
  const codec::Frame open = blink;
  for (const char* name : {"face_lid_left_upper", "face_lid_right_upper"})
    blink.bones[static_cast<std::size_t>(clip().skeleton.find(name))].position.y -= 9;
  EXPECT_GT(test::diff_box(draw(open, 320, 240), draw(blink, 320, 240)).count, 6);
}

TEST(Renderer, EveryLightTypeContributes) {
  const codec::Frame& f = clip().frames[30];
  Scene dark = Scene::standard();
  ASSERT_TRUE(apply_scene_text("lights clear\nglobal_light 0 0 0\nbackground 0 0 0", dark));
  const Image black = draw(f, 80, 60, dark);
  for (const char* light :
       {"light a type directional direction 0 0 -1", "light a type positional position 0 1400 1500",
        "light a type spot position 0 1400 2000 direction 0 0 -1 cutoff 30",
        "light a type global ambient 0.5 0.5 0.5"}) {
    Scene s = dark;
    ASSERT_TRUE(apply_scene_text(light, s)) << light;
    EXPECT_GT(test::diff_box(black, draw(f, 80, 60, s)).count, 200) << light;
  }
}

TEST(Renderer, CameraOptionsMoveTheAvatar) {
  Scene near = Scene::standard();
  ASSERT_TRUE(apply_scene_text("camera fov 9", near));
  const auto d = test::diff_box(draw(clip().frames[0], 80, 60), draw(clip().frames[0], 80, 60, near));
  EXPECT_GT(d.count, 1000);
}

TEST(Renderer, RejectsBadOptionsAndScenes) {
  EXPECT_FALSE(Renderer::create({8, 480, 1}));
  EXPECT_FALSE(Renderer::create({640, 480, 5}));
  EXPECT_FALSE(Renderer::create({4096, 4096, 4}));
  auto r = Renderer::create({64, 48, 1});
  ASSERT_TRUE(r);
  Scene bad = Scene::standard();
  bad.camera.near_z = -1;
  Image img;
  EXPECT_FALSE(r->render(codec::BoneSet(), bad, img));
  codec::Frame short_frame = clip().frames[0];
  short_frame.bones.pop_back();
  EXPECT_FALSE(r->render(clip().skeleton, short_frame, Scene::standard(), img));
}

/// Collects frames instead of writing them.
class MemorySink final : public FrameSink {
 public:
  core::Result<void> write(const Image& image, double) override {
    images.push_back(image);
    return {};
  }
  core::Result<void> finish() override { return {}; }
  std::uint64_t frames_written() const override { return images.size(); }
  std::vector<Image> images;
};

TEST(StreamRenderer, HoldsTheLastValidValuesOfAMissingGroup) {
  MemorySink sink;
  StreamRenderOptions o;
  o.view = {80, 60, 1};
  auto r = StreamRenderer::create(o, sink);
  ASSERT_TRUE(r);
  codec::Frame lost = clip().frames[40];
  lost.valid &= static_cast<std::uint8_t>(~(1u << static_cast<unsigned>(codec::Group::RightHand)));
  codec::Frame expected = clip().frames[40];
  const auto hand = codec::group_range(codec::Group::RightHand);
  for (std::size_t i = hand.first; i < hand.first + hand.count; ++i)
    expected.bones[i] = clip().frames[30].bones[i];
  ASSERT_TRUE(r->push(clip().frames[30], 0.0));
  ASSERT_TRUE(r->push(lost, 0.04));
  ASSERT_TRUE(r->push(expected, 0.08));
  ASSERT_EQ(sink.images.size(), 3u);
  EXPECT_EQ(sink.images[1], sink.images[2]);
}

TEST(StreamRenderer, ComparePutsTwoLabelledViewsSideBySide) {
  MemorySink sink;
  StreamRenderOptions o;
  o.view = {160, 120, 2};
  auto r = StreamRenderer::create(o, sink);
  ASSERT_TRUE(r);
  ASSERT_TRUE(
      r->push_pair(clip().frames[30], bend(clip().frames[30], 10, 0.4f), 0.0));  // r_upper_arm differs
  ASSERT_EQ(sink.images.size(), 1u);
  EXPECT_EQ(sink.images[0].width, 320);
  test::expect_golden("compare_f30_320x120.png", sink.images[0]);
}

}  // namespace
}  // namespace signts::render
