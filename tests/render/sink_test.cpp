// SPDX-License-Identifier: MIT
// Video and PNG sinks: ffprobe sees the expected codec, size, rate and frame
// count; PTS drive the timestamps; failures leave no file behind.
#include <gtest/gtest.h>

#include "render_test_util.hpp"
#include "signts/codec/generator.hpp"
#include "signts/core/file.hpp"
#include "signts/render/frame_sink.hpp"
#include "signts/render/stream_renderer.hpp"

namespace signts::render {
namespace {

Image frame_image(int w, int h, int n) {
  Image img(w, h, {0.2f, 0.3f, 0.4f, 1});
  draw_caption(img, 4, 4, std::to_string(n), {.size_px = 14});
  return img;
}

void write_frames(FrameSink& sink, int count, codec::FrameRate rate, int w = 64, int h = 48) {
  for (int i = 0; i < count; ++i)
    ASSERT_TRUE(sink.write(frame_image(w, h, i), 100.0 + i * static_cast<double>(rate.den) / rate.num));
}

TEST(VideoSink, FfprobeSeesH264WithTheClipsRateAndFrameCount) {
  if (!test::have_ffprobe()) GTEST_SKIP() << "ffprobe not installed";
  test::ScratchDir dir("mp4");
  for (const auto& [rate, text] :
       {std::pair{codec::FrameRate{25, 1}, "25/1"}, {codec::FrameRate{30000, 1001}, "30000/1001"}}) {
    const std::string path = dir.file("out_" + std::to_string(rate.num) + ".mp4");
    auto sink = open_frame_sink(path, {.rate = rate});
    ASSERT_TRUE(sink);
    write_frames(**sink, 37, rate);
    ASSERT_TRUE((*sink)->finish());
    const std::string info = test::ffprobe_stream(path);
    EXPECT_NE(info.find("codec_name=h264"), std::string::npos) << info;
    EXPECT_NE(info.find("pix_fmt=yuv420p"), std::string::npos) << info;
    EXPECT_NE(info.find("width=64\nheight=48"), std::string::npos) << info;
    EXPECT_NE(info.find(std::string("r_frame_rate=") + text), std::string::npos) << info;
    EXPECT_NE(info.find(std::string("avg_frame_rate=") + text), std::string::npos) << info;
    EXPECT_NE(info.find("nb_read_frames=37"), std::string::npos) << info;
  }
}

TEST(VideoSink, ExplicitPtsKeepGapsAndRetimeCollisions) {
  if (!test::have_ffprobe()) GTEST_SKIP() << "ffprobe not installed";
  test::ScratchDir dir("pts");
  const std::string path = dir.file("pts.mkv");
  auto sink = open_frame_sink(path, {.rate = {25, 1}});
  ASSERT_TRUE(sink);
  // 90 kHz PTS as a TS demuxer delivers them: frames 0, 1, 2, then a gap to 10, then a duplicate.
  for (std::int64_t pts90k : {900000, 903600, 907200, 936000, 936000})
    ASSERT_TRUE((*sink)->write(frame_image(64, 48, 0), static_cast<double>(pts90k) / 90000.0));
  ASSERT_TRUE((*sink)->finish());
  EXPECT_EQ((*sink)->retimed_frames(), 1u);
  std::string out;
  test::run_command(
      "ffprobe -v error -select_streams v:0 -show_entries frame=pts_time -of csv=p=0 '" + path + "'", &out);
  std::vector<double> times;
  std::string token;
  for (char c : out + "\n") {
    if (c == ',' || c == '\n') {
      if (!token.empty()) times.push_back(std::stod(token));
      token.clear();
    } else {
      token += c;
    }
  }
  EXPECT_EQ(times, (std::vector<double>{0.0, 0.04, 0.08, 0.4, 0.44})) << out;
}

TEST(VideoSink, UnfinishedOrFailedOutputLeavesNoFile) {
  test::ScratchDir dir("nofile");
  {
    auto sink = open_frame_sink(dir.file("a.mp4"), {});
    ASSERT_TRUE(sink);
    write_frames(**sink, 3, {25, 1});
  }  // destroyed without finish()
  auto odd = open_frame_sink(dir.file("b.mp4"), {});
  ASSERT_TRUE(odd);
  EXPECT_FALSE((*odd)->write(frame_image(63, 48, 0), 0));
  EXPECT_FALSE((*odd)->finish());
  EXPECT_EQ(dir.count_files(), 0u);
  auto missing = open_frame_sink(dir.file("missing_dir/c.mp4"), {});
  ASSERT_TRUE(missing);
  auto w = (*missing)->write(frame_image(64, 48, 0), 0);
  ASSERT_FALSE(w);
  EXPECT_EQ(w.error().code, core::ErrorCode::Io) << w.error().message();
}

TEST(VideoSink, SameFramesGiveIdenticalBytes) {
  // Several encoders in one process: a read of memory the encoder did not
  // write shows as a different file once the heap holds old frames (x264's
  // mbtree did, one run in seven, with two files).
  test::ScratchDir dir("det");
  const std::vector<std::string> names{"a.mp4", "b.mp4", "c.mp4", "d.mp4", "e.mp4", "f.mp4"};
  for (const auto& name : names) {
    auto sink = open_frame_sink(dir.file(name), {});
    ASSERT_TRUE(sink);
    write_frames(**sink, 10, {25, 1});
    ASSERT_TRUE((*sink)->finish());
  }
  const auto first = *core::read_file(dir.file(names[0]));
  for (const auto& name : names) EXPECT_EQ(*core::read_file(dir.file(name)), first) << name;
}

TEST(PngSequenceSink, WritesOneNumberedFilePerFrame) {
  test::ScratchDir dir("seq");
  auto sink = open_frame_sink(dir.file("frames/f_%04d.png"), {.first_number = 5});
  ASSERT_TRUE(sink);
  write_frames(**sink, 4, {25, 1});
  ASSERT_TRUE((*sink)->finish());
  EXPECT_EQ(dir.count_files(), 4u);
  auto last = read_png(dir.file("frames/f_0008.png"));
  ASSERT_TRUE(last) << last.error().message();
  EXPECT_EQ(*last, frame_image(64, 48, 3));
}

TEST(SinglePngSink, HoldsExactlyOneFrame) {
  test::ScratchDir dir("still");
  auto sink = open_frame_sink(dir.file("still.png"), {});
  ASSERT_TRUE(sink);
  ASSERT_TRUE((*sink)->write(frame_image(64, 48, 1), 0));
  EXPECT_FALSE((*sink)->write(frame_image(64, 48, 2), 0.04));
  EXPECT_EQ(dir.count_files(), 0u);  // written at finish()
  ASSERT_TRUE((*sink)->finish());
  EXPECT_EQ(*read_png(dir.file("still.png")), frame_image(64, 48, 1));
}

TEST(RenderClipTo, RendersTheRangeIntoTheSink) {
  if (!test::have_ffprobe()) GTEST_SKIP() << "ffprobe not installed";
  test::ScratchDir dir("clip");
  const codec::Clip clip = codec::generate_motion({1.0, {25, 1}, 3});
  const std::string path = dir.file("clip.mp4");
  auto sink = open_frame_sink(path, {.rate = clip.rate});
  ASSERT_TRUE(sink);
  StreamRenderOptions o;
  o.view = {160, 120, 1};
  std::uint64_t calls = 0;
  auto s = render_clip_to(clip, nullptr, {5, 20}, o, **sink, [&](std::uint64_t, std::uint64_t) { ++calls; });
  ASSERT_TRUE(s) << s.error().message();
  EXPECT_EQ(s->frames, 15u);
  EXPECT_EQ(calls, 15u);
  EXPECT_DOUBLE_EQ(s->seconds, 0.6);
  EXPECT_NE(test::ffprobe_stream(path).find("nb_read_frames=15"), std::string::npos);
  auto empty = render_clip_to(clip, nullptr, {30, 40}, o, **sink);
  ASSERT_FALSE(empty);
  EXPECT_EQ(empty.error().code, core::ErrorCode::InvalidArgument);
}

}  // namespace
}  // namespace signts::render
