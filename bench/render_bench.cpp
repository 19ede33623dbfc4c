// SPDX-License-Identifier: MIT
// Render speed: frames per second of the avatar at 640x480 (and the golden
// sizes), with and without supersampling, and end to end into H.264.
// One core: llvmpipe's rasteriser threads are turned off (LP_NUM_THREADS=0,
// unless already set); pin the process too, e.g.
//   taskset -c 0 build/bin/signts_render_bench
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "signts/codec/generator.hpp"
#include "signts/render/frame_sink.hpp"
#include "signts/render/image.hpp"
#include "signts/render/renderer.hpp"
#include "signts/render/stream_renderer.hpp"

namespace {

using namespace signts;

const codec::Clip& clip() {
  static const codec::Clip c = codec::generate_motion({4.0, {25, 1}, 1});
  return c;
}

/// Args: width, height, supersample.
void BM_RenderFrame(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  auto r = render::Renderer::create({w, h, static_cast<int>(state.range(2))});
  if (!r) {
    state.SkipWithError(r.error().message().c_str());
    return;
  }
  const render::Scene scene = render::Scene::standard();
  render::Image img;
  std::size_t i = 0;
  for (auto _ : state) {
    auto ok = r->render(clip().skeleton, clip().frames[i++ % clip().frames.size()], scene, img);
    benchmark::DoNotOptimize(img.rgb.data());
    if (!ok) state.SkipWithError(ok.error().message().c_str());
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["triangles"] = static_cast<double>(r->last_triangle_count());
}
BENCHMARK(BM_RenderFrame)
    ->Args({640, 480, 1})
    ->Args({640, 480, 2})
    ->Args({320, 240, 2})
    ->Args({1280, 720, 2})
    ->Unit(benchmark::kMillisecond);

/// Render + H.264 encode + MP4 mux of the whole 100-frame clip, at 640x480.
void BM_RenderClipToMp4(benchmark::State& state) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("signts_bench_" + std::to_string(::getpid()) + ".mp4"))
          .string();
  render::StreamRenderOptions o;
  o.view = {640, 480, static_cast<int>(state.range(0))};
  for (auto _ : state) {
    auto sink = render::open_frame_sink(path, {.rate = clip().rate});
    auto s = sink ? render::render_clip_to(clip(), nullptr, {}, o, **sink)
                  : core::Result<render::RenderSummary>(sink.error());
    if (!s) state.SkipWithError(s.error().message().c_str());
  }
  std::filesystem::remove(path);
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations() * clip().frames.size()),
                                             benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderClipToMp4)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(3);

/// One rendered 640x480 frame to PNG bytes (cairo's PNG writer, decision 0010).
void BM_EncodePng(benchmark::State& state) {
  auto r = render::Renderer::create({640, 480, 1});
  render::Image img;
  if (!r || !r->render(clip().skeleton, clip().frames[30], render::Scene::standard(), img)) {
    state.SkipWithError("render failed");
    return;
  }
  std::size_t bytes = 0;
  for (auto _ : state) {
    auto png = render::encode_png(img);
    bytes = png ? png->size() : 0;
    benchmark::DoNotOptimize(bytes);
  }
  state.counters["KB"] = static_cast<double>(bytes) / 1000;
}
BENCHMARK(BM_EncodePng)->Unit(benchmark::kMillisecond);

/// One "ORIGINAL" caption at 20 px onto a 640x480 frame (cairo text + composite).
void BM_DrawCaption(benchmark::State& state) {
  render::Image img(640, 480, {0.5f, 0.55f, 0.6f, 1});
  for (auto _ : state) {
    render::draw_caption(img, 12, 8, "ORIGINAL", {.size_px = 20});
    benchmark::DoNotOptimize(img.rgb.data());
  }
}
BENCHMARK(BM_DrawCaption)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  ::setenv("LP_NUM_THREADS", "0", 0);  // llvmpipe renders in the calling thread: one core
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
