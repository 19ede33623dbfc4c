// SPDX-License-Identifier: MIT
// v2 statistics ("the look-up table of standard deviations", seed document,
// Post-Filtering), the component table derived from them, and the summary
// shown by `signts info`.
#include <cmath>
#include <cstdio>
#include <string>

#include "signts/codec/quantize.hpp"
#include "signts/codec/v2_tables.hpp"
#include "v1/v1_frame.hpp"
#include "v2_frame.hpp"

namespace signts::codec {
namespace {
using core::Error;
using core::ErrorCode;

std::uint16_t code_of(double value, std::size_t bone) {
  return static_cast<std::uint16_t>(quantize_quat_component(static_cast<float>(value), v1::quat_bits(bone)));
}

}  // namespace

V2StatisticsBuilder::V2StatisticsBuilder(const Skeleton& skeleton) {
  SIGNTS_ASSERT(skeleton.rest.size() == kBoneCount, "v2 statistics need the 78-bone skeleton");
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    const auto q = v2::component_values(skeleton.rest[b]);
    for (std::size_t c = 0; c < 4; ++c) rest_code_[b][c] = code_of(q[c], b);
  }
}

void V2StatisticsBuilder::add(const Frame& frame) {
  SIGNTS_ASSERT(frame.bones.size() == kBoneCount, "v2 statistics need 78-bone frames");
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    const auto q = v2::component_values(frame.bones[b]);
    for (std::size_t c = 0; c < 4; ++c) {
      sum_[b][c] += q[c];
      sum_sq_[b][c] += static_cast<double>(q[c]) * q[c];
    }
    ++count_[b];
  }
  ++frames_;
}

void V2StatisticsBuilder::add(const Clip& clip) {
  for (const Frame& f : clip.frames) add(f);
}

V2Statistics V2StatisticsBuilder::finish(DefaultSource defaults) const {
  V2Statistics s;
  s.defaults = defaults;
  s.frames = frames_;
  for (std::size_t b = 0; b < kBoneCount; ++b)
    for (std::size_t c = 0; c < 4; ++c) {
      const double n = count_[b];
      const double mean = n > 0 ? sum_[b][c] / n : 0.0;
      const double var = n > 0 ? sum_sq_[b][c] / n - mean * mean : 0.0;
      s.stddev[b][c] = static_cast<float>(std::sqrt(std::max(0.0, var)));
      const bool use_mean = defaults == DefaultSource::Mean && n > 0;
      s.default_code[b][c] = use_mean ? code_of(mean, b) : rest_code_[b][c];
    }
  return s;
}

V2Statistics train_statistics(const std::vector<Clip>& clips, DefaultSource defaults) {
  V2StatisticsBuilder builder(clips.empty() ? Skeleton::standard() : clips.front().skeleton);
  for (const Clip& c : clips) builder.add(c);
  return builder.finish(defaults);
}

V2ComponentTable derive_components(const V2Statistics& stats, float stddev_threshold) {
  V2ComponentTable t;
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    const auto zero = static_cast<std::uint16_t>(quat_scale(v1::quat_bits(b)));
    for (std::size_t c = 0; c < 4; ++c) {
      t.transmitted[b][c] = stats.stddev[b][c] >= stddev_threshold;
      t.default_code[b][c] = t.transmitted[b][c] ? zero : stats.default_code[b][c];  // normal form, §4.2
    }
    bool all_zero = true;  // a bone that would decode to the zero quaternion: send its w instead
    for (std::size_t c = 0; c < 4; ++c)
      all_zero = all_zero && !t.transmitted[b][c] && t.default_code[b][c] == zero;
    if (all_zero) t.transmitted[b][3] = true;
  }
  return t;
}

core::Result<V2TablesSummary> summarize_tables(const StreamHeader& header) {
  const CodecTable* params = header.table(kTableV2Parameters);
  const CodecTable* comps = header.table(kTableV2Components);
  if (!params || !comps)
    return Error(ErrorCode::NotFound, "stream header has no v2_parameters or v2_components table");
  V2TablesSummary s;
  s.trained = (header.flags & kHeaderTablesTrained) != 0;
  SIGNTS_ASSIGN_OR_RETURN(s.parameters, parse_v2_parameters(*params));
  SIGNTS_ASSIGN_OR_RETURN(const V2ComponentTable t, parse_v2_components(*comps));
  for (std::size_t g = 0; g < kGroupCount; ++g) {
    s.transmitted[g] = t.transmitted_count(static_cast<Group>(g));
    s.components[g] = 4 * group_range(static_cast<Group>(g)).count;
  }
  return s;
}

}  // namespace signts::codec
