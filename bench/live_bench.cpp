// SPDX-License-Identifier: MIT
// Added latency of the live path on loopback (issue 12 §7): from a frame's send
// deadline on the transmitter's monotonic clock to the moment its decoded pose
// is available in the receiver (the on_frame callback, after decoding).
// One iteration is a 3 s session at 25 fps (75 frames, real time).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <mutex>
#include <thread>
#include <vector>

#include "signts/codec/generator.hpp"
#include "signts/live/receiver.hpp"
#include "signts/live/transmitter.hpp"

namespace {
using namespace signts;

void BM_LiveLatency(benchmark::State& state) {
  const auto codec_id = static_cast<codec::CodecId>(state.range(0));
  codec::GeneratorOptions o;
  o.seconds = 4;
  const codec::Clip clip = codec::generate_motion(o);
  std::vector<double> latency_ms;
  for (auto _ : state) {
    live::Receiver rx;
    live::ReceiverSettings rs;
    rs.port = 0;
    (void)rx.set_settings(rs);
    live::Transmitter tx;
    std::mutex mu;
    std::vector<std::pair<std::int64_t, live::Clock::time_point>> seen;
    rx.on_frame([&](const live::DecodedPose& p) {
      const auto now = live::Clock::now();
      std::lock_guard l(mu);
      seen.emplace_back(p.frame_number, now);
    });
    if (!rx.start()) {
      state.SkipWithError("receiver did not start");
      return;
    }
    live::TransmitterSettings ts;
    ts.port = rx.local_port();
    ts.compressed = codec::EncoderConfig{};
    ts.compressed->codec = codec_id;
    (void)tx.set_settings(ts);
    (void)tx.play_animation(clip);
    if (!tx.start()) {
      state.SkipWithError("transmitter did not start");
      return;
    }
    std::this_thread::sleep_for(std::chrono::seconds(3));
    tx.stop();
    rx.stop();
    std::lock_guard l(mu);
    for (const auto& [n, at] : seen)
      latency_ms.push_back(std::chrono::duration<double, std::milli>(at - tx.deadline(n)).count());
  }
  if (latency_ms.empty()) return;
  std::sort(latency_ms.begin(), latency_ms.end());
  double sum = 0;
  for (double v : latency_ms) sum += v;
  state.counters["frames"] = static_cast<double>(latency_ms.size());
  state.counters["mean_ms"] = sum / static_cast<double>(latency_ms.size());
  state.counters["p50_ms"] = latency_ms[latency_ms.size() / 2];
  state.counters["p99_ms"] = latency_ms[latency_ms.size() * 99 / 100];
  state.counters["max_ms"] = latency_ms.back();
}
BENCHMARK(BM_LiveLatency)
    ->Arg(1)
    ->Arg(2)
    ->Arg(3)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
