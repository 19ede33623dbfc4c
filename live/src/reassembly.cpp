// SPDX-License-Identifier: MIT
#include "signts/live/reassembly.hpp"

#include <algorithm>

namespace signts::live {

// ---- SequenceWindow: docs/format/udp.md §4 "Datagrams" ----------------------
// bits_[n % kWindow] says whether n arrived, for n in (highest_ - kWindow, highest_].

void SequenceWindow::advance_to(std::int64_t n) {
  std::int64_t from = highest_ + 1;
  if (n - highest_ > kWindow) {  // everything in the window leaves at once
    for (std::int64_t m = highest_ - kWindow + 1; m <= highest_; ++m)
      if (m >= first_ && !seen(m)) ++lost_;
    bits_.reset();
    // Numbers above the old window that also leave before n: never seen.
    const std::int64_t leave_end = n - kWindow;  // last number leaving the new window
    if (leave_end > highest_) lost_ += static_cast<std::uint64_t>(leave_end - highest_);
    highest_ = n;
    return;
  }
  for (std::int64_t m = from; m <= n; ++m) {
    const std::int64_t old = m - kWindow;  // shares the bit with m, leaves the window now
    if (old >= first_ && !seen(old)) ++lost_;
    bits_[static_cast<std::size_t>(m % kWindow)] = false;
  }
  highest_ = n;
}

SequenceVerdict SequenceWindow::arrive(std::uint16_t sequence, std::int64_t* unwrapped) {
  // Unwrapped numbers start at 65536 so that the window arithmetic never goes negative.
  const std::int64_t n = started_ ? unwrap16(sequence, highest_) : 65536 + sequence;
  if (unwrapped) *unwrapped = n;
  if (!started_) {
    started_ = true;
    first_ = highest_ = n;
    bits_[static_cast<std::size_t>(n % kWindow)] = true;
    distinct_ = 1;
    return SequenceVerdict::New;
  }
  if (n > highest_ + kWindow) {
    // Far ahead: an outage of over 1024 datagrams, or one corrupt or forged
    // number. Taken once a second datagram comes within the window after it.
    if (!(jump_ && n > *jump_ && n - *jump_ <= kWindow)) {
      jump_ = n;
      return SequenceVerdict::Jump;
    }
    jump_.reset();
  }
  if (n > highest_) {
    advance_to(n);
  } else if (n <= highest_ - kWindow) {
    return SequenceVerdict::Late;
  } else if (seen(n) && n >= first_) {
    return SequenceVerdict::Duplicate;
  }
  if (n < first_) first_ = n;  // an earlier datagram overtaken by the first one we saw
  bits_[static_cast<std::size_t>(n % kWindow)] = true;
  ++distinct_;
  return SequenceVerdict::New;
}

std::uint64_t SequenceWindow::lost_final() const {
  if (!started_) return 0;
  std::uint64_t holes = 0;
  for (std::int64_t m = std::max(first_, highest_ - kWindow + 1); m <= highest_; ++m)
    if (!seen(m)) ++holes;
  return lost_ + holes;
}

// ---- Reassembler: docs/format/udp.md §3 -------------------------------------

void Reassembler::drop(Slot& s) {
  if (s.used) ++incomplete_;
  s = Slot{};
}

void Reassembler::reset() {
  for (Slot& s : slots_) drop(s);
}

Reassembler::Slot* Reassembler::slot_for(std::int64_t base, const DatagramHeader& h) {
  for (Slot& s : slots_)
    if (s.used && s.base == base) return &s;
  // Units far older than this one lost a fragment for good.
  for (Slot& s : slots_)
    if (s.used && base - s.base > kMaxAge) drop(s);
  Slot* free_slot = nullptr;
  for (Slot& s : slots_)
    if (!s.used) free_slot = free_slot ? free_slot : &s;
  if (!free_slot) {
    free_slot = &*std::min_element(slots_.begin(), slots_.end(),
                                   [](const Slot& a, const Slot& b) { return a.base < b.base; });
    drop(*free_slot);
  }
  free_slot->used = true;
  free_slot->base = base;
  free_slot->frame_number = h.frame_number;
  free_slot->count = h.fragment_count;
  free_slot->parts.assign(h.fragment_count, {});
  free_slot->got.assign(h.fragment_count, false);
  return free_slot;
}

std::optional<CompleteUnit> Reassembler::push(const DatagramHeader& h, std::int64_t sequence,
                                              core::ByteSpan payload) {
  const std::int64_t base = sequence - h.fragment_index;
  Slot* s = slot_for(base, h);
  if (s->count != h.fragment_count || s->frame_number != h.frame_number) {
    ++inconsistent_;
    drop(*s);
    return std::nullopt;
  }
  if (s->got[h.fragment_index]) {
    ++duplicates_;
    return std::nullopt;
  }
  s->got[h.fragment_index] = true;
  s->parts[h.fragment_index].assign(payload.begin(), payload.end());
  if (++s->have < s->count) return std::nullopt;
  CompleteUnit u;
  u.first_sequence = base;
  u.frame_number = s->frame_number;
  for (const auto& p : s->parts) u.bytes.insert(u.bytes.end(), p.begin(), p.end());
  *s = Slot{};
  return u;
}

}  // namespace signts::live
