// SPDX-License-Identifier: MIT
// export -> import gives the same pose to float precision, and the CLI wires it up.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <glm/geometric.hpp>

#include "import_test_util.hpp"
#include "signts/codec/baf.hpp"
#include "signts/codec/generator.hpp"
#include "signts/import/bvh.hpp"
#include "signts/import/importer.hpp"

namespace signts::import {
namespace {

namespace fs = std::filesystem;

using test::generated;

TEST(BvhExport, RestPoseIsZeroRotations) {
  codec::Clip clip;
  clip.frames.push_back(codec::rest_frame(clip.skeleton));
  const std::string text = format_bvh(clip);
  auto bvh = parse_bvh(text);
  ASSERT_TRUE(bvh.ok()) << bvh.error().message();
  EXPECT_EQ(bvh->joints.size(), codec::kBoneCount);
  EXPECT_EQ(bvh->joints[0].name, "pelvis");
  EXPECT_DOUBLE_EQ(bvh->frame_time_s, 0.04);
  for (std::size_t j = 0; j < bvh->joints.size(); ++j)
    for (std::size_t k = 0; k < bvh->joints[j].channels.size(); ++k) {
      if (bvh->joints[j].channels[k] < BvhChannel::XRotation) continue;
      EXPECT_NEAR(bvh->frame(0)[bvh->joints[j].first_channel + k], 0.0f, 1e-4f) << bvh->joints[j].name;
    }
}

TEST(BvhExport, ReimportGivesTheSamePose) {
  const codec::Clip clip = generated(4);
  const fs::path dir = fs::temp_directory_path() / "signts_bvh_roundtrip";
  fs::create_directories(dir);
  const std::string path = (dir / "clip.bvh").string();
  ASSERT_TRUE(export_bvh(clip, path).ok());
  auto back = import_file(path);
  ASSERT_TRUE(back.ok()) << back.error().message();
  ASSERT_EQ(back->frames.size(), clip.frames.size());
  EXPECT_EQ(back->rate, clip.rate);
  float axis_err = 0, pos_err = 0;
  for (std::size_t f = 0; f < clip.frames.size(); ++f)
    for (std::size_t b = 0; b < codec::kBoneCount; ++b) {
      const auto &a = clip.frames[f].bones[b], &r = back->frames[f].bones[b];
      axis_err = std::max({axis_err, glm::length(a.x_axis - r.x_axis), glm::length(a.y_axis - r.y_axis),
                           glm::length(a.z_axis - r.z_axis)});
      pos_err = std::max(pos_err, glm::length(a.position - r.position));
      EXPECT_EQ(a.length, r.length);
    }
  EXPECT_LT(axis_err, 1e-4f);
  EXPECT_LT(pos_err, 1e-2f);
  EXPECT_EQ(back->meta_value("source"), "clip.bvh (bvh, rig signts-78)");
  fs::remove_all(dir);
}

int run(const std::string& args) {
  const int status = std::system((std::string(SIGNTS_BIN) + " " + args + " 2>/dev/null").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(ImportCli, ImportsExportsAndReportsErrorsWithExitCodes) {
  const fs::path dir = fs::temp_directory_path() / "signts_import_cli";
  fs::create_directories(dir);
  const std::string baf = (dir / "in.baf").string(), bvh = (dir / "out.bvh").string(),
                    back = (dir / "back.baf").string();
  ASSERT_TRUE(codec::write_baf(baf, generated(1)).ok());
  EXPECT_EQ(run("export " + baf + " -o " + bvh), 0);
  EXPECT_EQ(run("import " + bvh + " -o " + back + " --fps 10 --smooth one-euro:1.5,0.01"), 0);
  auto clip = codec::read_baf(back);
  ASSERT_TRUE(clip.ok()) << clip.error().message();
  EXPECT_EQ(clip->frames.size(), 10u);  // 25 frames at 25 fps -> t = 0 .. 0.96 s at 10 fps
  EXPECT_NE(clip->meta_value("smoothing").find("one-euro"), std::string::npos);
  EXPECT_NE(clip->meta_value("resample").find("slerp"), std::string::npos);
  EXPECT_EQ(run("import --help"), 0);
  EXPECT_EQ(run("import " + bvh), 2);                                          // no -o
  EXPECT_EQ(run("import " + bvh + " -o " + back + " --fps 0"), 2);             // bad rate
  EXPECT_EQ(run("import " + bvh + " -o " + back + " --smooth box"), 2);        // bad smoothing
  EXPECT_EQ(run("import " + bvh + " -o " + back + " --aspect 16:0"), 2);       // bad aspect
  EXPECT_EQ(run("import " + bvh + " -o " + back + " --aspect 1920x1080"), 0);  // ignored for BVH
  EXPECT_EQ(run("import " + baf + " -o " + back), 0);                          // a BAF passes through (§1)
  EXPECT_EQ(run("import " + (dir / "missing.bvh").string() + " -o " + back), 3);
  EXPECT_EQ(run("export " + bvh + " -o " + (dir / "again.bvh").string()), 0);  // any motion file (load_clip)
  {
    std::FILE* t = std::fopen((dir / "notes.txt").string().c_str(), "w");
    std::fputs("not motion\n", t);
    std::fclose(t);
  }
  EXPECT_EQ(run("export " + (dir / "notes.txt").string() + " -o " + bvh), 3);  // no motion file
  EXPECT_EQ(run("export " + baf + " -o " + bvh + " --format fbx"), 2);
  EXPECT_EQ(run("import " + bvh + " -o " + (dir / "no" / "dir.baf").string()), 4);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace signts::import
