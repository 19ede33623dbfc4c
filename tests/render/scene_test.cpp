// SPDX-License-Identifier: MIT
#include "signts/render/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "signts/render/scene_file.hpp"

namespace signts::render {
namespace {

using core::ErrorCode;

TEST(SceneFile, EditsCameraLightsAndColours) {
  Scene s = Scene::standard();
  const char* text =
      "# studio scene\n"
      "background #336699\n"
      "global_light 0.1 0.2 0.3\n"
      "camera location 0,1500,3000 direction 0 0 -1 fov 25  # wider\n"
      "camera nearZ 50 farZ 8000\n"
      "light key delete\n"
      "light spot1 type spot position 0 2000 1000 direction 0 -1 -0.5 cutOff 30 exponent 8\n"
      "light spot1 diffuse 1 0.9 0.8 attenuation 1 0.001 0\n"
      "light sky lightType 3 ambient 0.05 0.05 0.05\n";
  ASSERT_TRUE(apply_scene_text(text, s));
  EXPECT_EQ(s.background, (Colour{0x33 / 255.0f, 0x66 / 255.0f, 0x99 / 255.0f, 1}));
  EXPECT_EQ(s.global_light, (Colour{0.1f, 0.2f, 0.3f, 1}));
  EXPECT_EQ(s.camera.location, glm::vec3(0, 1500, 3000));
  EXPECT_EQ(s.camera.fov_deg, 25);
  EXPECT_EQ(s.camera.near_z, 50);
  EXPECT_EQ(s.camera.far_z, 8000);
  EXPECT_EQ(s.find_light("key"), nullptr);
  const Light* spot = s.find_light("spot1");
  ASSERT_NE(spot, nullptr);
  EXPECT_EQ(spot->type, LightType::Spot);
  EXPECT_EQ(spot->position, glm::vec4(0, 2000, 1000, 1));
  EXPECT_EQ(spot->cutoff_deg, 30);
  EXPECT_EQ(spot->exponent, 8);
  EXPECT_EQ(spot->diffuse, (Colour{1, 0.9f, 0.8f, 1}));
  EXPECT_FLOAT_EQ(spot->linear_attenuation, 0.001f);
  ASSERT_NE(s.find_light("sky"), nullptr);
  EXPECT_EQ(s.find_light("sky")->type, LightType::Global);
}

TEST(SceneFile, LightTypeValuesAreTheSeedDocumentsEnumeration) {
  EXPECT_EQ(static_cast<int>(LightType::Directional), 0);
  EXPECT_EQ(static_cast<int>(LightType::Positional), 1);
  EXPECT_EQ(static_cast<int>(LightType::Spot), 2);
  EXPECT_EQ(static_cast<int>(LightType::Global), 3);
  Scene s = Scene::standard();
  ASSERT_TRUE(apply_scene_statement("light a type TVR_POSITIONAL position 0 0 1000", s));
  EXPECT_EQ(s.find_light("a")->type, LightType::Positional);
}

// Values are checked on the whole scene at the end: a line that is wrong only
// until a later one is not an error.
TEST(SceneFile, AValueWrongOnlyUntilALaterLineIsNotAnError) {
  Scene s = Scene::standard();
  ASSERT_TRUE(apply_scene_text("camera near 20000\ncamera far 30000\n", s));
  EXPECT_EQ(s.camera.near_z, 20000.0f);
}

TEST(SceneFile, TargetPointsTheCameraFromItsLocation) {
  Scene s = Scene::standard();
  ASSERT_TRUE(apply_scene_text("camera location 100 1500 2000 target 100 1500 0", s));
  EXPECT_EQ(s.camera.direction, glm::vec3(0, 0, -2000));
}

TEST(SceneFile, ErrorsNameLineAndColumnAndLeaveTheSceneUnchanged) {
  struct Case {
    const char* text;
    ErrorCode code;
    std::uint32_t line, column;
  };
  const Case cases[] = {
      {"camera fov 20\ncamera zoom 2\n", ErrorCode::Syntax, 2, 8},
      {"light key diffuse 1 1\n", ErrorCode::Syntax, 1, 21},
      {"light key type laser\n", ErrorCode::Syntax, 1, 11},
      {"\n\nbackground #12345\n", ErrorCode::Syntax, 3, 12},
      {"sky blue\n", ErrorCode::Syntax, 1, 1},
      {"light nothere delete\n", ErrorCode::Syntax, 1, 15},
      {"camera fov 20 extra\n", ErrorCode::Syntax, 1, 15},
      {"lights off\n", ErrorCode::Syntax, 1, 8},
      // A value out of range: the line after which the scene stayed wrong.
      {"camera fov 500\n", ErrorCode::InvalidArgument, 1, 1},
      {"camera fov 20\n  camera up 0 0 -1\n", ErrorCode::InvalidArgument, 2, 3},
      {"background 0 0 0\nlight key cutoff 120\n", ErrorCode::InvalidArgument, 2, 1},
      {"background 2 0 0\ncamera fov 20\n", ErrorCode::InvalidArgument, 1, 1},
      {"camera fov 500\ncamera fov 20\ncamera fov 200\n", ErrorCode::InvalidArgument, 3, 1},
  };
  for (const auto& c : cases) {
    Scene s = Scene::standard();
    auto r = apply_scene_text(c.text, s);
    ASSERT_FALSE(r) << c.text;
    EXPECT_EQ(r.error().code, c.code) << c.text << ": " << r.error().message();
    EXPECT_EQ(r.error().where.line, c.line) << c.text << ": " << r.error().message();
    if (c.column != 0) {
      EXPECT_EQ(r.error().where.column, c.column) << c.text << ": " << r.error().message();
    }
    EXPECT_EQ(s.camera, Scene::standard().camera) << c.text;
  }
}

TEST(SceneFile, MoreThanEightGlLightsIsRejected) {
  Scene s = Scene::standard();
  std::string text = "lights clear\n";
  for (int i = 0; i < 9; ++i) text += "light l" + std::to_string(i) + " type directional\n";
  auto r = apply_scene_text(text, s);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::InvalidArgument);
  text += "light l8 type global\n";  // global lights use no GL light
  EXPECT_TRUE(apply_scene_text(text, s));
}

TEST(SceneFile, FormatThenParseGivesTheSameScene) {
  Scene s = Scene::standard();
  ASSERT_TRUE(
      apply_scene_text("light spot type spot position 1 2 3 1 direction 0 -1 0 cutoff 20 exponent 4\n"
                       "background 0.25 0.5 0.75\ncamera fov 22.5 aspect 1.5\n"
                       "camera location 1234.567 0.3333333 -3e-06",  // more than %g's 6 digits
                       s));
  Scene back;
  back.lights.push_back(Light{});
  ASSERT_TRUE(apply_scene_text(format_scene(s), back));
  EXPECT_EQ(back.camera, s.camera);
  EXPECT_EQ(back.background, s.background);
  EXPECT_EQ(back.global_light, s.global_light);
  ASSERT_EQ(back.lights.size(), s.lights.size());
  for (std::size_t i = 0; i < s.lights.size(); ++i) {
    EXPECT_EQ(back.lights[i].name, s.lights[i].name);
    EXPECT_EQ(back.lights[i].type, s.lights[i].type);
    EXPECT_NEAR(back.lights[i].direction.y, s.lights[i].direction.y, 1e-5);
    EXPECT_EQ(back.lights[i].cutoff_deg, s.lights[i].cutoff_deg);
  }
}

TEST(Colour, ParsesHexAndFloatTriples) {
  auto a = parse_colour("#ff8000");
  ASSERT_TRUE(a);
  EXPECT_EQ(*a, (Colour{1, 128 / 255.0f, 0, 1}));
  auto b = parse_colour("0.5,0.25,1");
  ASSERT_TRUE(b);
  EXPECT_EQ(*b, (Colour{0.5f, 0.25f, 1, 1}));
  for (const char* bad : {"", "#ff80", "#gg0000", "1,2", "0.5,0.5,1.5", "red", "1,1,1,1,1"})
    EXPECT_FALSE(parse_colour(bad)) << bad;
}

TEST(Camera, ProjectsTheLookAtPointToTheImageCentre) {
  Camera c;
  const glm::vec3 centre = c.location + 1000.0f * c.direction;
  auto p = project_point(c, 640, 480, centre);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x, 320, 1e-3);
  EXPECT_NEAR(p->y, 240, 1e-3);
  auto up = project_point(c, 640, 480, centre + glm::vec3(0, 100, 0));
  auto left = project_point(c, 640, 480, centre + glm::vec3(-100, 0, 0));
  EXPECT_LT(up->y, 240);    // +Y is up on screen
  EXPECT_LT(left->x, 320);  // -X (the avatar's right) is on the viewer's left
  EXPECT_FALSE(project_point(c, 640, 480, c.location - c.direction * 500.0f));  // behind
}

}  // namespace
}  // namespace signts::render
