// SPDX-License-Identifier: MIT
#pragma once
// What every fuzz target shares (docs/design/fuzzing.md). A target is one
// LLVMFuzzerTestOneInput(); the same source links either with libFuzzer
// (clang, -fsanitize=fuzzer) or with regression_main.cpp (any compiler, ctest).
//
// FUZZ_CHECK states a property of a successful parse. A failed check aborts,
// which libFuzzer reports as a crash and the replay test as a failure.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

#define FUZZ_CHECK(cond)                                                                    \
  do {                                                                                      \
    if (!(cond)) {                                                                          \
      std::fprintf(stderr, "%s:%d: fuzz property failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                         \
    }                                                                                       \
  } while (false)

namespace signts::fuzz {

inline std::span<const std::uint8_t> bytes(const std::uint8_t* data, std::size_t size) {
  return {data, size};
}
inline std::string_view text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

}  // namespace signts::fuzz
