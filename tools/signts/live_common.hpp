// SPDX-License-Identifier: MIT
#pragma once
// What `signts send` and `signts receive` share: SIGINT/SIGTERM handling and
// the status line on a terminal.
#include <atomic>
#include <chrono>
#include <string>

namespace signts::tools {

class ArgParser;

/// Installs SIGINT and SIGTERM handlers that set stop_requested().
void install_stop_signals();
bool stop_requested();

/// A one-line status on stderr, rewritten at most every 250 ms, only on a
/// terminal and without -q; cleared by done().
class StatusLine {
 public:
  explicit StatusLine(bool enabled);
  ~StatusLine() { done(); }
  void show(const std::string& text);
  void done();

 private:
  bool enabled_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point last_{};
};

/// Reads option `name` as a number in (lo, hi] into `out` (unchanged when absent);
/// false when it is given but is not such a number.
bool number_option(const ArgParser& args, const char* name, double lo, double hi, double& out);

/// Parses a frame rate "25", "50", "29.97" (-> 30000/1001) into num/den; false if out of (0, 1000].
bool parse_fps(const std::string& text, std::uint32_t& num, std::uint32_t& den);

}  // namespace signts::tools
