// SPDX-License-Identifier: MIT
// Codec v4 speed (Google Benchmark), one core, on generated motion at the
// default tolerance (1 mm): frame encode and decode, and the v1 decoder beside
// it as a yardstick on the same machine. Targets (issue 14): encode >= 25 000
// and decode >= 100 000 frames/s, i.e. <= 40 us and <= 10 us a frame. The
// *Real cases run the bundled real keypoint clip (samples/sgg_essen.pose,
// imported at 25 fps), whose frames cost more bits than the generated ones;
// *Rev3 the same in syntax revision 3 (no neighbouring-finger prediction), to
// see what revision 4 costs in time on the same machine in the same run.
#include <benchmark/benchmark.h>

#include <vector>

#include "signts/codec/codec.hpp"
#include "signts/codec/generator.hpp"
#include "signts/import/importer.hpp"

namespace {
using namespace signts::codec;

const Clip& bench_clip() {
  static const Clip clip = generate_motion({8, {25, 1}, 1});
  return clip;
}

const Clip& real_clip() {
  static const Clip clip = [] {
    signts::import::ImportOptions o;
    o.fps = 25;
    auto c = signts::import::import_file(SIGNTS_SAMPLES_DIR "/sgg_essen.pose", o);
    return c ? *c : Clip{};
  }();
  return clip;
}

EncoderConfig config_for(CodecId id, int v4_revision = 0) {
  EncoderConfig c;
  c.codec = id;
  c.v4_revision = v4_revision;
  return c;
}

void encode_bench(benchmark::State& state, const Clip& clip, int revision = 0) {
  if (clip.frames.empty()) return state.SkipWithError("no clip (samples/sgg_essen.pose)");
  auto enc = create_encoder(clip, config_for(CodecId::V4, revision)).value();
  std::vector<AccessUnit> out;
  std::size_t i = 0, bytes = 0;
  for (auto _ : state) {
    out.clear();
    enc->encode(clip.frames[i++ % clip.frames.size()], out);
    bytes += out[0].size();
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["bytes_per_frame"] = static_cast<double>(bytes) / static_cast<double>(state.iterations());
}
void BM_V4EncodeFrame(benchmark::State& state) { encode_bench(state, bench_clip()); }
void BM_V4EncodeFrameReal(benchmark::State& state) { encode_bench(state, real_clip()); }
void BM_V4EncodeFrameRealRev3(benchmark::State& state) { encode_bench(state, real_clip(), 3); }
BENCHMARK(BM_V4EncodeFrame)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_V4EncodeFrameReal)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_V4EncodeFrameRealRev3)->Unit(benchmark::kMicrosecond);

void decode_bench(benchmark::State& state, CodecId id, const Clip& clip, int revision = 0) {
  if (clip.frames.empty()) return state.SkipWithError("no clip (samples/sgg_essen.pose)");
  const EncodedStream s = *encode_clip(clip, config_for(id, revision));
  auto dec = create_decoder(s.header).value();
  std::vector<Frame> out;
  std::size_t i = 0;
  for (auto _ : state) {
    // The whole stream in order (a v4 decoder needs every unit), one frame per iteration.
    if (i % s.units.size() == 0) dec = create_decoder(s.header).value();
    out.clear();
    auto r = dec->decode(s.units[i++ % s.units.size()], out);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations());
}
void BM_V4DecodeFrame(benchmark::State& state) { decode_bench(state, CodecId::V4, bench_clip()); }
void BM_V4DecodeFrameReal(benchmark::State& state) { decode_bench(state, CodecId::V4, real_clip()); }
void BM_V4DecodeFrameRealRev3(benchmark::State& state) { decode_bench(state, CodecId::V4, real_clip(), 3); }
void BM_V1DecodeFrame(benchmark::State& state) { decode_bench(state, CodecId::V1, bench_clip()); }
BENCHMARK(BM_V4DecodeFrame)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_V4DecodeFrameReal)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_V4DecodeFrameRealRev3)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_V1DecodeFrame)->Unit(benchmark::kMicrosecond);

}  // namespace
