// SPDX-License-Identifier: MIT
#pragma once
// Result<T>: a value or an Error, close to std::expected so it can become an
// alias once the toolchain offers it. The library API throws nothing of its own.
#include <optional>
#include <utility>
#include <variant>

#include "signts/core/assert.hpp"
#include "signts/core/error.hpp"

namespace signts::core {

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::in_place_index<0>, std::move(value)) {}      // NOLINT: implicit by design
  Result(Error error) : v_(std::in_place_index<1>, std::move(error)) {}  // NOLINT

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & {
    SIGNTS_ASSERT(ok(), "value() on error Result");
    return std::get<0>(v_);
  }
  const T& value() const& {
    SIGNTS_ASSERT(ok(), "value() on error Result");
    return std::get<0>(v_);
  }
  T&& value() && {
    SIGNTS_ASSERT(ok(), "value() on error Result");
    return std::get<0>(std::move(v_));
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  const Error& error() const {
    SIGNTS_ASSERT(!ok(), "error() on ok Result");
    return std::get<1>(v_);
  }
  Error& error() {
    SIGNTS_ASSERT(!ok(), "error() on ok Result");
    return std::get<1>(v_);
  }

 private:
  std::variant<T, Error> v_;
};

template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : e_(std::move(error)) {}  // NOLINT
  bool ok() const { return !e_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Error& error() const {
    SIGNTS_ASSERT(!ok(), "error() on ok Result");
    return *e_;
  }
  Error& error() {
    SIGNTS_ASSERT(!ok(), "error() on ok Result");
    return *e_;
  }

 private:
  std::optional<Error> e_;
};

inline Result<void> ok_result() { return {}; }

}  // namespace signts::core

#define SIGNTS_CONCAT_INNER(a, b) a##b
#define SIGNTS_CONCAT(a, b) SIGNTS_CONCAT_INNER(a, b)

/// Returns the error of `expr` (a Result) from the enclosing function.
#define SIGNTS_RETURN_IF_ERROR(expr)                          \
  do {                                                        \
    auto signts_r_ = (expr);                                  \
    if (!signts_r_.ok()) return std::move(signts_r_.error()); \
  } while (0)

/// `lhs = value of expr`, or returns its error.
#define SIGNTS_ASSIGN_OR_RETURN(lhs, expr) \
  SIGNTS_ASSIGN_OR_RETURN_IMPL(SIGNTS_CONCAT(signts_r_, __LINE__), lhs, expr)
#define SIGNTS_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                                 \
  if (!tmp.ok()) return std::move(tmp.error());      \
  lhs = std::move(tmp).value()
