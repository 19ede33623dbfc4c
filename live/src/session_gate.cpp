// SPDX-License-Identifier: MIT
#include "session_gate.hpp"

#include <utility>

namespace signts::live::detail {

SessionGate::SenderVerdict SessionGate::sender(const Sender& from, Clock::time_point at) {
  if (other(from, at)) return SenderVerdict::Other;
  const bool switched = locked_ && *locked_ != from;
  if (switched) drop_candidate();
  locked_ = from;
  sender_heard_ = at;
  return switched ? SenderVerdict::Switched : SenderVerdict::Locked;
}

SessionGate::SessionVerdict SessionGate::session(std::optional<std::uint8_t> current, std::uint8_t session_id,
                                                 std::uint16_t sequence, core::ByteSpan bytes,
                                                 Clock::time_point at) {
  if (current && *current == session_id) {
    session_heard_ = at;
    return SessionVerdict::Continue;
  }
  if (!current || at - session_heard_ >= silence_) {
    drop_candidate();
    session_heard_ = at;
    return SessionVerdict::NewSession;
  }
  const bool continues = !candidate_.empty() && candidate_id_ == session_id && sequence == candidate_next_;
  if (!continues) drop_candidate();
  candidate_id_ = session_id;
  candidate_next_ = static_cast<std::uint16_t>(sequence + 1);
  candidate_.push_back(Held{{bytes.begin(), bytes.end()}, at});
  if (candidate_.size() < proof_) return SessionVerdict::Held;
  session_heard_ = at;
  return SessionVerdict::NewSession;
}

std::vector<SessionGate::Held> SessionGate::take_proven() { return std::exchange(candidate_, {}); }

void SessionGate::drop_candidate() {
  stray_ += candidate_.size();
  candidate_.clear();
}

}  // namespace signts::live::detail
