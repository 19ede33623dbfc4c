// SPDX-License-Identifier: MIT
// Arbitrary text -> parse_openpose_frame() (twice, as for two frame files)
// and parse_mmpose_json(). Points always fill whole frames.
#include <cmath>

#include "fuzz_target.hpp"
#include "signts/import/keypoints.hpp"

using namespace signts::import;

namespace {
void check(const KeypointData& d) {
  std::size_t points = 0;
  for (const KeypointComponent& c : d.components) {
    FUZZ_CHECK(c.first == points);
    points += c.points.size();
  }
  FUZZ_CHECK(points == d.point_count);
  if (d.point_count > 0) FUZZ_CHECK(d.points.size() % d.point_count == 0);
  // A point that is there has finite coordinates (NaN and Infinity tokens make it missing).
  for (const Keypoint& k : d.points)
    if (k.confidence > 0) FUZZ_CHECK(std::isfinite(k.x) && std::isfinite(k.y) && std::isfinite(k.confidence));
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto text = signts::fuzz::text(data, size);
  KeypointData openpose;
  if (parse_openpose_frame(text, openpose)) {
    check(openpose);
    if (parse_openpose_frame(text, openpose))
      FUZZ_CHECK(openpose.frame_count() >= 2 || openpose.point_count == 0);
    check(openpose);
  }
  if (auto mm = parse_mmpose_json(text)) check(*mm);
  return 0;
}
