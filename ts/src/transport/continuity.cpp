// SPDX-License-Identifier: MIT
#include "signts/ts/continuity.hpp"

#include <cstring>

namespace signts::ts {

CcStatus ContinuityChecker::check(const PacketView& p, bool borrow) {
  if (p.pid() == kNullPid) return CcStatus::NotChecked;
  State& s = state(p.pid());
  if (!p.has_payload()) {  // §2.4.3.3: afc 10 does not increment
    if (p.discontinuity_indicator()) s.discontinuity_pending = true;
    return CcStatus::NotChecked;
  }
  const auto payload = p.payload();
  CcStatus status;
  if (!s.seen) {
    status = CcStatus::First;
  } else if (p.discontinuity_indicator() || s.discontinuity_pending) {
    status = CcStatus::Discontinuity;
  } else if (p.cc() == ((s.last_cc + 1) & 0x0F)) {
    status = CcStatus::Ok;
  } else if (p.cc() == s.last_cc && !s.duplicate_seen && s.payload_slot != 0 &&
             s.payload_size == payload.size() &&
             std::memcmp((s.borrowed ? s.borrowed : payloads_[s.payload_slot - 1].data()) +
                             (kPacketSize - payload.size()),
                         payload.data(), payload.size()) == 0) {
    s.duplicate_seen = true;
    ++duplicates_;
    return CcStatus::Duplicate;
  } else {
    status = CcStatus::Error;
    ++errors_;
  }
  s.seen = true;
  s.last_cc = p.cc();
  s.duplicate_seen = false;
  s.discontinuity_pending = false;
  if (s.payload_slot == 0) {
    payloads_.emplace_back();
    s.payload_slot = static_cast<std::uint32_t>(payloads_.size());
  }
  s.payload_size = static_cast<std::uint8_t>(payload.size());
  if (borrow) {  // where the caller keeps it, until keep_borrowed()
    if (s.borrowed == nullptr) borrowing_.push_back(index_[p.pid() & kMaxPid]);
    s.borrowed = p.bytes().data();
    return status;
  }
  // The whole packet, a constant 188 bytes (a few vector moves, where a copy
  // of the payload's variable length was a rep movsb per packet, a sixth of
  // `signts bitrate`); the payload is its last payload_size bytes.
  s.borrowed = nullptr;
  std::memcpy(payloads_[s.payload_slot - 1].data(), p.bytes().data(), kPacketSize);
  return status;
}

// Copying every packet read the two cache lines after its header, which
// nothing else needs (a quarter of `signts bitrate`'s main thread): a reader
// of blocks lends the packets and this copies only the last of each PID, once a block.
void ContinuityChecker::keep_borrowed() {
  for (const std::uint32_t i : borrowing_) {
    State& s = states_[i - 1u];
    if (s.borrowed == nullptr) continue;
    std::memcpy(payloads_[s.payload_slot - 1].data(), s.borrowed, kPacketSize);
    s.borrowed = nullptr;
  }
  borrowing_.clear();
}

}  // namespace signts::ts
