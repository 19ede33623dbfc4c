// SPDX-License-Identifier: MIT
#pragma once
// LZFG byte compressor of codec v3 (docs/format/v3.md §3), the seed
// document's variant: every token is 16 bits.
//
// READ ME FIRST: token = match_length (4 bits, MSB first) then 12 bits.
//   match_length 1..15: a match; the 12 bits are distance - 1, so distance is
//     1..4096 bytes BACK from the next output byte (a backwards distance, not a
//     ring-buffer index). distance < length is legal: the copy is byte by byte.
//   match_length 0: a literal; 4 reserved bits ('0000', ignored on reading),
//     then the literal byte.
// The window is the current input only: it starts empty, so a match can never
// reach before the first byte (v3 resets it for every group of frames).
// The encoder emits matches of 3..15 bytes and finds the smallest number of
// tokens (optimal parse over hash-chain matches); decoders accept lengths 1..15.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "signts/core/bytes.hpp"
#include "signts/core/result.hpp"

namespace signts::codec::v3 {

inline constexpr std::size_t kWindowSize = 4096;
inline constexpr std::size_t kMinMatch = 3;
inline constexpr std::size_t kMaxMatch = 15;
inline constexpr std::size_t kTokenBytes = 2;

/// Compressor with reusable work arrays (one per encoder; not thread-safe).
class LzfgCompressor {
 public:
  /// Appends the tokens of `in` to `out`. Deterministic; O(n * chain depth).
  void compress(core::ByteSpan in, std::vector<std::uint8_t>& out);

 private:
  void find_matches(core::ByteSpan in);
  void plan_tokens(std::size_t n);
  std::vector<std::int32_t> head_;    // per hash: last position, -1 if none
  std::vector<std::int32_t> prev_;    // per position: previous position with the same hash
  std::vector<std::uint8_t> length_;  // per position: longest match (0 if < kMinMatch)
  std::vector<std::uint16_t> distance_;
  std::vector<std::uint32_t> cost_;  // tokens needed from position i to the end
  std::vector<std::uint8_t> step_;   // chosen token length at i (1 = literal)
};

/// Decodes `tokens` into exactly `size` bytes, replacing `out`. Never writes
/// more than `size` bytes. Errors (offsets within `tokens`): BadMatch (a match
/// reaches before the first byte or runs past `size`), BadCount (a literal
/// past `size`), Truncated (odd trailing byte, or tokens end before `size`).
core::Result<void> lzfg_decompress(core::ByteSpan tokens, std::size_t size, std::vector<std::uint8_t>& out);

/// Offset in `tokens` of the token that produced output byte `raw_offset`
/// (tokens.size() if none did): maps errors in decompressed data to the input.
std::size_t lzfg_token_offset(core::ByteSpan tokens, std::size_t raw_offset);

}  // namespace signts::codec::v3
