// SPDX-License-Identifier: MIT
// Arbitrary bytes -> parse_pose() (.pose v0.0, v0.1, v0.2). Components add up
// to point_count and the points fill whole frames.
#include "fuzz_target.hpp"
#include "signts/import/keypoints.hpp"

using namespace signts::import;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto pose = parse_pose(signts::fuzz::bytes(data, size));
  if (!pose) return 0;
  std::size_t points = 0;
  for (const KeypointComponent& c : pose->components) {
    FUZZ_CHECK(c.first == points);
    points += c.points.size();
  }
  FUZZ_CHECK(points == pose->point_count);
  FUZZ_CHECK(pose->point_count > 0 && pose->points.size() % pose->point_count == 0);
  FUZZ_CHECK(pose->dims == 2 || pose->dims == 3 || pose->dims <= 7);
  return 0;
}
