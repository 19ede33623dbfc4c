// SPDX-License-Identifier: MIT
#pragma once
// Helpers for the render tests: golden images, pixel diffs, scratch
// directories and running the signts binary.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "signts/render/image.hpp"

namespace signts::render::test {

/// Compares `image` with tests/golden/render/NAME (PSNR >= min_db), or
/// rewrites the golden when SIGNTS_UPDATE_GOLDEN=1 (review the diff, then commit).
inline void expect_golden(const std::string& name, const Image& image, double min_db = 35.0) {
  const std::string path = std::string(SIGNTS_SOURCE_DIR) + "/tests/golden/render/" + name;
  const char* update = std::getenv("SIGNTS_UPDATE_GOLDEN");
  if (update != nullptr && std::string(update) == "1") {
    ASSERT_TRUE(write_png(path, image)) << path;
    std::printf("updated golden %s\n", path.c_str());
    return;
  }
  auto golden = read_png(path);
  ASSERT_TRUE(golden) << golden.error().message() << " (regenerate with SIGNTS_UPDATE_GOLDEN=1)";
  auto db = psnr(*golden, image);
  ASSERT_TRUE(db) << db.error().message();
  if (*db < min_db) (void)write_png(::testing::TempDir() + "/actual_" + name, image);
  EXPECT_GE(*db, min_db) << name << ": PSNR " << *db << " dB; actual image in " << ::testing::TempDir();
}

/// Bounding box of the pixels whose largest channel difference exceeds `threshold`.
struct DiffBox {
  int count = 0;
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
};
inline DiffBox diff_box(const Image& a, const Image& b, int threshold = 24) {
  DiffBox d;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const auto* p = a.pixel(x, y);
      const auto* q = b.pixel(x, y);
      int m = 0;
      for (int c = 0; c < 3; ++c) m = std::max(m, std::abs(int(p[c]) - int(q[c])));
      if (m <= threshold) continue;
      ++d.count;
      d.x0 = std::min(d.x0, x), d.y0 = std::min(d.y0, y), d.x1 = std::max(d.x1, x), d.y1 = std::max(d.y1, y);
    }
  return d;
}

/// A fresh scratch directory, removed by the destructor.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& name)
      : path_(std::filesystem::path(::testing::TempDir()) /
              ("signts_render_" + name + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() { std::filesystem::remove_all(path_); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::size_t count_files() const {
    std::size_t n = 0;
    for (const auto& e : std::filesystem::recursive_directory_iterator(path_)) n += e.is_regular_file();
    return n;
  }

 private:
  std::filesystem::path path_;
};

/// Runs a shell command; returns its exit status and captures stdout.
inline int run_command(const std::string& cmd, std::string* out = nullptr) {
  std::string full = cmd + " 2>/dev/null";
  FILE* p = ::popen(full.c_str(), "r");
  if (p == nullptr) return -1;
  std::string text;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) text.append(buf, n);
  const int status = ::pclose(p);
  if (out != nullptr) *out = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline bool have_ffprobe() { return run_command("ffprobe -version") == 0; }

/// "key=value" lines of ffprobe's default writer for the first video stream.
inline std::string ffprobe_stream(const std::string& file) {
  std::string out;
  run_command(
      "ffprobe -v error -select_streams v:0 -count_frames -show_entries "
      "stream=codec_name,pix_fmt,width,height,r_frame_rate,avg_frame_rate,nb_read_frames "
      "-of default=nw=1 '" +
          file + "'",
      &out);
  return out;
}

}  // namespace signts::render::test
