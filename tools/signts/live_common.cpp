// SPDX-License-Identifier: MIT
#include "live_common.hpp"

#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>

#include "cli.hpp"

namespace signts::tools {
namespace {
volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_stop_signal(int) { g_stop = 1; }
}  // namespace

void install_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

bool stop_requested() { return g_stop != 0; }

StatusLine::StatusLine(bool enabled) : enabled_(enabled && ::isatty(2) != 0) {}

void StatusLine::show(const std::string& text) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ < std::chrono::milliseconds(250)) return;
  last_ = now;
  std::fprintf(stderr, "\r\033[K%s", text.c_str());
  shown_ = true;
}

void StatusLine::done() {
  if (shown_) std::fprintf(stderr, "\r\033[K");
  shown_ = false;
}

bool number_option(const ArgParser& args, const char* name, double lo, double hi, double& out) {
  auto text = args.get(name);
  if (!text) return true;
  auto v = parse_double(*text);
  if (!v || !(*v > lo && *v <= hi)) return false;
  out = *v;
  return true;
}

bool parse_fps(const std::string& text, std::uint32_t& num, std::uint32_t& den) {
  auto v = parse_double(text);
  if (!v || !(*v > 0 && *v <= 1000)) return false;
  if (std::fabs(*v - std::round(*v)) < 1e-9) {
    num = static_cast<std::uint32_t>(std::lround(*v));
    den = 1;
  } else {
    num = static_cast<std::uint32_t>(std::lround(*v * 1001));
    den = 1001;
  }
  return true;
}

}  // namespace signts::tools
