// SPDX-License-Identifier: MIT
#pragma once
// Which datagrams may reach the receiver's session (private to live/,
// docs/format/udp.md §1.6 and §5): one sender at a time, and a new session
// only once it has proved itself.
//
// READ ME FIRST: the receiver locks onto the first sender (address and port)
// and ignores every other while the locked one is heard (another sender may
// take over once it has been silent for `silence`). Within the sender, a
// datagram with another session_id while the current session is alive does
// not end it: it is held as a candidate, and the candidate becomes the session
// only after `proof` datagrams of it with consecutive sequence numbers, which
// the receiver then takes in order. A candidate that breaks off is dropped
// (`stray`). So a few stray datagrams with a plausible header, from anyone,
// neither end the session nor cause a gap.
#include <chrono>
#include <cstdint>
#include <optional>
#include <vector>

#include "signts/core/bytes.hpp"

namespace signts::live::detail {

class SessionGate {
 public:
  using Clock = std::chrono::steady_clock;
  struct Sender {
    std::uint32_t address_be = 0;
    std::uint16_t port = 0;  ///< host order
    bool operator==(const Sender&) const = default;
  };
  enum class SenderVerdict { Locked, Switched, Other };
  enum class SessionVerdict { Continue, NewSession, Held };
  struct Held {
    std::vector<std::uint8_t> bytes;
    Clock::time_point at;
  };

  static constexpr std::chrono::milliseconds kSilence{500};
  static constexpr std::size_t kProof = 3;

  explicit SessionGate(std::chrono::milliseconds silence = kSilence, std::size_t proof = kProof)
      : silence_(silence), proof_(proof) {}

  /// Locked: the locked sender (or the first one, now locked); Switched: a new
  /// sender took over from one silent for `silence` (the session ends); Other:
  /// another sender while the locked one is heard (ignore the datagram).
  SenderVerdict sender(const Sender& from, Clock::time_point at);
  /// Whether `from` is another sender than the locked one while that one is heard.
  bool other(const Sender& from, Clock::time_point at) const {
    return locked_ && *locked_ != from && at - sender_heard_ < silence_;
  }
  /// For a datagram of the locked sender with `session_id` and `sequence`:
  /// Continue (the current session), NewSession (no session was live, it was
  /// silent for `silence`, or a candidate has just proved itself: take
  /// take_proven() first, then nothing more of this datagram, which is the
  /// last of them) or Held (kept as a candidate; do nothing).
  SessionVerdict session(std::optional<std::uint8_t> current, std::uint8_t session_id, std::uint16_t sequence,
                         core::ByteSpan bytes, Clock::time_point at);
  /// The datagrams of the candidate that proved itself, in arrival order.
  std::vector<Held> take_proven();
  /// Datagrams of candidates that broke off, plus those held now.
  std::uint64_t stray() const { return stray_ + candidate_.size(); }
  const std::optional<Sender>& locked() const { return locked_; }

 private:
  void drop_candidate();
  std::chrono::milliseconds silence_;
  std::size_t proof_;
  std::optional<Sender> locked_;
  Clock::time_point sender_heard_{};
  Clock::time_point session_heard_{};
  std::uint8_t candidate_id_ = 0;
  std::uint16_t candidate_next_ = 0;
  std::vector<Held> candidate_;
  std::uint64_t stray_ = 0;
};

}  // namespace signts::live::detail
