// SPDX-License-Identifier: MIT
#pragma once
// Follows the PAT and every PMT it announces, packet by packet, and names
// each PID from what PSI says about it.
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "signts/ts/continuity.hpp"
#include "signts/ts/psi_tables.hpp"
#include "signts/ts/section.hpp"

namespace signts::ts {

/// What a PID carries, as far as PSI tells (and the well-known PIDs).
enum class PidKind : std::uint8_t {
  Pat,
  Cat,
  Pmt,
  Nit,
  Si,
  Ca,
  Pcr,
  Video,
  Audio,
  Subtitle,
  Data,
  Motion,
  Other,
  Null,
  Unreferenced,
};
std::string_view to_string(PidKind kind);

/// Counters of PSI trouble (stream anomalies).
struct ProgramMapStats {
  std::uint64_t pat_sections = 0;  ///< PAT sections received (repeats included)
  std::uint64_t pat_versions = 0;  ///< distinct PATs decoded
  std::uint64_t pmt_versions = 0;  ///< distinct PMTs decoded
  std::uint64_t bad_tables = 0;    ///< sections with a good CRC that libdvbpsi refused
  std::uint64_t crc_errors = 0;
  /// PAT/PMT sections rebuilt by majority vote from copies that all failed
  /// their CRC (SectionAssembler); a damaged capture, reported as a warning.
  std::uint64_t repaired_sections = 0;
};

/// Watches PID 0 and the PMT PIDs the PAT lists. Decodes a table only when
/// its section bytes change. Memory: one assembler per PSI PID.
class ProgramMap {
 public:
  ProgramMap();
  ~ProgramMap();
  ProgramMap(ProgramMap&&) noexcept;
  ProgramMap& operator=(ProgramMap&&) noexcept;

  /// Feeds any packet; returns true when the PAT or a PMT changed.
  bool feed(const PacketView& packet, std::uint64_t packet_index, CcStatus cc);

  const std::optional<PatTable>& pat() const { return pat_; }
  /// The current PMT of a programme, or nullptr if not seen yet.
  const PmtTable* pmt(std::uint16_t program_number) const;
  /// All PMTs seen, by programme number.
  const std::map<std::uint16_t, PmtTable>& pmts() const { return pmts_; }
  /// PMT PID of a programme according to the PAT, if listed.
  std::optional<std::uint16_t> pmt_pid(std::uint16_t program_number) const;
  bool is_pmt_pid(std::uint16_t pid) const { return pid != kPatPid && psi_pid_[pid & kMaxPid]; }
  /// Kind of a PID from PSI seen so far.
  PidKind kind(std::uint16_t pid) const;
  /// Programme that references a PID (ES, PCR or PMT), or 0.
  std::uint16_t program_of(std::uint16_t pid) const;
  const ProgramMapStats& stats() const { return stats_; }
  /// Sections completed by the last feed() call (valid until the next one).
  const std::vector<Section>& last_sections() const { return scratch_; }

 private:
  void on_section(std::uint16_t pid, const Section& s);
  void on_pat(const Section& s);
  void on_pmt(const Section& s);
  void rebuild_kinds();

  struct PidState;
  std::map<std::uint16_t, std::unique_ptr<PidState>> psi_;  // PID 0 and PMT PIDs
  std::optional<PatTable> pat_;
  std::vector<std::uint8_t> pat_bytes_;
  std::map<std::uint16_t, PmtTable> pmts_;
  std::map<std::uint16_t, std::vector<std::uint8_t>> pmt_bytes_;
  std::array<PidKind, kMaxPid + 1> kinds_{};
  std::array<bool, kMaxPid + 1> psi_pid_{};  // a key of psi_ other than PID 0 (O(1) is_pmt_pid)
  std::array<std::uint16_t, kMaxPid + 1> programs_{};
  std::vector<Section> scratch_;
  ProgramMapStats stats_;
};

}  // namespace signts::ts
