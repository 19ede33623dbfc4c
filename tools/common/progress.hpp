// SPDX-License-Identifier: MIT
#pragma once
// Progress on stderr for long work: only when stderr is a terminal and the
// user did not pass -q. Updates at most every 100 ms and clears its line at the end.
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace signts::tools {

class Progress {
 public:
  Progress(std::string label, std::uint64_t total, bool enabled)
      : label_(std::move(label)), total_(total), enabled_(enabled && ::isatty(2) != 0) {}
  ~Progress() { done(); }
  void update(std::uint64_t current) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    if (total_ > 0)
      std::fprintf(stderr, "\r%s: %llu/%llu (%.0f%%)", label_.c_str(),
                   static_cast<unsigned long long>(current), static_cast<unsigned long long>(total_),
                   100.0 * static_cast<double>(current) / static_cast<double>(total_));
    else
      std::fprintf(stderr, "\r%s: %llu", label_.c_str(), static_cast<unsigned long long>(current));
    shown_ = true;
  }
  void done() {
    if (shown_) std::fprintf(stderr, "\r\033[K");
    shown_ = false;
  }

 private:
  std::string label_;
  std::uint64_t total_;
  bool enabled_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace signts::tools
