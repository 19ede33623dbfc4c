// SPDX-License-Identifier: MIT
#pragma once
// Large scratch buffers (the mux ring, the packet reader's read buffer) in
// transparent huge pages. A first touch of a 4 KiB page costs a page fault,
// and in a virtual machine a fault costs 5-10 us: the 1 MiB read buffer and
// the 3 MB mux ring, grown by doubling, were 1000 faults and a tenth of a
// 120 MB mux. From kHugeFrom bytes on, the buffer is 2 MiB-aligned and
// madvise(MADV_HUGEPAGE)d (honoured under the common "madvise" THP policy,
// ignored otherwise): one fault per 2 MiB. Smaller buffers (tiny inputs, fuzz
// runs) stay ordinary malloc memory. Not zeroed.
#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>

namespace signts::ts::detail {

struct BigFree {
  void operator()(std::uint8_t* p) const { std::free(p); }
};
using BigBuffer = std::unique_ptr<std::uint8_t[], BigFree>;

inline constexpr std::size_t kHugePage = std::size_t{2} << 20;
inline constexpr std::size_t kHugeFrom = std::size_t{512} << 10;

/// `bytes` of uninitialised memory. Throws std::bad_alloc.
inline BigBuffer big_buffer(std::size_t bytes) {
  void* p = nullptr;
  if (bytes >= kHugeFrom) {
    const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    p = std::aligned_alloc(kHugePage, rounded);
    if (p != nullptr) ::madvise(p, rounded, MADV_HUGEPAGE);  // advice: failure is harmless
  }
  if (p == nullptr) p = std::malloc(bytes == 0 ? 1 : bytes);
  if (p == nullptr) throw std::bad_alloc();
  return BigBuffer(static_cast<std::uint8_t*>(p));
}

}  // namespace signts::ts::detail
