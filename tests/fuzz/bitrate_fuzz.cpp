// SPDX-License-Identifier: MIT
// Arbitrary bytes -> analyze_bitrate() and check() against a motion budget.
// Counts add up and every rate is finite and non-negative.
#include <cmath>

#include "fuzz_target.hpp"
#include "signts/ts/bitrate.hpp"

using namespace signts::ts;

namespace {
bool sane(double v) { return std::isfinite(v) && v >= 0; }
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  MemorySource src(signts::fuzz::bytes(data, size));
  auto reader = PacketReader::open(src);
  if (!reader) return 0;
  BitrateConfig config;
  config.window_s = 0.1;
  config.budgets = {Budget{.motion = true, .bps = 64000}};
  std::uint64_t windows = 0;
  auto report = analyze_bitrate(*reader, config, [&](const WindowSample& w) {
    FUZZ_CHECK(sane(w.span.bps));
    ++windows;
  });
  FUZZ_CHECK(report);
  std::uint64_t sum = 0;
  for (const PidStats& p : report->pids) {
    sum += p.packets;
    FUZZ_CHECK(p.timed_packets <= p.packets);
    FUZZ_CHECK(sane(p.avg_bps) && sane(p.min_bps) && sane(p.max_bps));
    FUZZ_CHECK(p.share >= 0 && p.share <= 1.0 + 1e-9);
  }
  FUZZ_CHECK(sum == report->packets);
  FUZZ_CHECK(report->packets * kPacketSize <= size);
  FUZZ_CHECK(sane(report->ts_bps) && sane(report->duration_s) && sane(report->null_bps));
  for (const Violation& v : check(*report, Limits{.budgets = config.budgets}))
    FUZZ_CHECK(sane(v.measured_bps));
  return 0;
}
