// SPDX-License-Identifier: MIT
#pragma once
// Live motion for the mux: units that arrive while the TS streams through
// (issue 13, "live signing into a live multiplex"). The mux engine polls the
// source without blocking whenever it could place motion, stamps each unit
// with a PTS on the programme clock (the clock at arrival plus a fixed delay),
// and keeps the PID alive (stream header repeating, the avatar holding) while
// the source is quiet. The source can be a live::Receiver adaptor, a queue fed
// by a test, or anything else; it is used from the engine's thread only,
// except where an implementation documents otherwise.
#include <chrono>
#include <cstdint>
#include <optional>
#include <vector>

namespace signts::ts {

/// One unit as it arrived from the live source.
struct LiveUnit {
  std::vector<std::uint8_t> payload;  ///< one unit of the motion stream (docs/format/stream.md)
  /// A receiver can start decoding here (a stream header, or a v4 key frame
  /// with its header).
  bool random_access = false;
  /// True for a stream header unit: the engine keeps the latest one and
  /// repeats it (at least once a second) while the source is quiet.
  bool is_header = false;
  /// When the unit arrived (steady clock); the engine maps it onto the
  /// programme clock.
  std::chrono::steady_clock::time_point arrival{};
};

/// Polled by the mux engine; never blocks.
class LiveUnitSource {
 public:
  virtual ~LiveUnitSource() = default;
  /// The next unit that arrived since the last call, or nullopt when none is waiting.
  virtual std::optional<LiveUnit> poll() = 0;
  /// True once no more units will ever come (the source was closed).
  virtual bool ended() const = 0;
};

}  // namespace signts::ts
