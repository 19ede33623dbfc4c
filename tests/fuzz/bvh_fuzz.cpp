// SPDX-License-Identifier: MIT
// Arbitrary text -> parse_bvh(). A parsed file has a consistent hierarchy and
// exactly frame_count x channel_count values.
#include "fuzz_target.hpp"
#include "signts/import/bvh.hpp"

using namespace signts::import;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto bvh = parse_bvh(signts::fuzz::text(data, size));
  if (!bvh) return 0;
  FUZZ_CHECK(bvh->values.size() == bvh->frame_count * bvh->channel_count);
  FUZZ_CHECK(bvh->values.size() <= size);    // every value takes at least one byte
  FUZZ_CHECK(bvh->frame_count <= size + 1);  // one line per frame, even without channels
  std::size_t channels = 0;
  for (std::size_t j = 0; j < bvh->joints.size(); ++j) {
    const BvhJoint& joint = bvh->joints[j];
    FUZZ_CHECK(joint.parent < static_cast<int>(j));
    FUZZ_CHECK(joint.first_channel == channels);
    channels += joint.channels.size();
  }
  FUZZ_CHECK(channels == bvh->channel_count);
  if (bvh->frame_count > 0 && !bvh->joints.empty()) {
    const auto frame = bvh->frame(bvh->frame_count - 1);
    (void)bvh_local_rotation(*bvh, bvh->joints.size() - 1, frame);
    (void)bvh_local_translation(*bvh, bvh->joints.size() - 1, frame);
  }
  return 0;
}
