// SPDX-License-Identifier: MIT
#pragma once
// The seed document's Visicast Broadcast Receiver, in C++: a receiving
// thread takes datagrams (docs/format/udp.md), reassembles and decodes them
// with the lenient stream decoder, keeps the latest pose for a rendering
// thread, and reports frames, loss, stream starts and timed access units.
//
// READ ME FIRST (threads): every callback runs on the receiving thread and
// must not call stop(), except on_mouse, which runs on the thread that calls
// mouse() (the viewer's window thread). latest() and stats() may be called from any thread
// (the pose is copied under a mutex, the seed's "protected memory block").
// Set callbacks and settings before start().
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "signts/codec/stream.hpp"
#include "signts/core/result.hpp"
#include "signts/live/events.hpp"

namespace signts::live {

struct ReceiverSettings {
  std::uint16_t port = 5000;             ///< UDP port to listen on (0: any free port, see local_port())
  std::string address = "0.0.0.0";       ///< the seed's Address: the only sender accepted; 0.0.0.0 = any
  std::uint16_t from_port = 0;           ///< with `address`: only this source port; 0 = any
  std::string bind_address = "0.0.0.0";  ///< local interface address to bind
  std::string group;                     ///< multicast group to join, or empty
  std::string avatar = "signts-78";      ///< the seed's Avatar
  ViewProperties view;                   ///< BackColor, Camera, Lights, GlobalLight
  core::Result<void> validate() const;
  /// `address` and `from_port` from "ADDR" or "ADDR:PORT" (the --from of receive and view).
  core::Result<void> accept_only(const std::string& from);
};

struct ReceiverStats {
  std::uint64_t datagrams = 0;  ///< every datagram read from the socket
  std::uint64_t bytes = 0;
  std::uint64_t bad = 0;       ///< malformed (docs/format/udp.md §2)
  std::uint64_t oversize = 0;  ///< over 512 bytes
  std::uint64_t foreign = 0;   ///< from another sender than `address`, or than the one locked onto
  std::uint64_t stray = 0;     ///< of a new session_id that never proved itself (docs/format/udp.md §1.6)
  std::uint64_t duplicates = 0;
  std::uint64_t late_datagrams = 0;    ///< older than the sequence window
  std::uint64_t datagrams_lost = 0;    ///< exact at stop() (docs/format/udp.md §4)
  std::uint64_t incomplete_units = 0;  ///< fragmented units with a part lost
  std::uint64_t sessions = 0;
  std::uint64_t stream_starts = 0;  ///< new sessions and header changes
  std::uint64_t headers = 0;
  std::uint64_t access_units = 0;  ///< decoded
  std::uint64_t frames = 0;        ///< decoded (held_frames included)
  /// Decoded frames that repeat the last pose because their unit depends on a
  /// lost one (v4, docs/format/v4.md §7): the pose holds until the next key frame.
  std::uint64_t held_frames = 0;
  std::uint64_t frames_lost = 0;
  std::uint64_t late_frames = 0;    ///< in access units that came after a later one
  std::uint64_t skipped_units = 0;  ///< access units before the session's first header
  std::uint64_t damaged_units = 0;  ///< complete but failed to decode (a stream header too: not passed on)
  std::size_t max_datagram = 0;
  std::string first_problem;
  struct OtherSender {
    std::string endpoint;  ///< "A.B.C.D:PORT"
    std::uint64_t datagrams = 0;
  };
  std::vector<OtherSender> other_senders;  ///< the first 8 senders counted in `foreign`
};

class Receiver {
 public:
  Receiver();
  ~Receiver();  ///< stops the thread
  Receiver(const Receiver&) = delete;
  Receiver& operator=(const Receiver&) = delete;

  const ReceiverSettings& settings() const { return settings_; }
  core::Result<void> set_settings(const ReceiverSettings& s);

  void on_frame(std::function<void(const DecodedPose&)> f) { on_frame_ = std::move(f); }
  void on_loss(std::function<void(const LossEvent&)> f) { on_loss_ = std::move(f); }
  void on_stream_started(std::function<void(const StreamStarted&)> f) { on_started_ = std::move(f); }
  /// Every complete unit (stream headers and access units) with its timing:
  /// the source a live TS muxer takes (see ReceivedUnit).
  void on_unit(std::function<void(const ReceivedUnit&)> f) { on_unit_ = std::move(f); }
  /// The seed's MouseDown/Up/Move/Wheel: a viewer window posts them with mouse().
  void on_mouse(std::function<void(const MouseEvent&)> f) { on_mouse_ = std::move(f); }
  void mouse(const MouseEvent& e) {
    if (on_mouse_) on_mouse_(e);
  }

  /// Binds the socket and starts the receiving thread. Errors: InvalidConfig, Io.
  core::Result<void> start();
  /// Stops the thread and closes the session (its loss becomes exact).
  void stop();
  bool running() const { return running_.load(); }
  std::uint16_t local_port() const { return local_port_; }

  /// The latest decoded pose, or none before the first one.
  std::optional<DecodedPose> latest() const;
  ReceiverStats stats() const;
  /// The current stream header, or none.
  std::optional<codec::StreamHeader> header() const;

 private:
  struct Impl;
  void run();
  ReceiverSettings settings_;
  std::function<void(const DecodedPose&)> on_frame_;
  std::function<void(const LossEvent&)> on_loss_;
  std::function<void(const StreamStarted&)> on_started_;
  std::function<void(const ReceivedUnit&)> on_unit_;
  std::function<void(const MouseEvent&)> on_mouse_;
  std::unique_ptr<Impl> impl_;
  std::atomic<bool> running_{false};
  std::uint16_t local_port_ = 0;
  std::thread thread_;
};

}  // namespace signts::live
