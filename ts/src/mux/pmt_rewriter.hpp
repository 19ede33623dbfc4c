// SPDX-License-Identifier: MIT
#pragma once
// Rewrites the chosen programme's PMT PID: every PMT occurrence is replaced
// by the new PMT (input PMT + our ES, version + 1 mod 32, CRC recomputed) in
// the same slots; packets the new section needs beyond the old slots are
// handed out as "extras" for the next free slots. CC runs on from the input.
#include <cstdint>
#include <optional>
#include <vector>

#include "signts/ts/packet.hpp"
#include "signts/ts/psi_tables.hpp"

namespace signts::ts::detail {

using core::Error;
using core::ErrorCode;
using core::Result;

struct MotionEs {
  std::uint16_t pid = 0;
  double max_bitrate_bps = 0;           ///< 0: no maximum_bitrate_descriptor
  std::vector<std::uint16_t> replaces;  ///< streams taken out of the PMT (MuxConfig::replace_motion)
};

/// The input PMT, less the streams `es.replaces` names, plus our ES: stream_type 0x06, registration 'SGNT',
/// maximum_bitrate_descriptor; version + 1 mod 32. Errors: PidInUse, SectionTooLong.
Result<PmtTable> add_motion_stream(const PmtTable& input, const MotionEs& es);

class PmtRewriter {
 public:
  explicit PmtRewriter(std::uint16_t pmt_pid) : pid_(pmt_pid) {}
  /// Sets the table for occurrences from now on. Its version is the input's + 1,
  /// or one more where that is the version already sent with other content (an
  /// input whose PMT changed without a new version: receivers must see the change).
  /// Errors: see add_motion_stream.
  Result<void> set_input(const PmtTable& input, const MotionEs& es);
  /// The programme's PMT moved to another PID (a PAT change): occurrences from
  /// now on go there, their continuity counter continuing the input's on that
  /// PID; what was left of the occurrence being sent is dropped.
  void move_to(std::uint16_t pmt_pid) {
    pid_ = pmt_pid;
    started_ = false;
    cc_known_ = false;
    pos_ = current_.size();
  }
  std::uint16_t pid() const { return pid_; }
  /// The packet replacing an input packet of the PMT PID. Packets before the
  /// first section start (the tail of a section begun before the input) pass unchanged.
  Packet replace(std::span<const std::uint8_t, kPacketSize> input);
  /// Bytes of the occurrence being sent remain (a PMT that changed meanwhile
  /// goes out whole at its next occurrence, not into this one).
  bool has_extra() const { return started_ && pos_ < current_.size(); }
  Packet take_extra() { return next_packet(); }
  /// Called when a PAT section start has gone out: only a PMT sent after it
  /// counts, since a receiver needs the PAT before it looks at a PMT.
  void pat_sent() { pat_sent_ = true; }
  /// True once one whole new PMT has gone out after a PAT.
  bool first_out() const { return first_out_; }
  std::uint64_t versions() const { return versions_; }

 private:
  Packet next_packet();
  std::uint16_t pid_;
  std::vector<std::uint8_t> section_;  // the new PMT section
  std::vector<std::uint8_t> current_;  // section of the occurrence being sent
  std::size_t pos_ = 0;                // bytes of current_ sent
  std::uint8_t cc_ = 0;
  bool started_ = false;
  bool cc_known_ = false;
  bool first_out_ = false;
  bool pat_sent_ = false;
  bool counts_ = false;  // the current occurrence started after a PAT
  std::uint64_t versions_ = 0;
  std::uint8_t version_ = 0;  // of section_
};

}  // namespace signts::ts::detail
