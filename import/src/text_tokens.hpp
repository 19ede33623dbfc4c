// SPDX-License-Identifier: MIT
#pragma once
// Whitespace tokenizer with 1-based line:column positions, for text formats
// (BVH, mapping files). Never reads past the view.
#include <cstdint>
#include <string>
#include <string_view>

#include "signts/core/error.hpp"

namespace signts::import::detail {

struct Token {
  std::string_view text;  ///< empty at end of input
  std::uint32_t line = 0;
  std::uint32_t column = 0;
  bool at_end() const { return text.empty(); }
};

class Tokenizer {
 public:
  explicit Tokenizer(std::string_view text) : text_(text) {}
  /// Next token, crossing line ends. Empty token (with the end position) at the end.
  Token next();
  /// Next token on the current line only; empty when the line ends.
  Token next_on_line();
  /// Skips the rest of the current line (including its newline).
  void skip_line();
  Token peek();
  /// Next token on the current line, without consuming it.
  Token peek_on_line();
  /// A double-quoted string on the current line ("a b c", no escapes), without
  /// the quotes; a plain token otherwise. `closed` is false when the closing
  /// quote is missing.
  Token next_quoted_on_line(bool& closed);
  bool at_end();
  std::uint32_t line() const { return line_; }
  std::uint32_t column() const { return col_; }

 private:
  void skip_blanks(bool cross_lines);
  void advance();
  std::string_view text_;
  std::size_t pos_ = 0;
  std::uint32_t line_ = 1;
  std::uint32_t col_ = 1;
};

/// Parses a finite decimal number (optional sign, fraction, exponent).
bool parse_number(std::string_view s, double& out);
/// Parses a non-negative decimal integer up to `max`.
bool parse_count(std::string_view s, std::uint64_t max, std::uint64_t& out);

/// Error at a token's position.
core::Error error_at(core::ErrorCode code, const Token& t, std::string detail);
/// Shows a token in a message: 'abc' (cut at 40 characters), or "end of file".
std::string quoted(const Token& t);

}  // namespace signts::import::detail
