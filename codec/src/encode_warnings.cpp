// SPDX-License-Identifier: MIT
// What a stream leaves out of the clip it was encoded from, said by `signts
// encode`, `signts eval` and the Python module's encode() alike.
#include "signts/codec/encode_warnings.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>

#include "signts/codec/v4_params.hpp"

namespace signts::codec {

std::string header_size_warning(const StreamHeader& header) {
  const auto p = v4_parameters(header);
  if (!p) return {};
  const std::size_t bytes = write_stream_header(header).size();
  if (bytes <= 200) return {};
  const double fps = header.rate.fps(), key = p->key_interval;
  char line[256];
  std::snprintf(
      line, sizeof line,
      "the skeleton's lengths and joint positions differ from signts' default: the v4 stream header "
      "is %zu bytes (over 200), sent before every key frame: %.2f kbit/s of the rate",
      bytes, static_cast<double>(bytes) * 8 * fps / key / 1000);
  return line;
}

std::vector<std::string> clip_warnings(const Clip& clip, const StreamHeader& header) {
  std::vector<std::string> out;
  const auto& bones = clip.skeleton.bones;
  double worst_length = 0, root_moves = 0, far = 0;
  std::size_t length_bone = 0, length_frame = 0, far_bone = 0, far_frame = 0;
  const bool v4 = header.codec == CodecId::V4;
  for (std::size_t f = 0; f < clip.frames.size(); ++f)
    for (std::size_t b = 0; b < kBoneCount; ++b) {
      const Bone& bone = clip.frames[f].bones[b];
      if (const double d = std::fabs(bone.length - header.lengths[b]); d > worst_length) {
        worst_length = d;
        length_bone = b;
        length_frame = f;
      }
      if (b == 0) root_moves = std::max<double>(root_moves, glm::length(bone.position - header.positions[0]));
      if (v4 && (b == 0 || (b >= kBodyBones && b < kBodyBones + kFaceBones)))
        for (int k = 0; k < 3; ++k)
          if (const double over = std::fabs(bone.position[k]) - (b == 0 ? 1.0e6 : 1.0e4); over > far) {
            far = over;
            far_bone = b;
            far_frame = f;
          }
    }
  char line[320];
  if (worst_length > 0.5) {
    std::snprintf(
        line, sizeof line,
        "frame bone lengths differ from the skeleton's by up to %.1f mm (%s, frame %zu): every codec "
        "carries the skeleton's lengths",
        worst_length, bones[length_bone].name.c_str(), length_frame);
    out.push_back(line);
  }
  if (!v4 && root_moves > 1) {
    std::snprintf(
        line, sizeof line,
        "the root moves up to %.0f mm from its rest place, and %s carries no root position: the decoded "
        "signer stays in place (v4 carries it)",
        root_moves, codec_name(header.codec).c_str());
    out.push_back(line);
  }
  if (far > 0) {
    std::snprintf(
        line, sizeof line,
        "%s lies %.0f mm past what a v4 stream carries (%s) in frame %zu: the decoder shows it at the "
        "limit",
        bones[far_bone].name.c_str(), far, far_bone == 0 ? "1 km from the origin" : "10 m from the head",
        far_frame);
    out.push_back(line);
  }
  return out;
}

std::string rate_target_missed(const EncoderConfig& requested, const StreamHeader& header, double kbps) {
  if (requested.codec != CodecId::V4 || requested.target_kbps <= 0) return {};
  // The target is met to the rounding of the reports (3 decimals).
  if (kbps <= static_cast<double>(requested.target_kbps) + 5e-4) return {};
  char line[256];
  const auto p = v4_parameters(header);
  std::snprintf(
      line, sizeof line,
      "--kbps %g cannot be met: the coarsest tolerance, %.3g mm, gives %.3f kbit/s (headers included)",
      static_cast<double>(requested.target_kbps), p ? static_cast<double>(p->max_error_mm()) : 65.0, kbps);
  return line;
}

}  // namespace signts::codec
