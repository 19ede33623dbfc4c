// SPDX-License-Identifier: MIT
#pragma once
// What every fuzz target shares (docs/design/fuzzing.md). A target is one
// LLVMFuzzerTestOneInput(); the same source links either with libFuzzer
// (clang, -fsanitize=fuzzer) or with regression_main.cpp (any compiler, ctest).
//
// FUZZ_CHECK states a property of a successful parse. A failed check aborts,
// which libFuzzer reports as a crash and the replay test as a failure.
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string>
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

/// The input as a file (an anonymous memory file, no disk), for targets that
/// read it through FileSource and its read-ahead thread. path() is empty
/// when it could not be made (then skip the file half of the target).
class MemFile {
 public:
  explicit MemFile(std::span<const std::uint8_t> data) : fd_(::memfd_create("signts-fuzz", 0)) {
    std::size_t put = 0;
    while (fd_ >= 0 && put < data.size()) {
      const ssize_t n = ::write(fd_, data.data() + put, data.size() - put);
      if (n <= 0) break;
      put += static_cast<std::size_t>(n);
    }
    ok_ = fd_ >= 0 && put == data.size();
  }
  ~MemFile() {
    if (fd_ >= 0) ::close(fd_);
  }
  MemFile(const MemFile&) = delete;
  MemFile& operator=(const MemFile&) = delete;
  std::string path() const { return ok_ ? "/proc/self/fd/" + std::to_string(fd_) : std::string(); }

 private:
  int fd_;
  bool ok_ = false;
};

/// Read-ahead blocks of a few hundred bytes, from the input's size: records,
/// carries and resyncs cross block ends.
inline std::size_t tiny_block(std::size_t size) { return 188 * (1 + size % 5) + size % 7; }

}  // namespace signts::fuzz
