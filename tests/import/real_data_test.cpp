// SPDX-License-Identifier: MIT
// Every file in shared/data/motion imports, and the result is plausible:
// constant bone lengths, no NaN, no rotation flips between frames, fingertips
// within reach of the wrist, hands within reach of the shoulders.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "import_test_util.hpp"
#include "signts/codec/codec.hpp"
#include "signts/codec/evaluate.hpp"
#include "signts/codec/skeleton.hpp"
#include "signts/import/importer.hpp"
#include "test_data.hpp"

namespace signts::import {
namespace {

namespace fs = std::filesystem;
using codec::Group;

std::vector<std::string> motion_files() {
  std::vector<std::string> out;
  const fs::path root = fs::path(signts::test::shared_dir()) / "data" / "motion";
  std::error_code ec;
  if (!fs::exists(root, ec)) return out;
  for (const auto& e : fs::recursive_directory_iterator(root, ec)) {
    const auto ext = e.path().extension().string();
    if (e.is_regular_file() && (ext == ".bvh" || ext == ".pose" || ext == ".json"))
      out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

struct Stats {
  std::size_t frames = 0, length_changes = 0, nans = 0, flips = 0, far_tips = 0, far_hands = 0;
  std::size_t valid[4] = {0, 0, 0, 0};
  double max_step_deg = 0;
};

void check_frame(const codec::Clip& clip, std::size_t f, Stats& s) {
  const auto& fr = clip.frames[f];
  for (std::size_t b = 0; b < fr.bones.size(); ++b) {
    const auto& bone = fr.bones[b];
    const float sum = bone.length + bone.x_axis.x + bone.x_axis.y + bone.x_axis.z + bone.y_axis.x +
                      bone.y_axis.y + bone.y_axis.z + bone.z_axis.x + bone.z_axis.y + bone.z_axis.z +
                      bone.position.x + bone.position.y + bone.position.z;
    s.nans += !std::isfinite(sum);
    s.length_changes += bone.length != clip.skeleton.rest[b].length;
    if (f > 0) {
      const double d =
          codec::angle_between_deg(test::local_quat(clip.frames[f - 1].bones[b]), test::local_quat(bone));
      s.max_step_deg = std::max(s.max_step_deg, d);
      s.flips += d >= 90.0;
    }
  }
  for (int g = 0; g < 4; ++g) s.valid[g] += fr.group_valid(static_cast<Group>(g));
  const auto pos = test::joint_positions(clip, fr);
  const auto& sk = clip.skeleton;
  for (const Group hand : {Group::LeftHand, Group::RightHand}) {
    const std::size_t w = codec::wrist_bone(hand);
    for (int finger = 0; finger < 5; ++finger)
      s.far_tips +=
          glm::length(test::bone_tip(clip, fr, codec::finger_bone(hand, finger, 3)) - pos[w]) >= 250.0f;
    const auto shoulder =
        static_cast<std::size_t>(sk.find(hand == Group::LeftHand ? "l_upper_arm" : "r_upper_arm"));
    s.far_hands += glm::length(pos[w] - pos[shoulder]) >= 800.0f;
  }
}

TEST(RealData, EveryMotionFileImportsPlausibly) {
  const auto files = motion_files();
  if (files.empty()) GTEST_SKIP() << "no shared/data/motion";
  EXPECT_EQ(files.size(), 32u);
  for (const auto& path : files) {
    auto clip = import_file(path);
    ASSERT_TRUE(clip.ok()) << clip.error().message();
    Stats s;
    for (std::size_t f = 0; f < clip->frames.size(); ++f) check_frame(*clip, f, s);
    const double n = static_cast<double>(clip->frames.size());
    std::printf(
        "%-34s %5zu fr %6.2f fps valid body %3.0f%% face %3.0f%% lh %3.0f%% rh %3.0f%% max step %5.1f deg  "
        "%s\n",
        fs::path(path).filename().c_str(), clip->frames.size(), clip->rate.fps(), 100 * s.valid[0] / n,
        100 * s.valid[1] / n, 100 * s.valid[2] / n, 100 * s.valid[3] / n, s.max_step_deg,
        clip->meta_value("source").c_str());
    EXPECT_GT(clip->frames.size(), 0u) << path;
    EXPECT_EQ(s.nans, 0u) << path;
    EXPECT_EQ(s.length_changes, 0u) << path;
    EXPECT_EQ(s.flips, 0u) << path << " max step " << s.max_step_deg;
    EXPECT_EQ(s.far_tips, 0u) << path;
    EXPECT_EQ(s.far_hands, 0u) << path;
  }
}

// BVH root translation (docs/format/import.md §3.3): the CMU walks keep their
// steps, at our body scale, around our rest place; --fixed-root drops them.
TEST(RealData, CmuClipsKeepTheirRootMotion) {
  const fs::path p = fs::path(signts::test::shared_dir()) / "data/motion/cmu-iclone/002_01.bvh";
  if (!fs::exists(p)) GTEST_SKIP() << "no shared/data/motion/cmu-iclone";
  auto clip = import_file(p.string());
  ASSERT_TRUE(clip.ok()) << clip.error().message();
  glm::vec3 lo(1e9f), hi(-1e9f);
  for (const auto& f : clip->frames) {
    lo = glm::min(lo, f.bones[0].position);
    hi = glm::max(hi, f.bones[0].position);
  }
  const glm::vec3 rest = clip->skeleton.rest[0].position;
  std::printf("002_01 pelvis x %.0f..%.0f y %.0f..%.0f z %.0f..%.0f mm\n", lo.x, hi.x, lo.y, hi.y, lo.z,
              hi.z);
  EXPECT_GT(glm::length(glm::vec2(hi.x - lo.x, hi.z - lo.z)), 1000.0f);  // a walk of several steps
  EXPECT_LT(hi.y - lo.y, 300.0f);                                        // the hips stay at hip height
  EXPECT_TRUE(lo.x <= rest.x && rest.x <= hi.x && lo.z <= rest.z && rest.z <= hi.z);
  ImportOptions o;
  o.fixed_root = true;
  auto fixed = import_file(p.string(), o);
  ASSERT_TRUE(fixed.ok());
  for (const auto& f : fixed->frames) ASSERT_EQ(f.bones[0].position, rest);
}

// v4 revision 3 carries the root position (docs/format/v4.md §5.3): the CMU walks,
// imported as `signts import --fps 25` does, decode within the tolerance.
TEST(RealData, CmuWalksDecodeWithinTheToleranceInV4) {
  int found = 0;
  for (const char* name : {"002_01", "002_03", "006_09", "007_12"}) {
    const fs::path p =
        fs::path(signts::test::shared_dir()) / "data/motion/cmu-iclone" / (std::string(name) + ".bvh");
    if (!fs::exists(p)) continue;
    ++found;
    ImportOptions o;
    o.fps = 25;
    auto clip = import_file(p.string(), o);
    ASSERT_TRUE(clip.ok()) << clip.error().message();
    codec::EncoderConfig c;
    c.codec = codec::CodecId::V4;  // 1 mm
    auto s = codec::encode_clip(*clip, c);
    ASSERT_TRUE(s.ok()) << name;
    auto d = codec::decode_stream(codec::serialize_stream(*s, codec::header_interval_frames(s->header)));
    ASSERT_TRUE(d.ok()) << name;
    ASSERT_EQ(d->frames.size(), clip->frames.size()) << name;
    float root_max = 0;
    for (std::size_t i = 0; i < clip->frames.size(); ++i)
      root_max =
          std::max(root_max, glm::length(d->frames[i].bones[0].position - clip->frames[i].bones[0].position));
    codec::Clip decoded = *clip;
    decoded.frames = d->frames;
    const codec::ErrorReport e = codec::compare_clips(*clip, decoded);
    EXPECT_LE(root_max, 0.22f) << name;
    EXPECT_LE(e.overall.tip_mm.p99, 1.0) << name;
    EXPECT_LE(e.overall.tip_mm.max, 2.0) << name;
    EXPECT_LE(e.overall.shell_mm.p99, 1.0) << name;
  }
  if (found == 0) GTEST_SKIP() << "no shared/data/motion/cmu-iclone";
}

// v4 revision 4 (docs/format/v4.md §4.4, §6.2): on real signing (the bundled
// SLP clip, one of the 32 the table was trained on) the trained start, the
// neighbouring finger's innovation and the fingers' own twist make key frames
// and inter frames smaller, and it meets the tolerance.
TEST(RealData, V4Revision4IsSmallerOnRealSigning) {
  ImportOptions o;
  o.fps = 25;
  auto clip = import_file(signts::test::sample_path("sgg_essen.pose"), o);
  ASSERT_TRUE(clip.ok()) << clip.error().message();
  codec::EncoderConfig r4;
  r4.codec = codec::CodecId::V4;
  codec::EncoderConfig r3 = r4;
  r3.v4_revision = 3;
  auto a = codec::encode_clip(*clip, r3);
  auto b = codec::encode_clip(*clip, r4);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->units.size(), b->units.size());
  std::size_t key[2] = {0, 0}, inter[2] = {0, 0};
  for (std::size_t i = 0; i < a->units.size(); ++i) {
    (i % 25 == 0 ? key : inter)[0] += a->units[i].size();
    (i % 25 == 0 ? key : inter)[1] += b->units[i].size();
  }
  std::printf("sgg_essen: key frames %zu -> %zu bytes, inter frames %zu -> %zu bytes\n", key[0], key[1],
              inter[0], inter[1]);
  EXPECT_LT(key[1], key[0] * 0.95);
  EXPECT_LT(inter[1], inter[0] * 0.95);
  auto da = codec::decode_stream(codec::serialize_stream(*a, 25));
  auto db = codec::decode_stream(codec::serialize_stream(*b, 25));
  ASSERT_TRUE(da.ok() && db.ok());
  ASSERT_EQ(da->frames.size(), clip->frames.size());
  ASSERT_EQ(db->frames.size(), clip->frames.size());
  codec::Clip decoded = *clip;
  decoded.frames = db->frames;
  const codec::ErrorReport e = codec::compare_clips(*clip, decoded);
  EXPECT_LE(e.overall.tip_mm.p99, 1.0);
  EXPECT_LE(e.overall.shell_mm.p99, 1.0);
  EXPECT_LE(e.overall.face_mm.max, 1.0);
}

}  // namespace
}  // namespace signts::import
