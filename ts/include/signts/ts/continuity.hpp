// SPDX-License-Identifier: MIT
#pragma once
// continuity_counter rules, ISO/IEC 13818-1 §2.4.3.3:
//  - 4 bits per PID, +1 mod 16 on every packet with a payload (afc 01/11);
//  - adaptation-field-only packets (afc 10) do not advance it;
//  - one duplicate packet (same CC, same payload) is legal;
//  - any other jump is an error unless discontinuity_indicator is set;
//  - null packets (PID 0x1FFF) are not checked.
#include <array>
#include <cstdint>
#include <vector>

#include "signts/ts/packet.hpp"

namespace signts::ts {

/// What check() found for one packet.
enum class CcStatus : std::uint8_t {
  NotChecked,     ///< null packet, or no payload (CC does not advance)
  First,          ///< first packet of the PID (or first after reset)
  Ok,             ///< CC = previous + 1
  Duplicate,      ///< same CC and payload as the previous packet: skip its payload
  Discontinuity,  ///< jump signalled by discontinuity_indicator: legal
  Error,          ///< unexpected jump (lost or reordered packets)
};

/// Tracks the continuity_counter of every PID (constant memory: a 16 KB
/// index and one state for each PID seen, at most 8192).
class ContinuityChecker {
 public:
  ContinuityChecker() : index_(kMaxPid + 1, 0) {}
  /// `borrow`: the packet's bytes stay where they are until keep_borrowed()
  /// (a caller that reads blocks in place: the checker points at the packet
  /// instead of copying it, for the duplicate test of the next one); call
  /// keep_borrowed() before that memory changes.
  CcStatus check(const PacketView& packet, bool borrow = false);
  /// Copies the packets check(..., true) only pointed at.
  void keep_borrowed();
  /// The common case of check(packet, true) in a few instructions, for a
  /// caller's per-packet fast path: a packet of a PID already seen, with a
  /// payload and no adaptation field (afc 01), the next CC and no
  /// discontinuity pending. True: done, as check() would have (status Ok).
  /// False: nothing changed; call check(). Not for the null PID.
  bool advance_borrowed(std::uint16_t pid, const std::uint8_t* packet) {
    const std::uint16_t i = index_[pid & kMaxPid];
    if (i == 0) return false;
    State& s = states_[i - 1u];
    const auto cc = static_cast<std::uint8_t>(packet[3] & 0x0F);
    if (!s.seen || s.discontinuity_pending || cc != ((s.last_cc + 1) & 0x0F)) return false;
    s.last_cc = cc;
    s.duplicate_seen = false;
    s.payload_size = kPacketSize - kHeaderSize;
    if (s.borrowed == nullptr) borrowing_.push_back(i);
    s.borrowed = packet;
    return true;
  }
  /// Forgets a PID (the next packet counts as First).
  void reset(std::uint16_t pid) {
    if (index_[pid & kMaxPid] == 0) return;
    State& s = states_[index_[pid & kMaxPid] - 1u];
    const std::uint32_t slot = s.payload_slot;
    s = State{};
    s.payload_slot = slot;
  }
  std::uint64_t errors() const { return errors_; }
  std::uint64_t duplicates() const { return duplicates_; }

 private:
  struct State {
    std::uint32_t payload_slot = 0;  // 1 + index into payloads_ (0: none yet)
    std::uint8_t payload_size = 0;
    std::uint8_t last_cc = 0;
    bool seen = false;
    bool duplicate_seen = false;
    bool discontinuity_pending = false;      // set by an AF-only packet with discontinuity_indicator
    const std::uint8_t* borrowed = nullptr;  // the last packet where the caller keeps it, else payloads_
  };
  State& state(std::uint16_t pid) {
    std::uint16_t& i = index_[pid & kMaxPid];
    if (i == 0) {
      states_.emplace_back();
      i = static_cast<std::uint16_t>(states_.size());
    }
    return states_[i - 1u];
  }
  std::vector<std::uint16_t> index_;  // 1 + index into states_ (0: PID not seen)
  std::vector<State> states_;
  // The last payload of each PID seen (duplicate detection compares bytes;
  // one slot per PID that carries payload, allocated on first sight).
  std::vector<std::array<std::uint8_t, kPacketSize>> payloads_;
  std::vector<std::uint32_t> borrowing_;  // states (1 + index) with a borrowed packet
  std::uint64_t errors_ = 0;
  std::uint64_t duplicates_ = 0;
};

}  // namespace signts::ts
