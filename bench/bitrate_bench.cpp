// SPDX-License-Identifier: MIT
// Bitrate analyzer throughput (packets/s and MB/s) over an in-memory CBR
// stream with 1 s windows, with and without a budget to track.
#include <benchmark/benchmark.h>

#include <cmath>

#include "signts/ts/bitrate.hpp"
#include "signts/ts/psi_tables.hpp"
#include "signts/ts/section.hpp"

using namespace signts::ts;

namespace {
// 20 Mbit/s, 50 PIDs of data around one PCR PID, PAT/PMT each period.
std::vector<std::uint8_t> make_stream(std::size_t periods) {
  std::vector<std::uint8_t> out;
  PmtTable pmt{1, 0, true, 0x100, {}, {PmtStream{0x1B, 0x100, {}}}};
  const auto pat_s = *generate_pat(PatTable{1, 0, true, {{1, 0x1000}}});
  const auto pmt_s = *generate_pmt(pmt);
  SectionPacketizer pat(0), pmtp(0x1000);
  std::vector<Packet> tmp;
  std::uint8_t cc[64] = {};
  for (std::size_t period = 0; period < periods; ++period) {
    tmp.clear();
    pat.packetize(pat_s, tmp);
    pmtp.packetize(pmt_s, tmp);
    for (int k = 0; k < 98; ++k) {
      const auto pid = static_cast<std::uint16_t>(0x100 + k % 50);
      PacketFields f{.pid = pid, .cc = cc[k % 50]};
      cc[k % 50] = (cc[k % 50] + 1) & 15;
      if (k == 0) {
        const double idx = static_cast<double>(period * 100 + 2);
        f.pcr = Pcr27M{std::llround(idx * 1504.0 / 2e7 * kPcrHz)};
      }
      std::size_t taken = 0;
      tmp.push_back(build_packet(f, std::vector<std::uint8_t>(184, 0x11), taken));
    }
    for (const Packet& p : tmp) out.insert(out.end(), p.bytes.begin(), p.bytes.end());
  }
  return out;
}
}  // namespace

static void BM_BitrateAnalyze(benchmark::State& state) {
  static const auto s = make_stream(4000);  // 75 MB, 30 s
  BitrateConfig cfg;
  if (state.range(0) != 0) cfg.budgets = {Budget{0x101, false, 500'000}, Budget{kNullPid, true, 100'000}};
  for (auto _ : state) {
    MemorySource src(s);
    auto r = PacketReader::open(src);
    auto rep = analyze_bitrate(*r, cfg);
    benchmark::DoNotOptimize(rep);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * s.size()));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * s.size() / kPacketSize));
}
BENCHMARK(BM_BitrateAnalyze)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
