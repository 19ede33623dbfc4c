// SPDX-License-Identifier: MIT
// Codec v2/v3 speed (Google Benchmark), on one core, on generated motion:
// v2 frame encode/decode, v3 group (8 frames) encode/decode, and the LZFG
// compressor alone on a real group. The seed document's figures for a 350 MHz
// Pentium II: v2 1.0 ms / 0.3 ms per frame; v3 group encode < 400 ms, decode ~2 ms.
// Links benchmark::benchmark_main (bench/CMakeLists.txt); needs codec/src on the
// include path for the LZFG compressor.
#include <benchmark/benchmark.h>

#include <vector>

#include "signts/codec/codec.hpp"
#include "signts/codec/generator.hpp"
#include "v3/lzfg.hpp"

namespace {
using namespace signts::codec;

const Clip& bench_clip() {
  static const Clip clip = generate_motion({8, {25, 1}, 1});  // 200 frames = 25 groups
  return clip;
}

EncoderConfig config_for(CodecId id) {
  EncoderConfig c;
  c.codec = id;
  return c;
}

const EncodedStream& bench_stream(CodecId id) {
  static const EncodedStream v2 = *encode_clip(bench_clip(), config_for(CodecId::V2));
  static const EncodedStream v3 = *encode_clip(bench_clip(), config_for(CodecId::V3));
  return id == CodecId::V2 ? v2 : v3;
}

void BM_V2EncodeFrame(benchmark::State& state) {
  auto enc = create_encoder(bench_clip(), config_for(CodecId::V2)).value();
  std::vector<AccessUnit> out;
  std::size_t i = 0, bytes = 0;
  for (auto _ : state) {
    out.clear();
    enc->encode(bench_clip().frames[i++ % bench_clip().frames.size()], out);
    bytes += out[0].size();
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["bytes_per_frame"] = static_cast<double>(bytes) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_V2EncodeFrame)->Unit(benchmark::kMicrosecond);

void BM_V2DecodeFrame(benchmark::State& state) {
  const EncodedStream& s = bench_stream(CodecId::V2);
  auto dec = create_decoder(s.header).value();
  std::vector<Frame> out;
  std::size_t i = 0;
  for (auto _ : state) {
    out.clear();
    auto r = dec->decode(s.units[i++ % s.units.size()], out);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_V2DecodeFrame)->Unit(benchmark::kMicrosecond);

void BM_V3EncodeGroup(benchmark::State& state) {
  auto enc = create_encoder(bench_clip(), config_for(CodecId::V3)).value();
  std::vector<AccessUnit> out;
  std::size_t i = 0;
  for (auto _ : state) {  // one iteration = 8 frames coded, one group compressed
    out.clear();
    for (int k = 0; k < 8; ++k) enc->encode(bench_clip().frames[i++ % bench_clip().frames.size()], out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * 8);
}
BENCHMARK(BM_V3EncodeGroup)->Unit(benchmark::kMicrosecond);

void BM_V3DecodeGroup(benchmark::State& state) {
  const EncodedStream& s = bench_stream(CodecId::V3);
  auto dec = create_decoder(s.header).value();
  std::vector<Frame> out;
  std::size_t i = 0;
  for (auto _ : state) {
    out.clear();
    auto r = dec->decode(s.units[i++ % s.units.size()], out);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations() * 8);
}
BENCHMARK(BM_V3DecodeGroup)->Unit(benchmark::kMicrosecond);

void BM_LzfgCompressGroup(benchmark::State& state) {
  const EncodedStream& s2 = bench_stream(CodecId::V2);
  std::vector<std::uint8_t> raw;
  for (std::size_t i = 0; i < 8; ++i) raw.insert(raw.end(), s2.units[i].begin(), s2.units[i].end());
  signts::codec::v3::LzfgCompressor lz;
  std::vector<std::uint8_t> tokens;
  for (auto _ : state) {
    tokens.clear();
    lz.compress(raw, tokens);
    benchmark::DoNotOptimize(tokens.data());
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(raw.size()));
  state.counters["ratio"] = static_cast<double>(tokens.size()) / static_cast<double>(raw.size());
}
BENCHMARK(BM_LzfgCompressGroup)->Unit(benchmark::kMicrosecond);

}  // namespace
