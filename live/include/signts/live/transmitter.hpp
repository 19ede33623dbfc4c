// SPDX-License-Identifier: MIT
#pragma once
// The seed document's Visicast Broadcast Transmitter, in C++: a sending
// thread samples the avatar's posture at the frame rate, compresses it with
// any codec of the stream layer and sends it over UDP (docs/format/udp.md).
//
// READ ME FIRST (threads): start() launches the sending thread; every
// callback (on_animation_sent) runs on that thread. play_animation(),
// stop_all(), stats() and streaming() may be called from any thread. The
// settings are fixed while streaming (set_settings() then fails).
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "signts/codec/clip.hpp"
#include "signts/codec/codec.hpp"
#include "signts/core/result.hpp"

namespace signts::live {

/// How the transmitter addresses receivers (the seed's Broadcast property).
enum class BroadcastMode { None, Subnet, Multicast };

struct TransmitterSettings {
  BroadcastMode broadcast = BroadcastMode::None;  ///< None: one receiver at `address`
  int ttl = 1;                                    ///< multicast TTL, 1..255
  std::string address = "127.0.0.1";              ///< receiver, subnet broadcast address or group
  std::uint16_t port = 5000;                      ///< UDP port of the receiver(s)
  codec::FrameRate frame_rate{25, 1};             ///< the seed's FrameRate
  std::string avatar = "signts-78";               ///< the seed's Avatar (skeleton name)
  /// The seed's Compressed: the codec (any codec of the stream layer, v1, v2,
  /// v3 and later). None (uncompressed) is refused by start(): the stream
  /// format has no raw codec and 78 × 13 floats do not fit 512 bytes.
  std::optional<codec::EncoderConfig> compressed = codec::EncoderConfig{};
  int transition_frames = 4;  ///< eased frames added between clips and the rest pose, 0..100
  /// How fast the stream clock runs against real time (1 = real time; tests
  /// send faster). Frame n is due at t0 + n / (fps × clock_rate).
  double clock_rate = 1.0;

  core::Result<void> validate() const;
};

struct TransmitterStats {
  std::uint64_t frames = 0;       ///< frames encoded (clip, transition and rest frames)
  std::uint64_t clip_frames = 0;  ///< of which came from clips
  std::uint64_t datagrams = 0;
  std::uint64_t bytes = 0;    ///< UDP payload bytes
  std::uint64_t headers = 0;  ///< stream headers sent (each one or more datagrams)
  std::uint64_t access_units = 0;
  std::uint64_t late_frames = 0;  ///< sent more than half a frame period after their deadline
  std::uint64_t send_errors = 0;
  std::uint64_t clips_sent = 0;
  std::size_t max_datagram = 0;
  std::string first_problem;
};

/// Frame n's deadline after t0 in nanoseconds: n × den × 1e9 / num, exact
/// integer arithmetic (no accumulated rounding: no drift over any duration).
std::int64_t frame_deadline_ns(std::int64_t n, const codec::FrameRate& rate);

/// Loads a clip for play_animation(path). The default reads BAF and .sgn;
/// tools install one that also imports BVH, .pose and keypoint JSON.
using ClipLoader = std::function<core::Result<codec::Clip>(const std::string& path)>;

class Transmitter {
 public:
  Transmitter();
  ~Transmitter();  ///< stops the thread
  Transmitter(const Transmitter&) = delete;
  Transmitter& operator=(const Transmitter&) = delete;

  const TransmitterSettings& settings() const { return settings_; }
  /// Validates and takes new settings; InvalidArgument while streaming.
  core::Result<void> set_settings(const TransmitterSettings& s);
  void set_clip_loader(ClipLoader loader) { loader_ = std::move(loader); }
  /// The seed's OnAnimationSent(remaining): after the last frame of each clip
  /// was sent, with the number of clips still queued. Runs on the sending thread.
  void on_animation_sent(std::function<void(std::size_t remaining)> f) { on_sent_ = std::move(f); }

  /// Opens the socket, makes the encoder and starts the sending thread.
  /// v2/v3 without trained tables take their tables from the clips queued now
  /// (InvalidConfig when none is). Errors: InvalidConfig, InvalidArgument, Io.
  core::Result<void> start();
  /// Sends what the encoder holds (the last, short v3 group), stops the thread.
  void stop();
  bool streaming() const { return streaming_.load(); }  ///< the seed's Streaming (read only)

  /// Queues a clip file (the seed's PlayAnimation). speed 1 sends the clip's
  /// frames unchanged; other speeds pick the nearest frame of the clip's time.
  core::Result<void> play_animation(const std::string& path, double speed = 1.0);
  core::Result<void> play_animation(codec::Clip clip, double speed = 1.0);
  /// Empties the queue (the seed's StopAll); the clip being sent stops too,
  /// and the avatar eases back to the rest pose.
  void stop_all();
  std::size_t queued() const;

  TransmitterStats stats() const;
  /// The stream header in use (valid while streaming and after).
  std::optional<codec::StreamHeader> header() const;
  /// Monotonic time of frame 0 (valid once streaming).
  std::chrono::steady_clock::time_point t0() const;
  /// Deadline of frame n on the monotonic clock (t0 + n / (fps × clock_rate)).
  std::chrono::steady_clock::time_point deadline(std::int64_t n) const;

 private:
  struct Impl;
  void run();
  TransmitterSettings settings_;
  ClipLoader loader_;
  std::function<void(std::size_t)> on_sent_;
  std::unique_ptr<Impl> impl_;
  std::atomic<bool> streaming_{false};
  std::thread thread_;
};

}  // namespace signts::live
