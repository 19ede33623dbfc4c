// SPDX-License-Identifier: MIT
#include "text_tokens.hpp"

#include <charconv>
#include <cmath>

namespace signts::import::detail {
namespace {

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

}  // namespace

void Tokenizer::advance() {
  if (text_[pos_] == '\n') {
    ++line_;
    col_ = 1;
  } else {
    ++col_;
  }
  ++pos_;
}

void Tokenizer::skip_blanks(bool cross_lines) {
  while (pos_ < text_.size() && (is_blank(text_[pos_]) || (cross_lines && text_[pos_] == '\n'))) advance();
}

Token Tokenizer::next() {
  skip_blanks(true);
  Token t{{}, line_, col_};
  const std::size_t start = pos_;
  while (pos_ < text_.size() && !is_blank(text_[pos_]) && text_[pos_] != '\n') advance();
  t.text = text_.substr(start, pos_ - start);
  return t;
}

Token Tokenizer::next_on_line() {
  skip_blanks(false);
  if (pos_ >= text_.size() || text_[pos_] == '\n') return Token{{}, line_, col_};
  return next();
}

void Tokenizer::skip_line() {
  while (pos_ < text_.size() && text_[pos_] != '\n') advance();
  if (pos_ < text_.size()) advance();
}

Token Tokenizer::peek() {
  Tokenizer copy = *this;
  return copy.next();
}

Token Tokenizer::peek_on_line() {
  Tokenizer copy = *this;
  return copy.next_on_line();
}

Token Tokenizer::next_quoted_on_line(bool& closed) {
  closed = true;
  skip_blanks(false);
  if (pos_ >= text_.size() || text_[pos_] != '"') return next_on_line();
  Token t{{}, line_, col_};
  advance();
  const std::size_t start = pos_;
  while (pos_ < text_.size() && text_[pos_] != '"' && text_[pos_] != '\n') advance();
  t.text = text_.substr(start, pos_ - start);
  closed = pos_ < text_.size() && text_[pos_] == '"';
  if (closed) advance();
  return t;
}

bool Tokenizer::at_end() { return peek().at_end(); }

bool parse_number(std::string_view s, double& out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty() || s.size() > 64) return false;
  const char first = s.front() == '-' && s.size() > 1 ? s[1] : s.front();
  if (!(first == '.' || (first >= '0' && first <= '9'))) return false;  // rejects "nan", "inf"
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && ptr == s.data() + s.size() && std::isfinite(out);
}

bool parse_count(std::string_view s, std::uint64_t max, std::uint64_t& out) {
  if (s.empty() || s.size() > 20) return false;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && ptr == s.data() + s.size() && out <= max;
}

core::Error error_at(core::ErrorCode code, const Token& t, std::string detail) {
  return core::Error(code, std::move(detail), core::Location::at_line(t.line, t.column));
}

std::string quoted(const Token& t) {
  if (t.at_end()) return "end of file";
  std::string s(t.text.substr(0, 40));
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
  return "'" + s + (t.text.size() > 40 ? "...'" : "'");
}

}  // namespace signts::import::detail
