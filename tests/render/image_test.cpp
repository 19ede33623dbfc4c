// SPDX-License-Identifier: MIT
#include "signts/render/image.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "render_test_util.hpp"
#include "signts/render/frame_sink.hpp"

namespace signts::render {
namespace {

Image gradient(int w, int h) {
  Image img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      auto* p = img.pixel(x, y);
      p[0] = static_cast<std::uint8_t>(x * 255 / (w - 1));
      p[1] = static_cast<std::uint8_t>(y * 255 / (h - 1));
      p[2] = static_cast<std::uint8_t>((x + y) & 0xFF);
    }
  return img;
}

TEST(Png, EncodeThenDecodeGivesTheSamePixels) {
  const Image img = gradient(37, 23);
  auto bytes = encode_png(img);
  ASSERT_TRUE(bytes);
  auto back = decode_png(*bytes);
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(*back, img);
  EXPECT_EQ(*encode_png(img), *bytes);  // deterministic
}

TEST(Png, CorruptDataGivesBadValueNotACrash) {
  auto bytes = *encode_png(gradient(16, 16));
  // Every cut before the end of the image data must fail, with BadValue.
  const std::size_t image_end = bytes.size() - 12;  // IEND chunk
  std::size_t wrong = 0, checked = 0;
  for (std::size_t cut = 0; cut < image_end; cut += 3, ++checked) {
    auto r = decode_png(std::span(bytes.data(), cut));
    wrong += r.ok() || r.error().code != core::ErrorCode::BadValue;
  }
  EXPECT_EQ(wrong, 0u) << "of " << checked << " truncations";
  auto flipped = bytes;
  flipped[0] ^= 0xFF;
  EXPECT_FALSE(decode_png(flipped));
}

TEST(Psnr, IsInfiniteForIdenticalImagesAndDropsWithNoise) {
  const Image a = gradient(40, 30);
  EXPECT_TRUE(std::isinf(*psnr(a, a)));
  Image b = a;
  b.pixel(3, 3)[0] ^= 0x40;
  const double one = *psnr(a, b);
  EXPECT_GT(one, 40);
  for (int i = 0; i < 300; ++i) b.rgb[static_cast<std::size_t>(i * 11)] ^= 0x40;
  EXPECT_LT(*psnr(a, b), one);
  EXPECT_FALSE(psnr(a, gradient(41, 30)));
}

TEST(Image, SideBySidePutsTheSecondImageOnTheRight) {
  const Image a(4, 2, {1, 0, 0, 1}), b(3, 2, {0, 0, 1, 1});
  const Image c = side_by_side(a, b);
  ASSERT_EQ(c.width, 7);
  EXPECT_EQ(c.pixel(3, 1)[0], 255);
  EXPECT_EQ(c.pixel(4, 1)[2], 255);
  EXPECT_EQ(c.pixel(4, 1)[0], 0);
}

TEST(Image, CaptionsDrawInsideTheirBoxAntialiasedAndClipAtTheEdge) {
  const Image black(80, 24, {0, 0, 0, 1});
  Image img = black;
  draw_caption(img, 2, 2, "OK 1", {.size_px = 12, .shadow = false});
  const auto box = test::diff_box(img, black, 0);
  EXPECT_GT(box.count, 20);
  EXPECT_GE(box.x0, 2);
  EXPECT_LE(box.x1, 2 + 40);  // four characters of a 12 px font
  EXPECT_GE(box.y0, 2);
  EXPECT_LE(box.y1, 2 + 16);
  // Real antialiasing: edge pixels between background and text colour.
  int grey = 0, white = 0;
  for (std::size_t i = 0; i < img.rgb.size(); i += 3) {
    grey += img.rgb[i] > 20 && img.rgb[i] < 235;
    white += img.rgb[i] >= 235;
    EXPECT_TRUE(img.rgb[i] == img.rgb[i + 1] && img.rgb[i] == img.rgb[i + 2]);  // grey levels of white
  }
  EXPECT_GT(grey, 10);
  EXPECT_GT(white, 10);
  // A shadow darkens a light background below and right of the text.
  Image light(80, 24, {0.9f, 0.9f, 0.9f, 1});
  draw_caption(light, 2, 2, "OK", {.size_px = 12, .colour = {0.9f, 0.9f, 0.9f, 1}});
  EXPECT_GT(test::diff_box(light, Image(80, 24, {0.9f, 0.9f, 0.9f, 1}), 24).count, 10);
  // Mostly or wholly outside: clipped, never written out of bounds.
  draw_caption(img, 70, 15, "WWW", {.size_px = 30});
  draw_caption(img, -500, -500, "WWW", {.size_px = 30});
  draw_caption(img, 500, 5, "WWW");
  draw_caption(img, 2, 2, "", {});
}

TEST(FramePath, FormatsOneIntegerConversion) {
  EXPECT_EQ(*format_frame_path("f/%05d.png", 42), "f/00042.png");
  EXPECT_EQ(*format_frame_path("f%d.png", 7), "f7.png");
  EXPECT_EQ(*format_frame_path("100%%_%3d.png", 7), "100%_  7.png");
  EXPECT_EQ(*format_frame_path("%02d.png", 1234), "1234.png");
  for (const char* bad : {"f.png", "%s.png", "%d_%d.png", "%", "%5", "%030d.png", "%ld.png"})
    EXPECT_FALSE(format_frame_path(bad, 1)) << bad;
}

TEST(FrameSink, KindFollowsThePath) {
  EXPECT_EQ(sink_kind("out.mp4"), SinkKind::Video);
  EXPECT_EQ(sink_kind("out.MKV"), SinkKind::Video);
  EXPECT_EQ(sink_kind("frames/%05d.png"), SinkKind::PngSequence);
  EXPECT_EQ(sink_kind("still.PNG"), SinkKind::SinglePng);
  EXPECT_EQ(sink_kind("100%%.png"), SinkKind::SinglePng);
}

TEST(FrameSink, BadPathsAndOptionsAreRejectedBeforeAnythingIsWritten) {
  test::ScratchDir dir("badsink");
  for (const char* c_name : {"a.xyz", "a.gif", "%s.png", "f_%05d.jpg", "-", ""}) {
    const std::string name = c_name;
    auto s = open_frame_sink(name.empty() || name == "-" ? name : dir.file(name), {});
    ASSERT_FALSE(s) << name;
    EXPECT_EQ(s.error().code, core::ErrorCode::InvalidArgument) << name << ": " << s.error().message();
  }
  EXPECT_FALSE(open_frame_sink(dir.file("a.mp4"), {.rate = {0, 1}}));
  EXPECT_FALSE(open_frame_sink(dir.file("a.mp4"), {.crf = 52}));
  EXPECT_EQ(dir.count_files(), 0u);
}

// A PNG's number is its frame's time in frame periods from the first, so a
// gap in a stream's time (lost motion in a TS) stays a gap, as in the video:
// the files were numbered straight through (58 files for a 72-frame span).
TEST(FrameSink, PngNumbersFollowTheFramesTime) {
  test::ScratchDir dir("png_times");
  auto s = open_frame_sink(dir.file("f/%03d.png"), {.rate = {25, 1}, .first_number = 10});
  ASSERT_TRUE(s);
  const Image img(16, 16);
  for (const double t : {0.0, 0.04, 0.081, 0.4, 0.41, 0.44})  // a gap after 0.08; 0.41 rounds onto 0.40
    ASSERT_TRUE((*s)->write(img, t));
  ASSERT_TRUE((*s)->finish());
  for (const int n : {10, 11, 12, 20, 21, 22}) {
    char name[32];
    std::snprintf(name, sizeof name, "f/%03d.png", n);
    EXPECT_TRUE(std::filesystem::exists(dir.file(name))) << name;
  }
  EXPECT_FALSE(std::filesystem::exists(dir.file("f/013.png")));
}

}  // namespace
}  // namespace signts::render
