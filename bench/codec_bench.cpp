// SPDX-License-Identifier: MIT
// v1 encode and decode throughput on generated signing-like motion
// (78 bones, 25 fps). Frames/s is the items_per_second counter.
#include <benchmark/benchmark.h>

#include "signts/codec/codec.hpp"
#include "signts/codec/generator.hpp"
#include "signts/codec/rotation.hpp"
#include "signts/core/bit_writer.hpp"

using namespace signts;

namespace {
const codec::Clip& clip() {
  static const codec::Clip c = [] {
    codec::GeneratorOptions o;
    o.seconds = 20;
    return codec::generate_motion(o);
  }();
  return c;
}

void BM_V1Encode(benchmark::State& state) {
  auto enc = codec::create_encoder(clip(), codec::EncoderConfig{}).value();
  std::vector<codec::AccessUnit> out;
  out.reserve(1);
  std::size_t i = 0;
  for (auto _ : state) {
    out.clear();
    enc->encode(clip().frames[i], out);
    benchmark::DoNotOptimize(out.data());
    i = (i + 1) % clip().frames.size();
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["bits_per_frame"] = 4000;
}
BENCHMARK(BM_V1Encode);

void BM_V1Decode(benchmark::State& state) {
  auto s = codec::encode_clip(clip(), codec::EncoderConfig{}).value();
  auto dec = codec::create_decoder(s.header).value();
  std::vector<codec::Frame> out;
  std::size_t i = 0;
  for (auto _ : state) {
    out.clear();
    if (!dec->decode(s.units[i], out)) state.SkipWithError("decode failed");
    benchmark::DoNotOptimize(out.data());
    i = (i + 1) % s.units.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_V1Decode);

void BM_BitWriter10BitFields(benchmark::State& state) {
  for (auto _ : state) {
    core::BitWriter w;
    w.reserve_bytes(500);
    for (std::uint32_t k = 0; k < 400; ++k) w.write_bits(k & 1023u, 10);
    benchmark::DoNotOptimize(w.finish());
  }
  state.SetBytesProcessed(state.iterations() * 500);
}
BENCHMARK(BM_BitWriter10BitFields);
}  // namespace

namespace {
void BM_QuatFromMatrix(benchmark::State& state) {
  const auto& bones = clip().frames[10].bones;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& b = bones[i];
    benchmark::DoNotOptimize(codec::quat_from_matrix(glm::mat3(b.x_axis, b.y_axis, b.z_axis)));
    if (++i == bones.size()) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_QuatFromMatrix);
}  // namespace
