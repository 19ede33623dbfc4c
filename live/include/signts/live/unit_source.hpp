// SPDX-License-Identifier: MIT
#pragma once
// The live Receiver as a ts::LiveUnitSource: the input of a live TS muxer
// (issue 13, `signts mux TS_IN --motion udp://:PORT`).
//
// READ ME FIRST (threads): the Receiver's thread pushes every complete unit
// into a bounded queue under a mutex (the on_unit callback); the muxer's
// thread polls it without blocking. When the queue is full the oldest unit
// is dropped and counted (a muxer that stalls must not grow memory); the
// stream header is repeated by the transmitter at least once a second, so a
// drop is recovered like a datagram loss.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>

#include "signts/live/receiver.hpp"
#include "signts/ts/live_units.hpp"

namespace signts::live {

/// Units of a live Receiver for the mux engine. LiveUnit::payload is the
/// whole stream unit as it goes into a PES (type, length, payload;
/// docs/format/stream.md §2), `arrival` the receiver's arrival time.
class ReceiverUnitSource final : public ts::LiveUnitSource {
 public:
  /// Takes the receiver's on_unit callback: construct before Receiver::start().
  explicit ReceiverUnitSource(Receiver& receiver, std::size_t capacity = 4096);
  ReceiverUnitSource(const ReceiverUnitSource&) = delete;
  ReceiverUnitSource& operator=(const ReceiverUnitSource&) = delete;

  std::optional<ts::LiveUnit> poll() override;
  /// True once close() was called and every queued unit was polled.
  bool ended() const override;

  /// No more units will come (call after Receiver::stop()). Any thread.
  void close();
  /// Adds a unit as the receiver does (any thread): for tests and other feeds.
  void push(const ReceivedUnit& unit);

  std::uint64_t received() const;  ///< units pushed
  std::uint64_t dropped() const;   ///< units dropped because the queue was full
  std::size_t queued() const;

 private:
  mutable std::mutex mu_;
  std::deque<ts::LiveUnit> queue_;
  std::size_t capacity_;
  std::uint64_t received_ = 0, dropped_ = 0;
  bool closed_ = false;
};

}  // namespace signts::live
