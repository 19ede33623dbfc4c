// SPDX-License-Identifier: MIT
#pragma once
// Codec v3 (docs/format/v3.md): groups of up to 8 v2 frames, LZFG-compressed;
// one group per access unit, the window reset for every group.
#include <memory>

#include "signts/codec/codec.hpp"

namespace signts::codec::v3 {

inline constexpr std::uint8_t kFramesPerGroup = 8;

core::Result<std::unique_ptr<Encoder>> make_encoder(StreamHeader header, const Clip& clip,
                                                    const EncoderConfig& config);
/// Errors: BadValue (frames_per_au != 8), and the v2 table errors.
core::Result<std::unique_ptr<Decoder>> make_decoder(const StreamHeader& header);

}  // namespace signts::codec::v3
