// SPDX-License-Identifier: MIT
#pragma once
// Receive-side bookkeeping of docs/format/udp.md §3 and §4: a sequence window
// that counts lost, duplicate and late datagrams exactly, and the fragment
// reassembler. Pure (no sockets, no clock), so tests drive them directly.
#include <array>
#include <bitset>
#include <cstdint>
#include <optional>
#include <vector>

#include "signts/live/datagram.hpp"

namespace signts::live {

/// Verdict on one datagram's sequence number.
/// Jump: more than kWindow ahead of the highest number, and not (yet)
/// confirmed by a second datagram within kWindow after it (docs/format/udp.md
/// §4): dropped, so one corrupt or forged number cannot end the session.
enum class SequenceVerdict { New, Duplicate, Late, Jump };

/// Tracks the sequence numbers of one session (docs/format/udp.md §4).
class SequenceWindow {
 public:
  static constexpr std::int64_t kWindow = 1024;
  /// Records an arrival; returns its unwrapped number through `unwrapped`.
  SequenceVerdict arrive(std::uint16_t sequence, std::int64_t* unwrapped = nullptr);
  /// Datagrams known lost so far (left the window unseen).
  std::uint64_t lost() const { return lost_; }
  /// Lost including the holes still inside the window (for a session that ended).
  std::uint64_t lost_final() const;
  std::uint64_t distinct() const { return distinct_; }
  bool started() const { return started_; }
  std::int64_t highest() const { return highest_; }

 private:
  bool seen(std::int64_t n) const { return bits_[static_cast<std::size_t>(n % kWindow)]; }
  void advance_to(std::int64_t n);
  std::bitset<kWindow> bits_;
  bool started_ = false;
  std::int64_t first_ = 0, highest_ = 0;
  std::uint64_t lost_ = 0, distinct_ = 0;
  std::optional<std::int64_t> jump_;  // a number far ahead, waiting for a second one near it
};

/// One reassembled (or whole) unit with the sequence number of its first datagram.
struct CompleteUnit {
  std::vector<std::uint8_t> bytes;  ///< one stream unit(), unit header included
  std::int64_t first_sequence = 0;
  std::uint16_t frame_number = 0;
};

/// Reassembles fragmented units (docs/format/udp.md §3). At most 4 units in
/// progress; incomplete ones are dropped and counted.
class Reassembler {
 public:
  static constexpr std::size_t kSlots = 4;
  static constexpr std::int64_t kMaxAge = 64;
  /// Takes one fragment (header.fragmented) with its unwrapped sequence number.
  /// Returns the unit when this fragment completes it.
  std::optional<CompleteUnit> push(const DatagramHeader& h, std::int64_t sequence, core::ByteSpan payload);
  /// Drops everything in progress (counted as incomplete).
  void reset();
  std::uint64_t incomplete_units() const { return incomplete_; }
  std::uint64_t inconsistent() const { return inconsistent_; }
  std::uint64_t duplicates() const { return duplicates_; }

 private:
  struct Slot {
    bool used = false;
    std::int64_t base = 0;
    std::uint16_t frame_number = 0;
    std::uint8_t count = 0;
    std::size_t have = 0;
    std::vector<std::vector<std::uint8_t>> parts;
    std::vector<bool> got;
  };
  Slot* slot_for(std::int64_t base, const DatagramHeader& h);
  void drop(Slot& s);
  std::array<Slot, kSlots> slots_;
  std::uint64_t incomplete_ = 0, inconsistent_ = 0, duplicates_ = 0;
};

}  // namespace signts::live
