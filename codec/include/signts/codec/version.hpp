// SPDX-License-Identifier: MIT
#pragma once
#include <cstdint>

namespace signts::codec {
inline constexpr const char* kVersionString = "0.1.0";
/// Version of the stream format (docs/format/stream.md), written in every stream header.
inline constexpr std::uint8_t kStreamFormatVersion = 1;
/// Version of the BAF text format (docs/format/baf.md), written on its first line.
inline constexpr std::uint8_t kBafFormatVersion = 1;
}  // namespace signts::codec
