// SPDX-License-Identifier: MIT
// The --kbps mode of v4 (docs/format/v4.md §8.3, informative): the tolerance
// is searched so that the whole stream, repeated headers included, fits the
// target. It needs the whole clip (an offline encoder); the result is an
// ordinary error-bounded stream whose header records both numbers.
#include <cmath>

#include "signts/codec/codec.hpp"

namespace signts::codec {
namespace {

core::Result<double> stream_kbps(const Clip& clip, const EncoderConfig& config) {
  EncoderConfig c = config;
  c.target_kbps = 0;  // one plain encode
  SIGNTS_ASSIGN_OR_RETURN(auto enc, create_encoder(clip, c));
  EncodedStream s;
  s.header = enc->header();
  for (std::size_t i = 0; i < clip.frames.size(); ++i) {
    enc->encode(clip.frames[i], s.units);
    s.first_frame.push_back(i);
  }
  const double seconds = static_cast<double>(std::max<std::size_t>(1, clip.frames.size())) / clip.rate.fps();
  return static_cast<double>(stream_payload_bytes(s, header_interval_frames(s.header))) * 8 / seconds / 1000;
}

}  // namespace

core::Result<EncoderConfig> resolve_rate_target(const Clip& clip, const EncoderConfig& config) {
  if (config.codec != CodecId::V4 || config.target_kbps <= 0) return config;
  SIGNTS_RETURN_IF_ERROR(config.validate());
  // Bisection over log(tolerance) between 1 um and 65 mm: 16 steps give the
  // tolerance to about 2 %. The rate falls as the tolerance grows.
  double lo = std::log(0.001), hi = std::log(65.0);
  EncoderConfig c = config;
  c.max_error_mm = 65.0f;
  SIGNTS_ASSIGN_OR_RETURN(const double coarsest, stream_kbps(clip, c));
  if (coarsest > config.target_kbps) return c;  // the target cannot be met: the coarsest tolerance
  for (int i = 0; i < 16; ++i) {
    const double mid = 0.5 * (lo + hi);
    c.max_error_mm = static_cast<float>(std::exp(mid));
    SIGNTS_ASSIGN_OR_RETURN(const double kbps, stream_kbps(clip, c));
    if (kbps <= config.target_kbps)
      hi = mid;
    else
      lo = mid;
  }
  c.max_error_mm = static_cast<float>(std::exp(hi));
  return c;
}

}  // namespace signts::codec
