// SPDX-License-Identifier: MIT
#pragma once
#include <cstdint>
#include <span>

namespace signts::core {

/// CRC-32/MPEG-2 (poly 0x04C11DB7, init 0xFFFFFFFF, no reflection, no final
/// xor), as used by PSI sections (ISO/IEC 13818-1 Annex A) and our stream header.
std::uint32_t crc32_mpeg2(std::span<const std::uint8_t> data, std::uint32_t crc = 0xFFFFFFFFu);

}  // namespace signts::core
