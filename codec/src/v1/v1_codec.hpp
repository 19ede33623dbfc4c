// SPDX-License-Identifier: MIT
#pragma once
#include <memory>

#include "signts/codec/codec.hpp"

namespace signts::codec::v1 {
std::unique_ptr<Encoder> make_encoder(StreamHeader header);
std::unique_ptr<Decoder> make_decoder(const StreamHeader& header);
}  // namespace signts::codec::v1
