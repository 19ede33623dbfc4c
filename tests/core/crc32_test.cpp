// SPDX-License-Identifier: MIT
#include "signts/core/crc32.hpp"

#include <gtest/gtest.h>

#include <string_view>

using namespace signts::core;

TEST(Crc32Mpeg2, MatchesCatalogueCheckValue) {
  // CRC-32/MPEG-2 check value for "123456789" (reveng catalogue): 0x0376E6E7.
  const std::string_view s = "123456789";
  EXPECT_EQ(crc32_mpeg2({reinterpret_cast<const std::uint8_t*>(s.data()), s.size()}), 0x0376E6E7u);
}

TEST(Crc32Mpeg2, SectionWithItsCrcAppendedChecksToZero) {
  // A real PAT section (program 1 -> PMT PID 0x1000), CRC included.
  const std::uint8_t pat[] = {0x00, 0xB0, 0x0D, 0x00, 0x01, 0xC1, 0x00, 0x00,
                              0x00, 0x01, 0xF0, 0x00, 0x2A, 0xB1, 0x04, 0xB2};
  EXPECT_EQ(crc32_mpeg2(pat), 0u);
}
