// SPDX-License-Identifier: MIT
// Arbitrary bytes -> analyze_bitrate() and check() against a motion budget.
// Counts add up and every rate is finite and non-negative. The same input
// read from a file through read-ahead blocks of a few hundred bytes gives the
// same report.
#include <cmath>

#include "fuzz_target.hpp"
#include "signts/ts/bitrate.hpp"
#include "ts_file_input.hpp"

using namespace signts::ts;

namespace {
bool sane(double v) { return std::isfinite(v) && v >= 0; }

void check_same_from_file(std::span<const std::uint8_t> input, const BitrateConfig& config,
                          const BitrateReport& want) {
  signts::fuzz::ReadAheadInput file(input);
  if (file.reader() == nullptr) return;
  auto got = analyze_bitrate(*file.reader(), config);
  FUZZ_CHECK(got);
  FUZZ_CHECK(got->packets == want.packets && got->pcr_pid == want.pcr_pid && got->segments == want.segments);
  FUZZ_CHECK(got->ts_bps == want.ts_bps && got->duration_s == want.duration_s &&
             got->windows == want.windows);
  FUZZ_CHECK(got->pids.size() == want.pids.size());
  for (std::size_t i = 0; i < got->pids.size(); ++i)
    FUZZ_CHECK(got->pids[i].pid == want.pids[i].pid && got->pids[i].packets == want.pids[i].packets &&
               got->pids[i].cc_errors == want.pids[i].cc_errors &&
               got->pids[i].max_bps == want.pids[i].max_bps);
}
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
  check_same_from_file(signts::fuzz::bytes(data, size), config, *report);
  return 0;
}
