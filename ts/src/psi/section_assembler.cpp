// SPDX-License-Identifier: MIT
#include <string>

#include "signts/core/crc32.hpp"
#include "signts/ts/section.hpp"

namespace signts::ts {

using core::Error;
using core::ErrorCode;
using core::Result;

Result<void> validate_section(std::span<const std::uint8_t> s) {
  if (s.size() < 3) return Error(ErrorCode::Truncated, "section header");
  const std::size_t len = section_length_field(s);
  if (3 + len > s.size())
    return Error(ErrorCode::BadSection, "section_length " + std::to_string(len) + " past the buffer");
  const bool psi = s[0] <= 0x02;  // PAT, CAT, PMT: §2.4.4.4 limits section_length to 1021
  if (len > (psi ? kMaxPsiSectionSize - 3 : kMaxPrivateSectionSize - 3))
    return Error(ErrorCode::BadSection, "section_length " + std::to_string(len) + " over the limit");
  if ((s[1] & 0x80) == 0) return {};  // short form: no CRC
  if (len < 9) return Error(ErrorCode::BadSection, "long-form section too short for header and CRC");
  if (core::crc32_mpeg2(s.first(3 + len)) != 0)
    return Error(ErrorCode::CrcMismatch, "section CRC_32 mismatch");
  return {};
}

void SectionAssembler::drop() {
  if (active_) ++stats_.dropped;
  active_ = false;
  buf_.clear();
}

bool SectionAssembler::repair(std::vector<Section>& out) {
  const std::size_t size = damaged_.back().size();
  std::vector<const std::vector<std::uint8_t>*> copies;
  for (const auto& d : damaged_)
    if (d.size() == size) copies.push_back(&d);
  if (copies.size() < kRepairMinCopies) return false;
  std::vector<std::uint8_t> vote(size);
  for (std::size_t i = 0; i < size; ++i) {
    // Boyer-Moore majority, then a count: the byte needs more than half the votes.
    std::uint8_t candidate = 0;
    std::size_t weight = 0;
    for (const auto* c : copies) {
      if (weight == 0) candidate = (*c)[i];
      if ((*c)[i] == candidate)
        ++weight;
      else
        --weight;
    }
    std::size_t votes = 0;
    for (const auto* c : copies) votes += (*c)[i] == candidate;
    if (2 * votes <= copies.size()) return false;
    vote[i] = candidate;
  }
  if (!validate_section(vote)) return false;
  ++stats_.repaired;
  ++stats_.sections;
  out.push_back(Section{std::move(vote), first_index_, true});
  damaged_.clear();
  return true;
}

void SectionAssembler::complete(std::vector<Section>& out) {
  auto ok = validate_section(buf_);
  active_ = false;
  if (!ok) {
    const bool crc = ok.error().code == ErrorCode::CrcMismatch;
    ++(crc ? stats_.crc_errors : stats_.bad_sections);
    if (crc) {
      if (damaged_.size() == kRepairCopies) damaged_.erase(damaged_.begin());
      damaged_.push_back(std::move(buf_));
      repair(out);
    }
    buf_.clear();
    return;
  }
  damaged_.clear();
  ++stats_.sections;
  out.push_back(Section{std::move(buf_), first_index_});
  buf_.clear();
}

// Appends bytes of the current section (starting one if needed) from `data`.
bool SectionAssembler::consume(std::span<const std::uint8_t>& data, std::vector<Section>& out) {
  if (!active_) {
    if (data[0] == 0xFF) return false;  // stuffing: the rest of the packet is 0xFF
    active_ = true;
    first_index_ = index_;
    buf_.clear();
  }
  const std::size_t need = buf_.size() < 3 ? 3 : 3 + section_length_field(buf_);
  const std::size_t take = std::min(need - buf_.size(), data.size());
  buf_.insert(buf_.end(), data.begin(), data.begin() + static_cast<std::ptrdiff_t>(take));
  data = data.subspan(take);
  if (buf_.size() < 3) return true;
  if (3 + section_length_field(buf_) > kMaxPrivateSectionSize) {
    ++stats_.bad_sections;
    active_ = false;
    buf_.clear();
    return false;
  }
  if (buf_.size() == 3 + section_length_field(buf_)) complete(out);
  return true;
}

void SectionAssembler::feed(const PacketView& p, std::uint64_t index, CcStatus cc,
                            std::vector<Section>& out) {
  if (cc == CcStatus::Duplicate) return;
  if (p.transport_error() || p.scrambling() != 0) return drop();
  if (cc == CcStatus::Error) drop();
  std::span<const std::uint8_t> data = p.payload();
  if (data.empty()) return;
  index_ = index;
  if (!p.pusi()) {
    while (active_ && !data.empty() && consume(data, out)) {
    }
    return;
  }
  const std::size_t pointer = data[0];  // pointer_field, §2.4.4.2
  if (1 + pointer > data.size()) {
    ++stats_.bad_sections;
    return drop();
  }
  std::span<const std::uint8_t> tail = data.subspan(1, pointer);
  while (active_ && !tail.empty() && consume(tail, out)) {
  }
  if (active_) drop();  // the previous section should have ended before the pointer
  data = data.subspan(1 + pointer);
  while (!data.empty() && consume(data, out)) {
  }
}

void SectionPacketizer::packetize(std::span<const std::uint8_t> section, std::vector<Packet>& out) {
  std::vector<std::uint8_t> payload;
  payload.reserve(section.size() + 1);
  payload.push_back(0);  // pointer_field: the section starts right after it
  payload.insert(payload.end(), section.begin(), section.end());
  std::span<const std::uint8_t> rest(payload);
  bool first = true;
  while (!rest.empty()) {
    PacketFields f;
    f.pid = pid_;
    f.pusi = first;
    f.cc = cc_;
    std::size_t taken = 0;
    out.push_back(build_packet(f, rest, taken, Fill::PayloadStuffing));
    rest = rest.subspan(taken);
    cc_ = static_cast<std::uint8_t>((cc_ + 1) & 0x0F);
    first = false;
  }
}

}  // namespace signts::ts
