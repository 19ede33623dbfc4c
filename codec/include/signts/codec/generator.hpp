// SPDX-License-Identifier: MIT
#pragma once
// Deterministic signing-like motion for tests and the demo: the arms move
// the hands through signing space in front of the chest, the hands change
// between handshapes (every finger joint bends), the wrists turn, the head
// nods, and the face points move (mouth, brows, blinks). Identical options
// give bit-identical clips on every platform (no std:: distributions).
#include <cstdint>

#include "signts/codec/clip.hpp"

namespace signts::codec {

struct GeneratorOptions {
  double seconds = 10;
  FrameRate rate{25, 1};
  std::uint32_t seed = 1;
};

Clip generate_motion(const GeneratorOptions& options);

}  // namespace signts::codec
