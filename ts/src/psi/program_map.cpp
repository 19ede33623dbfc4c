// SPDX-License-Identifier: MIT
#include "signts/ts/program_map.hpp"

namespace signts::ts {

std::string_view to_string(PidKind kind) {
  switch (kind) {
    case PidKind::Pat:
      return "pat";
    case PidKind::Cat:
      return "cat";
    case PidKind::Pmt:
      return "pmt";
    case PidKind::Nit:
      return "nit";
    case PidKind::Si:
      return "si";
    case PidKind::Ca:
      return "ca";
    case PidKind::Pcr:
      return "pcr";
    case PidKind::Video:
      return "video";
    case PidKind::Audio:
      return "audio";
    case PidKind::Subtitle:
      return "subtitle";
    case PidKind::Data:
      return "data";
    case PidKind::Motion:
      return "motion";
    case PidKind::Other:
      return "other";
    case PidKind::Null:
      return "null";
    case PidKind::Unreferenced:
      return "unreferenced";
  }
  return "unreferenced";
}

struct ProgramMap::PidState {
  SectionAssembler assembler;
};

ProgramMap::ProgramMap() {
  psi_[kPatPid] = std::make_unique<PidState>();
  rebuild_kinds();
}
ProgramMap::~ProgramMap() = default;
ProgramMap::ProgramMap(ProgramMap&&) noexcept = default;
ProgramMap& ProgramMap::operator=(ProgramMap&&) noexcept = default;

bool ProgramMap::feed(const PacketView& p, std::uint64_t index, CcStatus cc) {
  scratch_.clear();
  if (p.pid() != kPatPid && !psi_pid_[p.pid() & kMaxPid]) return false;  // not a PSI PID: the common case
  auto it = psi_.find(p.pid());
  if (it == psi_.end()) return false;
  const std::uint64_t before = stats_.pat_versions + stats_.pmt_versions;
  const SectionAssemblerStats before_stats = it->second->assembler.stats();
  it->second->assembler.feed(p, index, cc, scratch_);
  stats_.crc_errors += it->second->assembler.stats().crc_errors - before_stats.crc_errors;
  stats_.repaired_sections += it->second->assembler.stats().repaired - before_stats.repaired;
  for (const Section& s : scratch_) on_section(p.pid(), s);
  return stats_.pat_versions + stats_.pmt_versions != before;
}

void ProgramMap::on_section(std::uint16_t pid, const Section& s) {
  if (!s.syntax_indicator() || (s.bytes[5] & 0x01) == 0) return;  // current_next_indicator = 0: not yet valid
  if (pid == kPatPid && s.table_id() == 0x00) on_pat(s);
  if (pid != kPatPid && s.table_id() == 0x02) on_pmt(s);
}

void ProgramMap::on_pat(const Section& s) {
  ++stats_.pat_sections;
  if (s.bytes == pat_bytes_) return;
  auto pat = decode_pat(s.bytes);
  if (!pat) {
    ++stats_.bad_tables;
    return;
  }
  pat_bytes_ = s.bytes;
  pat_ = std::move(*pat);
  ++stats_.pat_versions;
  for (const PatProgram& prog : pat_->programs)
    if (prog.program_number != 0 && !psi_.count(prog.pid)) {
      psi_[prog.pid] = std::make_unique<PidState>();
      psi_pid_[prog.pid & kMaxPid] = true;
    }
  rebuild_kinds();
}

void ProgramMap::on_pmt(const Section& s) {
  const std::uint16_t program = s.table_id_extension();
  auto& last = pmt_bytes_[program];
  if (s.bytes == last) return;
  auto pmt = decode_pmt(s.bytes);
  if (!pmt) {
    ++stats_.bad_tables;
    return;
  }
  last = s.bytes;
  pmts_[program] = std::move(*pmt);
  ++stats_.pmt_versions;
  rebuild_kinds();
}

const PmtTable* ProgramMap::pmt(std::uint16_t program_number) const {
  auto it = pmts_.find(program_number);
  return it == pmts_.end() ? nullptr : &it->second;
}

std::optional<std::uint16_t> ProgramMap::pmt_pid(std::uint16_t program_number) const {
  if (!pat_) return std::nullopt;
  for (const PatProgram& p : pat_->programs)
    if (p.program_number == program_number && program_number != 0) return p.pid;
  return std::nullopt;
}

PidKind ProgramMap::kind(std::uint16_t pid) const { return kinds_[pid & kMaxPid]; }
std::uint16_t ProgramMap::program_of(std::uint16_t pid) const { return programs_[pid & kMaxPid]; }

namespace {
PidKind kind_of(const PmtStream& es) {
  switch (classify_stream(es)) {
    case StreamKind::Video:
      return PidKind::Video;
    case StreamKind::Audio:
      return PidKind::Audio;
    case StreamKind::Subtitle:
      return PidKind::Subtitle;
    case StreamKind::Data:
      return PidKind::Data;
    case StreamKind::Motion:
      return PidKind::Motion;
    case StreamKind::Other:
      return PidKind::Other;
  }
  return PidKind::Other;
}

// CA_descriptor (tag 0x09): CA_system_ID 16, reserved 3, CA_PID 13.
void mark_ca(const std::vector<Descriptor>& list, std::array<PidKind, kMaxPid + 1>& kinds) {
  for (const Descriptor& d : list)
    if (d.tag == 0x09 && d.data.size() >= 4) kinds[((d.data[2] & 0x1F) << 8) | d.data[3]] = PidKind::Ca;
}
}  // namespace

void ProgramMap::rebuild_kinds() {
  kinds_.fill(PidKind::Unreferenced);
  programs_.fill(0);
  for (std::uint16_t pid = 0x10; pid <= 0x1F; ++pid) kinds_[pid] = PidKind::Si;  // DVB SI, EN 300 468
  kinds_[0x1FFB] = PidKind::Si;                                                  // ATSC base PID
  if (pat_)
    for (const PatProgram& p : pat_->programs) {
      kinds_[p.pid] = p.program_number == 0 ? PidKind::Nit : PidKind::Pmt;
      programs_[p.pid] = p.program_number;
    }
  for (const auto& [program, pmt] : pmts_) {
    mark_ca(pmt.descriptors, kinds_);
    if (pmt.pcr_pid != kNullPid && kinds_[pmt.pcr_pid] == PidKind::Unreferenced) {
      kinds_[pmt.pcr_pid] = PidKind::Pcr;
      programs_[pmt.pcr_pid] = program;
    }
    for (const PmtStream& es : pmt.streams) {
      kinds_[es.pid] = kind_of(es);
      programs_[es.pid] = program;
      mark_ca(es.descriptors, kinds_);
    }
  }
  kinds_[kPatPid] = PidKind::Pat;
  kinds_[0x0001] = PidKind::Cat;
  kinds_[kNullPid] = PidKind::Null;
}

}  // namespace signts::ts
