// SPDX-License-Identifier: MIT
// TS library throughput: packet parsing, PES packetising, mux (null
// replacement) and demux over an in-memory CBR stream (warm cache: the
// stream is built once and re-read). Bytes/s are input TS bytes.
#include <benchmark/benchmark.h>

#include <cmath>

#include "signts/ts/demux.hpp"
#include "signts/ts/mux.hpp"
#include "signts/ts/pes.hpp"
#include "signts/ts/psi_tables.hpp"
#include "signts/ts/section.hpp"

using namespace signts::ts;
using signts::core::Result;

namespace {
// 10 Mbit/s CBR, 100-packet periods: PAT, PMT, 60 video (PES + PCR on the
// first), 10 audio, 28 nulls. `periods` x 18.8 kB.
std::vector<std::uint8_t> make_stream(std::size_t periods) {
  std::vector<std::uint8_t> out;
  out.reserve(periods * 100 * kPacketSize);
  PmtTable pmt{1, 0, true, 0x100, {}, {PmtStream{0x1B, 0x100, {}}, PmtStream{0x0F, 0x101, {}}}};
  const auto pat_s = *generate_pat(PatTable{1, 0, true, {{1, 0x1000}}});
  const auto pmt_s = *generate_pmt(pmt);
  SectionPacketizer pat(0), pmtp(0x1000);
  std::uint8_t cc_v = 0, cc_a = 0;
  std::vector<Packet> tmp;
  auto put = [&](const Packet& p) { out.insert(out.end(), p.bytes.begin(), p.bytes.end()); };
  for (std::size_t period = 0; period < periods; ++period) {
    tmp.clear();
    pat.packetize(pat_s, tmp);
    pmtp.packetize(pmt_s, tmp);
    for (const Packet& p : tmp) put(p);
    const std::size_t index = out.size() / kPacketSize;
    for (int k = 0; k < 60; ++k) {
      PacketFields f{.pid = 0x100, .pusi = k == 0, .cc = cc_v};
      cc_v = (cc_v + 1) & 15;
      std::vector<std::uint8_t> pl(170, 0x33);
      if (k == 0) {
        const std::int64_t pcr =
            27'000'000 + std::llround(static_cast<double>(index) * 1504.0 / 1e7 * kPcrHz);
        f.pcr = Pcr27M{pcr};
        pl = *write_pes(std::vector<std::uint8_t>(150, 0x22), Pts90k{pcr / 300 + 45'000});
      }
      std::size_t taken = 0;
      put(build_packet(f, pl, taken));
    }
    for (int k = 0; k < 10; ++k) {
      std::size_t taken = 0;
      put(build_packet(PacketFields{.pid = 0x101, .cc = static_cast<std::uint8_t>(cc_a++ & 15)},
                       std::vector<std::uint8_t>(184, 0x44), taken));
    }
    for (int k = 0; k < 28; ++k) put(null_packet());
  }
  return out;
}

const std::vector<std::uint8_t>& stream() {
  static const auto s = make_stream(2000);  // 37.6 MB, 30 s
  return s;
}

std::vector<MotionUnit> units(double seconds) {
  std::vector<MotionUnit> u;
  for (std::size_t i = 0; i < static_cast<std::size_t>(seconds * 25); ++i)
    u.push_back(MotionUnit{std::vector<std::uint8_t>(400, static_cast<std::uint8_t>(i)),
                           static_cast<std::int64_t>(i) * 3600});
  return u;
}

struct CountingSink final : PacketSink {
  std::size_t bytes = 0;
  Result<void> write(std::span<const std::uint8_t> r) override {
    bytes += r.size();
    return {};
  }
};

struct VectorSink final : PacketSink {
  std::vector<std::uint8_t> bytes;
  Result<void> write(std::span<const std::uint8_t> r) override {
    bytes.insert(bytes.end(), r.begin(), r.end());
    return {};
  }
};
}  // namespace

static void BM_PacketViewParse(benchmark::State& state) {
  const auto& s = stream();
  for (auto _ : state) {
    std::uint64_t pids = 0;
    for (std::size_t i = 0; i + kPacketSize <= s.size(); i += kPacketSize) {
      auto v = PacketView::parse(std::span<const std::uint8_t>(s).subspan(i, kPacketSize));
      pids += v ? v->pid() : 0;
    }
    benchmark::DoNotOptimize(pids);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * s.size()));
}
BENCHMARK(BM_PacketViewParse)->Unit(benchmark::kMillisecond);

static void BM_PacketReader(benchmark::State& state) {
  const auto& s = stream();
  for (auto _ : state) {
    MemorySource src(s);
    auto r = PacketReader::open(src);
    std::uint64_t n = 0;
    while (true) {
      auto p = r->next();
      if (!p || *p == nullptr) break;
      ++n;
    }
    benchmark::DoNotOptimize(n);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * s.size()));
}
BENCHMARK(BM_PacketReader)->Unit(benchmark::kMillisecond);

static void BM_PesPacketize400B(benchmark::State& state) {
  PesPacketizer p(0x200);
  const std::vector<std::uint8_t> au(400, 0x5A);
  std::vector<Packet> out;
  for (auto _ : state) {
    out.clear();
    auto r = p.packetize(au, Pts90k{90000}, out);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * 400));
}
BENCHMARK(BM_PesPacketize400B);

static void BM_MuxReplaceNulls(benchmark::State& state) {
  const auto& s = stream();
  const auto u = units(29);  // 25 fps x 400 B: 3 packets a frame, 225 kbit/s on the TS
  for (auto _ : state) {
    MemorySource src(s);
    auto r = PacketReader::open(src);
    CountingSink sink;
    MuxConfig cfg;
    cfg.truncate_at_end = true;
    auto st = mux_motion(*r, units_from(u), sink, cfg);
    if (!st) state.SkipWithError(st.error().detail.c_str());
    benchmark::DoNotOptimize(sink.bytes);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * s.size()));
}
BENCHMARK(BM_MuxReplaceNulls)->Unit(benchmark::kMillisecond);

static void BM_Demux(benchmark::State& state) {
  static const std::vector<std::uint8_t> muxed = [] {
    MemorySource src(stream());
    auto r = PacketReader::open(src);
    VectorSink sink;
    MuxConfig cfg;
    cfg.truncate_at_end = true;
    (void)mux_motion(*r, units_from(units(29)), sink, cfg);
    return sink.bytes;
  }();
  for (auto _ : state) {
    MemorySource src(muxed);
    auto r = PacketReader::open(src);
    std::size_t n = 0;
    auto st = demux_motion(*r, DemuxConfig{}, [&](DemuxedUnit&&) -> Result<void> {
      ++n;
      return {};
    });
    benchmark::DoNotOptimize(n);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * muxed.size()));
}
BENCHMARK(BM_Demux)->Unit(benchmark::kMillisecond);
