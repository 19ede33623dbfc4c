// SPDX-License-Identifier: MIT
// LZFG tokens (docs/format/v3.md §3): exact round trips, inline token
// vectors, optimal parse, and malformed token streams.
#include <gtest/gtest.h>

#include <string>

#include "v3/lzfg.hpp"

namespace signts::codec::v3 {
namespace {
using core::ErrorCode;
using Bytes = std::vector<std::uint8_t>;

Bytes compress(const Bytes& in) {
  LzfgCompressor lz;
  Bytes out;
  lz.compress(in, out);
  return out;
}

Bytes decompress_ok(const Bytes& tokens, std::size_t size) {
  Bytes out;
  auto r = lzfg_decompress(tokens, size, out);
  EXPECT_TRUE(r) << r.error().message();
  return out;
}

std::uint32_t g_state = 2463534242u;
std::uint8_t next_byte() {
  g_state ^= g_state << 13;
  g_state ^= g_state >> 17;
  g_state ^= g_state << 5;
  return static_cast<std::uint8_t>(g_state >> 24);
}

TEST(Lzfg, TokensAreTheDocumentsSixteenBitLayout) {
  const Bytes in = {'a', 'b', 'c', 'a', 'b', 'c', 'a', 'b', 'c', 'x'};
  const Bytes want = {0x00, 'a',   // literal: length nibble 0, reserved 0000, byte
                      0x00, 'b',   //
                      0x00, 'c',   //
                      0x60, 0x02,  // match: length 6, distance - 1 = 2 (3 back; overlapping copy)
                      0x00, 'x'};
  EXPECT_EQ(compress(in), want);
  EXPECT_EQ(decompress_ok(want, in.size()), in);
}

TEST(Lzfg, RoundTripsRandomBytesExactly) {
  LzfgCompressor lz;  // reused, as an encoder does
  for (std::size_t size : {0u, 1u, 2u, 3u, 17u, 500u, 4096u, 4097u, 6000u}) {
    Bytes in(size);
    for (auto& b : in) b = next_byte();
    Bytes tokens;
    lz.compress(in, tokens);
    EXPECT_EQ(tokens.size() % 2, 0u);
    EXPECT_EQ(decompress_ok(tokens, in.size()), in) << "size " << size;
  }
}

TEST(Lzfg, RoundTripsRepetitiveBytesAndCompressesThem) {
  LzfgCompressor lz;
  for (std::size_t period : {1u, 2u, 3u, 7u, 64u, 300u}) {
    Bytes in(5000);
    Bytes pattern(period);
    for (auto& b : pattern) b = next_byte();
    for (std::size_t i = 0; i < in.size(); ++i) in[i] = pattern[i % period];
    if (period == 64) in[2500] ^= 1;  // one break in the run
    Bytes tokens;
    lz.compress(in, tokens);
    EXPECT_EQ(decompress_ok(tokens, in.size()), in) << "period " << period;
    // At most 2 * period literals to prime the window, then 15 bytes per token.
    EXPECT_LT(tokens.size(), 2 * (2 * period + in.size() / 15 + 8)) << "period " << period;
  }
}

TEST(Lzfg, MatchesNeverReachFartherThanTheWindow) {
  Bytes in(9000);
  for (std::size_t i = 0; i < 4200; ++i) in[i] = next_byte();
  for (std::size_t i = 4200; i < in.size(); ++i) in[i] = in[i - 4200];  // repeats only 4200 back
  const Bytes tokens = compress(in);
  for (std::size_t p = 0; p < tokens.size(); p += 2)
    if (tokens[p] >> 4) {
      EXPECT_LE((((tokens[p] & 0x0F) << 8) | tokens[p + 1]) + 1u, kWindowSize);
    }
  EXPECT_EQ(decompress_ok(tokens, in.size()), in);
}

TEST(Lzfg, ParseUsesTheFewestTokens) {
  // 16 distinct bytes, then the same 16 again: a match carries at most 15, so the
  // repeat needs two tokens (15 + 1 literal, or 13 + 3), never more.
  Bytes in;
  for (char c : std::string("abcdefghijklmnopabcdefghijklmnop")) in.push_back(static_cast<std::uint8_t>(c));
  const Bytes tokens = compress(in);
  EXPECT_EQ(tokens.size(), 2 * (16 + 2));  // 16 literals, then 2 tokens for the 16-byte repeat
}

TEST(Lzfg, DecoderAcceptsShortMatchesAndIgnoresReservedBits) {
  const Bytes tokens = {0x0F, 'a', 0x10, 0x00, 0x20, 0x01};  // literal with reserved 1111; length 1 and 2
  EXPECT_EQ(decompress_ok(tokens, 4), (Bytes{'a', 'a', 'a', 'a'}));
}

struct TokenCase {
  const char* name;
  Bytes tokens;
  std::size_t size;
  ErrorCode code;
  std::size_t offset;
};

TEST(Lzfg, MalformedTokensGiveSpecificErrors) {
  const TokenCase cases[] = {
      {"match before the start", {0x30, 0x00}, 3, ErrorCode::BadMatch, 0},
      {"match reaching back too far", {0x00, 'a', 0x30, 0x01}, 4, ErrorCode::BadMatch, 2},
      {"match past the group end", {0x00, 'a', 0x30, 0x00}, 3, ErrorCode::BadMatch, 2},
      {"literal past the group end", {0x00, 'a', 0x00, 'b'}, 1, ErrorCode::BadCount, 2},
      {"odd trailing byte", {0x00, 'a', 0x00}, 2, ErrorCode::Truncated, 2},
      {"tokens end early", {0x00, 'a'}, 2, ErrorCode::Truncated, 2},
      {"empty tokens, data expected", {}, 1, ErrorCode::Truncated, 0},
  };
  for (const auto& k : cases) {
    Bytes out;
    auto r = lzfg_decompress(k.tokens, k.size, out);
    ASSERT_FALSE(r) << k.name;
    EXPECT_EQ(r.error().code, k.code) << k.name << ": " << r.error().message();
    EXPECT_EQ(r.error().where.byte_offset, k.offset) << k.name;
    EXPECT_LE(out.size(), k.size) << k.name;
  }
}

TEST(Lzfg, RandomTokensNeverWritePastTheBound) {
  std::size_t over = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    Bytes tokens(2 + next_byte() % 64);
    for (auto& b : tokens) b = next_byte();
    const std::size_t size = next_byte() % 200;
    Bytes out;
    auto r = lzfg_decompress(tokens, size, out);
    over += out.size() > size || (r && out.size() != size);
  }
  EXPECT_EQ(over, 0u);
}

TEST(Lzfg, TokenOffsetMapsOutputBytesToTokens) {
  const Bytes tokens = {0x00, 'a', 0x40, 0x00, 0x00, 'b'};  // a, aaaa, b
  EXPECT_EQ(lzfg_token_offset(tokens, 0), 0u);
  EXPECT_EQ(lzfg_token_offset(tokens, 1), 2u);
  EXPECT_EQ(lzfg_token_offset(tokens, 4), 2u);
  EXPECT_EQ(lzfg_token_offset(tokens, 5), 4u);
  EXPECT_EQ(lzfg_token_offset(tokens, 6), tokens.size());
}

}  // namespace
}  // namespace signts::codec::v3
