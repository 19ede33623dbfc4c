// SPDX-License-Identifier: MIT
// LZFG tokens (docs/format/v3.md §3): hash-chain match finder, optimal parse
// (fewest tokens), and the bounded decoder.
#include "lzfg.hpp"

#include <algorithm>
#include <string>

namespace signts::codec::v3 {
namespace {
using core::Error;
using core::ErrorCode;
using core::Location;

inline constexpr unsigned kHashBits = 12;
inline constexpr std::size_t kMaxChain = 256;  // candidates tried per position (bounds the worst case)

std::uint32_t hash3(core::ByteSpan in, std::size_t i) {
  const std::uint32_t v = (std::uint32_t{in[i]} << 16) | (std::uint32_t{in[i + 1]} << 8) | in[i + 2];
  return (v * 2654435761u) >> (32 - kHashBits);
}

std::size_t common_length(core::ByteSpan in, std::size_t from, std::size_t at, std::size_t limit) {
  std::size_t n = 0;
  while (n < limit && in[from + n] == in[at + n]) ++n;  // from < at: overlapping copies are legal
  return n;
}

// lzfg_token() {                                docs/format/v3.md §3
//   match_length                 4     // 0: literal, 1..15: match
//   if (match_length == 0) {
//     reserved                   4     // '0000'
//     literal_byte               8
//   } else
//     match_distance_minus1      12    // distance 1..4096 back from the next output byte
// }
void write_literal(std::vector<std::uint8_t>& out, std::uint8_t byte) {
  out.push_back(0x00);
  out.push_back(byte);
}

void write_match(std::vector<std::uint8_t>& out, std::size_t length, std::size_t distance) {
  const auto token = static_cast<std::uint16_t>((length << 12) | (distance - 1));
  core::put_u16(out, token);
}
}  // namespace

void LzfgCompressor::find_matches(core::ByteSpan in) {
  const std::size_t n = in.size();
  head_.assign(std::size_t{1} << kHashBits, -1);
  prev_.resize(n);
  length_.assign(n, 0);
  distance_.assign(n, 0);
  for (std::size_t i = 0; i + kMinMatch <= n; ++i) {
    const std::uint32_t h = hash3(in, i);
    const std::size_t limit = std::min(kMaxMatch, n - i);
    std::size_t best = 0, best_distance = 0, depth = 0;
    for (std::int32_t cand = head_[h];
         cand >= 0 && i - static_cast<std::size_t>(cand) <= kWindowSize && depth < kMaxChain;
         cand = prev_[static_cast<std::size_t>(cand)], ++depth) {
      const std::size_t len = common_length(in, static_cast<std::size_t>(cand), i, limit);
      if (len > best) {  // nearest candidate wins ties: chains run from the nearest back
        best = len;
        best_distance = i - static_cast<std::size_t>(cand);
        if (len == limit) break;
      }
    }
    if (best >= kMinMatch) {
      length_[i] = static_cast<std::uint8_t>(best);
      distance_[i] = static_cast<std::uint16_t>(best_distance);
    }
    prev_[i] = head_[h];
    head_[h] = static_cast<std::int32_t>(i);
  }
}

// Every token costs 16 bits, so the best parse uses the fewest tokens. Any
// prefix (>= 3 bytes) of the longest match at i is a match at the same
// distance, so cost(i) = 1 + min(cost(i + 1), cost(i + l) for 3 <= l <= length(i)).
void LzfgCompressor::plan_tokens(std::size_t n) {
  cost_.assign(n + 1, 0);
  step_.assign(n, 1);
  for (std::size_t i = n; i-- > 0;) {
    std::uint32_t best = cost_[i + 1] + 1;
    std::uint8_t step = 1;
    for (std::size_t l = length_[i]; l >= kMinMatch; --l)
      if (cost_[i + l] + 1 < best) {
        best = cost_[i + l] + 1;
        step = static_cast<std::uint8_t>(l);
      }
    cost_[i] = best;
    step_[i] = step;
  }
}

void LzfgCompressor::compress(core::ByteSpan in, std::vector<std::uint8_t>& out) {
  find_matches(in);
  plan_tokens(in.size());
  out.reserve(out.size() + 2 * cost_[0]);
  for (std::size_t i = 0; i < in.size(); i += step_[i]) {
    if (step_[i] == 1)
      write_literal(out, in[i]);
    else
      write_match(out, step_[i], distance_[i]);
  }
}

core::Result<void> lzfg_decompress(core::ByteSpan tokens, std::size_t size, std::vector<std::uint8_t>& out) {
  out.clear();
  out.reserve(size);
  std::size_t pos = 0;
  for (; pos + kTokenBytes <= tokens.size(); pos += kTokenBytes) {
    const std::size_t length = tokens[pos] >> 4;
    if (length == 0) {
      if (out.size() >= size)
        return Error(ErrorCode::BadCount, "literal past the end of the group", Location::at_byte(pos));
      out.push_back(tokens[pos + 1]);
      continue;
    }
    const std::size_t distance = (((std::size_t{tokens[pos]} & 0x0F) << 8) | tokens[pos + 1]) + 1;
    if (distance > out.size())
      return Error(ErrorCode::BadMatch,
                   "match distance " + std::to_string(distance) + " reaches before the start of the group (" +
                       std::to_string(out.size()) + " bytes decoded)",
                   Location::at_byte(pos));
    if (length > size - out.size())
      return Error(ErrorCode::BadMatch,
                   "match of " + std::to_string(length) + " bytes runs past the end of the group",
                   Location::at_byte(pos));
    const std::size_t from = out.size() - distance;
    for (std::size_t k = 0; k < length; ++k) out.push_back(out[from + k]);
  }
  if (pos != tokens.size()) return Error(ErrorCode::Truncated, "token cut short", Location::at_byte(pos));
  if (out.size() != size)
    return Error(ErrorCode::Truncated,
                 "tokens end after " + std::to_string(out.size()) + " of " + std::to_string(size) + " bytes",
                 Location::at_byte(pos));
  return {};
}

std::size_t lzfg_token_offset(core::ByteSpan tokens, std::size_t raw_offset) {
  std::size_t produced = 0;
  for (std::size_t pos = 0; pos + kTokenBytes <= tokens.size(); pos += kTokenBytes) {
    const std::size_t length = tokens[pos] >> 4;
    produced += length == 0 ? 1 : length;
    if (produced > raw_offset) return pos;
  }
  return tokens.size();
}

}  // namespace signts::codec::v3
