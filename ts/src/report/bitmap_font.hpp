// SPDX-License-Identifier: MIT
#pragma once
// A 5x7 bitmap font for chart labels: digits, upper-case letters (lower case
// is drawn as upper case) and a few signs. Each glyph is 7 rows of 5 bits,
// bit 4 = leftmost pixel. Unknown characters draw as a blank.
#include <array>
#include <cstdint>

namespace signts::ts::detail {

inline constexpr int kGlyphWidth = 5;
inline constexpr int kGlyphHeight = 7;
inline constexpr int kGlyphAdvance = 6;

/// Rows of the glyph for `c`.
const std::array<std::uint8_t, 7>& glyph(char c);

}  // namespace signts::ts::detail
