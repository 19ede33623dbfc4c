// SPDX-License-Identifier: MIT
#pragma once
// What a stream leaves out of the clip it was encoded from, one line each (no
// file name): `signts encode` and `eval` print them, the Python module's
// encode() gives them as warnings.
#include <string>
#include <vector>

#include "signts/codec/clip.hpp"
#include "signts/codec/codec.hpp"
#include "signts/codec/stream.hpp"

namespace signts::codec {

/// A v4 stream header over the 200 bytes of a skeleton close to the default
/// (docs/format/v4.md §1: a rig of other proportions is sent bone by bone,
/// up to 1 281 bytes, before every key frame): the warning to give, or empty.
std::string header_size_warning(const StreamHeader& header);
/// What the stream of `header` leaves out of `clip`, one warning each (empty:
/// nothing): frame bone lengths other than the skeleton's (every codec carries
/// the skeleton's lengths), a root that moves under v1-v3 (they carry no root
/// position), and for v4 positions past the limits its decoder accepts (the
/// encoder aims at the limit: a root beyond 1 km, a face point beyond 10 m).
std::vector<std::string> clip_warnings(const Clip& clip, const StreamHeader& header);
/// A v4 `--kbps` target that the stream misses (even the coarsest tolerance,
/// 65 mm, gives more): the warning to give, or empty. `kbps` is the stream's
/// mean rate with its headers, as the target counts it.
std::string rate_target_missed(const EncoderConfig& requested, const StreamHeader& header, double kbps);

}  // namespace signts::codec
