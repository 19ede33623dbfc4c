// SPDX-License-Identifier: MIT
// signts view in a real window under Xvfb, driven by real mouse events
// (xdotool): the screenshot equals the headless renderer's frame of the same
// pose seen through the camera the mouse left. Skips when Xvfb, xdotool or
// signts-view are not installed.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "signts/render/image.hpp"

namespace signts::test {
namespace {

bool have(const char* program) {
  return std::system((std::string("command -v ") + program + " >/dev/null 2>&1").c_str()) == 0;
}

render::Image below_band(const render::Image& img, int band) {
  render::Image out(img.width, img.height - band);
  std::copy(img.rgb.begin() + static_cast<std::ptrdiff_t>(band) * img.width * 3, img.rgb.end(),
            out.rgb.begin());
  return out;
}

TEST(LiveView, WindowScreenshotAfterMouseOrbitEqualsHeadlessRender) {
  const std::string view = std::filesystem::path(SIGNTS_BIN).parent_path() / "signts-view";
  if (!have("Xvfb") || !have("xdotool") || !std::filesystem::exists(view))
    GTEST_SKIP() << "needs Xvfb, xdotool and signts-view (scripts/install-deps.sh)";
  ScratchDir dir("live_view");
  ASSERT_EQ(run_signts(dir, "generate --seconds 3 -o clip.baf").exit_code, 0);
  const std::string display = ":" + std::to_string(100 + ::getpid() % 400);
  // Xvfb, then the viewer for 60 frames (2.4 s), then a left drag with pauses so
  // that the window sees press, moves and release as separate events.
  const std::string cmd =
      "cd '" + dir.path().string() + "' && (Xvfb " + display +
      " -screen 0 800x600x24 -nolisten tcp >xvfb.log 2>&1 & X=$!; sleep 0.5; export DISPLAY=" + display +
      // Under ASan the viewer's GLX/Mesa stack keeps per-process allocations it
      // never frees: leak checking is off for that one process.
      "; ASAN_OPTIONS=\"${ASAN_OPTIONS}:detect_leaks=0\" timeout 20 '" + view +
      "' clip.baf --frames 60 --screenshot shot.png --json >v.json 2>v.err & V=$!;" +
      " W=$(timeout 5 xdotool search --sync --name 'signts view' | head -1); sleep 0.3;" +
      " xdotool mousemove --window $W 320 240 sleep 0.15 mousedown 1 sleep 0.15" +
      " mousemove --window $W 335 245 sleep 0.15 mousemove --window $W 350 250 sleep 0.15" +
      " mousemove --window $W 380 270 sleep 0.15 mouseup 1; wait $V; echo $? >v.rc; kill $X)";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  ASSERT_EQ(slurp(dir.file("v.rc")), "0\n") << slurp(dir.file("v.err"));
  const auto j = nlohmann::json::parse(slurp(dir.file("v.json")));
  EXPECT_EQ(j["frames_shown"], 60);
  EXPECT_EQ(j["frame_index"], 59);
  EXPECT_GE(j["mouse_events"].get<int>(), 3);
  const auto& cam = j["camera"];
  auto csv = [](const nlohmann::json& v) {
    return std::to_string(v[0].get<double>()) + "," + std::to_string(v[1].get<double>()) + "," +
           std::to_string(v[2].get<double>());
  };
  // The drag moved the camera away from the standard one.
  EXPECT_NE(csv(cam["location"]), csv(nlohmann::json::array({0.0, 1385.0, 2500.0})));
  ASSERT_EQ(run_signts(dir, "render clip.baf --frames 59 --supersample 1 --size 640x480 --camera-location=" +
                                csv(cam["location"]) + " --camera-direction=" + csv(cam["direction"]) +
                                " --camera-up=" + csv(cam["up"]) + " -o ref.png")
                .exit_code,
            0);
  auto shot = render::read_png(dir.file("shot.png"));
  auto ref = render::read_png(dir.file("ref.png"));
  ASSERT_TRUE(shot && ref);
  ASSERT_EQ(shot->width, 640);
  ASSERT_EQ(shot->height, 480);
  // The top 22 rows are the viewer's label band ("FRAME 59/75").
  auto p = render::psnr(below_band(*shot, 22), below_band(*ref, 22));
  ASSERT_TRUE(p);
  EXPECT_GT(*p, 35.0) << "window and headless renderer differ";
  // And the band is there: dark, unlike the scene's background.
  EXPECT_LT(shot->pixel(300, 2)[0], 40);
}

}  // namespace
}  // namespace signts::test
