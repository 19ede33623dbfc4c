// SPDX-License-Identifier: MIT
#pragma once
#include <cstdint>

namespace signts::codec {
/// The signts version, "MAJOR.MINOR.PATCH": project() in the top-level CMakeLists.txt.
const char* version_string();
/// Version of the stream format (docs/format/stream.md), written in every stream header.
inline constexpr std::uint8_t kStreamFormatVersion = 1;
/// Version of the BAF text format (docs/format/baf.md), written on its first line.
inline constexpr std::uint8_t kBafFormatVersion = 1;
}  // namespace signts::codec
