// SPDX-License-Identifier: MIT
#include "signts/ts/continuity.hpp"

#include <cstring>

namespace signts::ts {

namespace {
// Fingerprint of a payload for duplicate detection: a multiply-xor hash over
// 8-byte words (duplicates are bit-identical, so any good mix will do).
std::uint64_t fingerprint(std::span<const std::uint8_t> bytes) {
  std::uint64_t h = 0x9E3779B97F4A7C15ull ^ bytes.size();
  std::size_t i = 0;
  for (; i + 8 <= bytes.size(); i += 8) {
    std::uint64_t w;
    std::memcpy(&w, bytes.data() + i, 8);
    h = (h ^ w) * 0xFF51AFD7ED558CCDull;
    h ^= h >> 32;
  }
  for (; i < bytes.size(); ++i) h = (h ^ bytes[i]) * 0x100000001B3ull;
  return h;
}
}  // namespace

CcStatus ContinuityChecker::check(const PacketView& p) {
  if (p.pid() == kNullPid) return CcStatus::NotChecked;
  State& s = state_[p.pid()];
  if (!p.has_payload()) {  // §2.4.3.3: afc 10 does not increment
    if (p.discontinuity_indicator()) s.discontinuity_pending = true;
    return CcStatus::NotChecked;
  }
  const std::uint64_t hash = fingerprint(p.payload());
  CcStatus status;
  if (!s.seen) {
    status = CcStatus::First;
  } else if (p.discontinuity_indicator() || s.discontinuity_pending) {
    status = CcStatus::Discontinuity;
  } else if (p.cc() == ((s.last_cc + 1) & 0x0F)) {
    status = CcStatus::Ok;
  } else if (p.cc() == s.last_cc && !s.duplicate_seen && hash == s.payload_hash) {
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
  s.payload_hash = hash;
  return status;
}

}  // namespace signts::ts
