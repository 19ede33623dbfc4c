// SPDX-License-Identifier: MIT
#include "signts/ts/pes.hpp"

namespace signts::ts {

std::size_t PesAssembler::bounded_size() const {
  if (buf_.size() < 6) return 0;
  const std::size_t len = static_cast<std::size_t>((buf_[4] << 8) | buf_[5]);  // PES_packet_length
  return len == 0 ? 0 : 6 + len;
}

void PesAssembler::drop() {
  if (active_) ++stats_.pes_dropped;
  active_ = false;
  buf_.clear();
}

void PesAssembler::finish(std::vector<PesPacket>& out) {
  auto header = parse_pes_header(buf_);
  if (!header) {
    drop();
    return;
  }
  const std::size_t end = bounded_size() != 0 ? bounded_size() : buf_.size();
  PesPacket pes;
  pes.header = *header;
  pes.payload.assign(buf_.begin() + static_cast<std::ptrdiff_t>(header->header_size),
                     buf_.begin() + static_cast<std::ptrdiff_t>(end));
  pes.first_packet_index = first_index_;
  pes.last_packet_index = last_index_;
  ++stats_.pes_complete;
  active_ = false;
  buf_.clear();
  out.push_back(std::move(pes));
}

void PesAssembler::append(std::span<const std::uint8_t> bytes, std::uint64_t index,
                          std::vector<PesPacket>& out) {
  buf_.insert(buf_.end(), bytes.begin(), bytes.end());
  last_index_ = index;
  if (buf_.size() >= 3 && (buf_[0] != 0 || buf_[1] != 0 || buf_[2] != 1)) return drop();  // not a PES start
  if (buf_.size() > max_size_) return drop();
  const std::size_t want = bounded_size();
  if (want != 0 && buf_.size() >= want) {
    buf_.resize(want);  // bytes after the PES in its last packet are not ours
    finish(out);
  }
}

void PesAssembler::feed(const PacketView& p, std::uint64_t index, CcStatus cc, std::vector<PesPacket>& out) {
  if (cc == CcStatus::Duplicate) return;  // §2.4.3.3: a duplicate carries nothing new
  if (p.transport_error()) {
    ++stats_.transport_errors;
    return drop();
  }
  if (p.scrambling() != 0) {
    ++stats_.scrambled;
    return drop();
  }
  if (cc == CcStatus::Error) {
    ++stats_.cc_errors;
    if (!active_ && !p.pusi() && p.has_payload()) ++stats_.pes_dropped;  // the start of this PES was lost
    drop();
  }
  if (!p.has_payload()) return;
  if (p.pusi()) {
    if (active_) {
      if (bounded_size() == 0 && buf_.size() >= 6)
        finish(out);  // unbounded PES ends here
      else
        drop();  // bounded PES came up short
    }
    active_ = true;
    first_index_ = index;
    buf_.clear();
    return append(p.payload(), index, out);
  }
  if (!active_) {
    ++stats_.packets_before_start;
    return;
  }
  append(p.payload(), index, out);
}

void PesAssembler::flush(std::vector<PesPacket>& out) {
  if (active_ && bounded_size() == 0 && buf_.size() >= 6) return finish(out);
  drop();
}

}  // namespace signts::ts
