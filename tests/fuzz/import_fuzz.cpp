// SPDX-License-Identifier: MIT
// Arbitrary bytes -> import_file() through an anonymous memory file: format
// detection, the BVH, .pose and JSON readers, then what follows a parse:
// retargeting (the rig guessed from the names, the world turned to +Y) or
// keypoint fitting (the picture turned upright, gaps filled), the continuity
// guard, and, chosen by the input's size, One Euro smoothing and resampling
// to 25 fps. A clip that imports holds 78 bones a frame, finite values, unit
// axes and a rate a BAF clip can hold, and exports to .pose and BVH that read back.
#include <cmath>

#include "fuzz_target.hpp"
#include "signts/codec/baf.hpp"
#include "signts/import/bvh.hpp"
#include "signts/import/importer.hpp"
#include "signts/import/keypoints.hpp"
#include "signts/import/pose_export.hpp"

using namespace signts;

namespace {
bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
bool unit(const glm::vec3& v) {
  const float l = v.x * v.x + v.y * v.y + v.z * v.z;
  return std::fabs(l - 1.0f) < 1e-3f;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const fuzz::MemFile file(fuzz::bytes(data, size));
  if (file.path().empty()) return 0;
  import::ImportOptions o;
  if (size % 2 == 1) o.fps = 25;
  if (size % 3 == 0) o.smoothing = import::parse_smoothing("one-euro").value();
  auto clip = import::import_file(file.path(), o);
  if (!clip) return 0;
  FUZZ_CHECK(clip->rate.valid() && clip->rate.fps() <= 1000);
  FUZZ_CHECK(clip->skeleton.size() == codec::kBoneCount);
  for (const codec::Frame& f : clip->frames) {
    FUZZ_CHECK(f.bones.size() == codec::kBoneCount);
    for (const codec::Bone& b : f.bones) {
      FUZZ_CHECK(std::isfinite(b.length) && finite(b.position));
      FUZZ_CHECK(finite(b.x_axis) && finite(b.y_axis) && finite(b.z_axis));
      FUZZ_CHECK(unit(b.x_axis) && unit(b.y_axis) && unit(b.z_axis));
    }
  }
  // What was imported can be written and read back as BAF, and exported as
  // .pose keypoints and as BVH that our readers take back (import.md §4, §4.1).
  FUZZ_CHECK(codec::parse_baf(codec::format_baf(*clip)).ok());
  if (clip->frames.size() <= 2000) {
    auto pose = import::format_pose(*clip);
    FUZZ_CHECK(pose.ok());
    auto keypoints = import::parse_pose(*pose);
    FUZZ_CHECK(keypoints.ok() && keypoints->frame_count() == clip->frames.size());
    FUZZ_CHECK(import::parse_bvh(import::format_bvh(*clip)).ok() || clip->frames.empty());
  }
  return 0;
}
