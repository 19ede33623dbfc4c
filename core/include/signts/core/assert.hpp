// SPDX-License-Identifier: MIT
#pragma once
// SIGNTS_ASSERT is for bugs in our own code only, never for input data
// (docs/design/error-handling.md). It aborts with file:line in every build
// type except when SIGNTS_DISABLE_ASSERTS is defined.
#include <cstdio>
#include <cstdlib>

namespace signts::core {
[[noreturn]] inline void assert_fail(const char* cond, const char* msg, const char* file, int line) {
  std::fprintf(stderr, "%s:%d: assertion failed: %s (%s)\n", file, line, cond, msg);
  std::abort();
}
}  // namespace signts::core

#ifdef SIGNTS_DISABLE_ASSERTS
#define SIGNTS_ASSERT(cond, msg) ((void)0)
#else
#define SIGNTS_ASSERT(cond, msg) \
  ((cond) ? (void)0 : ::signts::core::assert_fail(#cond, msg, __FILE__, __LINE__))
#endif
