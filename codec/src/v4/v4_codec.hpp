// SPDX-License-Identifier: MIT
#pragma once
// Codec v4 (docs/format/v4.md): causal, error-bounded temporal prediction with
// an adaptive binary range coder; one frame per access unit, a key frame every
// key_interval frames, the stream header repeated before each key frame.
#include <memory>

#include "signts/codec/codec.hpp"
#include "signts/codec/v4_params.hpp"

namespace signts::codec::v4 {

/// The v4 parameters an encoder config asks for (tolerance, key interval at `rate`).
V4Parameters parameters_for(const EncoderConfig& config, FrameRate rate);
core::Result<std::unique_ptr<Encoder>> make_encoder(StreamHeader header, const EncoderConfig& config);
/// Errors: BadValue (frames_per_au != 1), the v4_parameters errors.
core::Result<std::unique_ptr<Decoder>> make_decoder(const StreamHeader& header);

}  // namespace signts::codec::v4
