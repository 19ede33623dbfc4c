// SPDX-License-Identifier: MIT
#include "pmt_rewriter.hpp"

#include <algorithm>
#include <cstdio>

namespace signts::ts::detail {

using core::Error;
using core::ErrorCode;
using core::Result;

Result<PmtTable> add_motion_stream(const PmtTable& input, const MotionEs& es) {
  auto replaced = [&](std::uint16_t pid) {
    return std::find(es.replaces.begin(), es.replaces.end(), pid) != es.replaces.end();
  };
  for (const PmtStream& s : input.streams)
    if (s.pid == es.pid && !replaced(s.pid)) {
      char b[96];
      std::snprintf(b, sizeof b, "PID 0x%04X is already in use by programme %u", es.pid,
                    input.program_number);
      return Error(ErrorCode::PidInUse, b);
    }
  PmtTable out = input;
  out.version = static_cast<std::uint8_t>((input.version + 1) & 0x1F);  // §2.4.4.9: +1 mod 32 on any change
  out.current_next = true;
  std::erase_if(out.streams, [&](const PmtStream& s) { return replaced(s.pid); });
  PmtStream ours{kStreamTypePrivatePes, es.pid, {make_registration_descriptor(kMotionFormatId)}};
  if (es.max_bitrate_bps > 0) ours.descriptors.push_back(make_max_bitrate_descriptor(es.max_bitrate_bps));
  out.streams.push_back(std::move(ours));
  if (pmt_section_size(out) > 1024)
    return Error(ErrorCode::SectionTooLong,
                 "the PMT with the motion stream added would exceed one 1024-byte section");
  return out;
}

Result<void> PmtRewriter::set_input(const PmtTable& input, const MotionEs& es) {
  SIGNTS_ASSIGN_OR_RETURN(PmtTable table, add_motion_stream(input, es));
  SIGNTS_ASSIGN_OR_RETURN(std::vector<std::uint8_t> section, generate_pmt(table));
  if (section == section_) return {};
  if (!section_.empty() && table.version == version_) {  // new content under the version already sent
    table.version = static_cast<std::uint8_t>((version_ + 1) & 0x1F);
    SIGNTS_ASSIGN_OR_RETURN(section, generate_pmt(table));
  }
  version_ = table.version;
  ++versions_;
  section_ = std::move(section);
  return {};
}

Packet PmtRewriter::next_packet() {
  PacketFields f;
  f.pid = pid_;
  std::vector<std::uint8_t> payload;
  if (pos_ < current_.size()) {
    f.pusi = pos_ == 0;
    if (f.pusi) payload.push_back(0x00);  // pointer_field
    const std::size_t room = kMaxPayload - payload.size();
    const std::size_t n = std::min(room, current_.size() - pos_);
    payload.insert(payload.end(), current_.begin() + static_cast<std::ptrdiff_t>(pos_),
                   current_.begin() + static_cast<std::ptrdiff_t>(pos_ + n));
    pos_ += n;
    if (pos_ == current_.size() && counts_) first_out_ = true;
  }
  f.cc = cc_;
  cc_ = static_cast<std::uint8_t>((cc_ + 1) & 0x0F);
  std::size_t taken = 0;
  return build_packet(f, payload, taken, Fill::PayloadStuffing);  // an empty payload is 0xFF stuffing
}

Packet PmtRewriter::replace(std::span<const std::uint8_t, kPacketSize> in) {
  const bool pusi = (in[1] & 0x40) != 0;
  if (!started_ && !pusi) {
    Packet same;
    std::copy(in.begin(), in.end(), same.bytes.begin());
    cc_ = static_cast<std::uint8_t>(((in[3] & 0x0F) + 1) & 0x0F);
    cc_known_ = true;
    return same;
  }
  if (!cc_known_) {
    cc_ = in[3] & 0x0F;  // continue the input's counter
    cc_known_ = true;
  }
  if (pusi) {  // a new occurrence starts here
    current_ = section_;
    pos_ = 0;
    started_ = true;
    counts_ = pat_sent_;
  }
  return next_packet();
}

}  // namespace signts::ts::detail
