// SPDX-License-Identifier: MIT
// Added latency of the live path on loopback (issue 12 §7): from a frame's send
// deadline on the transmitter's monotonic clock to the moment its decoded pose
// is available in the receiver (the on_frame callback, after decoding).
// One iteration is a 3 s session at 25 fps (75 frames, real time). net_*: the
// same, from the deadline of the last frame of the frame's access unit, i.e.
// without the codec's own grouping delay (v3: up to 7 frames).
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
  std::vector<double> latency_ms;  // send deadline of the frame -> decoded pose available
  std::vector<double>
      beyond_codec_ms;  // send deadline of its unit's last frame -> decoded (no grouping delay)
  for (auto _ : state) {
    live::Receiver rx;
    live::ReceiverSettings rs;
    rs.port = 0;
    (void)rx.set_settings(rs);
    live::Transmitter tx;
    std::mutex mu;
    struct Seen {
      std::int64_t frame, unit_last;
      live::Clock::time_point at;
    };
    std::vector<Seen> seen;
    std::int64_t unit_last = 0;  // last frame of the access unit being decoded (receiving thread)
    rx.on_unit([&](const live::ReceivedUnit& u) {
      if (u.type == codec::UnitType::AccessUnit)
        unit_last = u.frame_number + static_cast<std::int64_t>(u.frames) - 1;
    });
    rx.on_frame([&](const live::DecodedPose& p) {
      const auto now = live::Clock::now();
      std::lock_guard l(mu);
      seen.push_back({p.frame_number, unit_last, now});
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
    for (const auto& v : seen) {
      latency_ms.push_back(std::chrono::duration<double, std::milli>(v.at - tx.deadline(v.frame)).count());
      beyond_codec_ms.push_back(
          std::chrono::duration<double, std::milli>(v.at - tx.deadline(v.unit_last)).count());
    }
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
  std::sort(beyond_codec_ms.begin(), beyond_codec_ms.end());
  state.counters["net_p50_ms"] = beyond_codec_ms[beyond_codec_ms.size() / 2];
  state.counters["net_max_ms"] = beyond_codec_ms.back();
}
BENCHMARK(BM_LiveLatency)
    ->Arg(1)
    ->Arg(2)
    ->Arg(3)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
