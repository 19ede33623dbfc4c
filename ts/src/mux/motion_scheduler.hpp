// SPDX-License-Identifier: MIT
#pragma once
// Decides, slot by slot, whether a motion packet goes out now. Units are
// sent in order; unit n may start once t > PTS - 1 s + early guard and must
// be complete by PTS - late guard. A transport-buffer model (512 bytes,
// leak 2 Mbit/s; 13818-1 §2.4.2.3 TB_n) spreads the packets unless the
// deadline is less than half the window away. When free slots are plentiful
// (at least twice what the last second of motion needed) a unit waits until
// PTS - target_lead, so the PID's rate stays smooth instead of running a
// second ahead; when they are scarce it goes as early as the rules allow.
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "signts/ts/mux.hpp"
#include "signts/ts/pes.hpp"

namespace signts::ts::detail {

using core::Error;
using core::ErrorCode;
using core::Result;

struct SchedulerConfig {
  std::uint16_t pid = 0;
  std::int64_t start_ticks = 0;  ///< continuous 27 MHz time of offset 0
  std::int64_t early_guard = 0;  ///< ticks
  std::int64_t late_guard = 0;   ///< ticks
  bool insert = false;           ///< free slots are packet boundaries, not nulls (wording of errors)
  std::int64_t target_lead = 0;  ///< preferred start of a unit: PTS - target_lead (when room is plenty)
};

class MotionScheduler {
 public:
  MotionScheduler(UnitSource source, SchedulerConfig cfg);
  /// A slot at continuous time `t` is free: returns the packet to put there,
  /// or nullptr. `offset` converts continuous time to the wire PTS.
  Result<const Packet*> offer(std::int64_t t, std::int64_t offset);
  /// Called for every slot: fails when the current unit missed its deadline.
  Result<void> check_deadline(std::int64_t t, std::uint64_t packet_index, bool pmt_out);
  /// End of input: fails if units are left, unless `truncate` (then they are counted).
  Result<void> finish(std::int64_t t_end, bool truncate);
  void note_free_slot(std::int64_t t);  // for the needed/available figures
  bool done();
  MuxStats& stats() { return stats_; }

 private:
  struct Current {
    MotionUnit unit;
    std::int64_t pts = 0;  // continuous ticks
    std::vector<Packet> packets;
    std::size_t next = 0;
    std::int64_t first_arrival = 0;
  };
  Result<bool> load();  // next unit into current_; false at end
  bool tb_allows(std::int64_t t) const;
  bool room_is_plenty() const;
  std::string room_message(std::int64_t t);  // consumes units: only on the error path
  double seconds(std::int64_t ticks) const { return static_cast<double>(ticks - cfg_.start_ticks) / kPcrHz; }

  UnitSource source_;
  SchedulerConfig cfg_;
  PesPacketizer packetizer_;
  std::optional<Current> current_;
  std::vector<Packet> finished_;  // packets of the unit just completed
  bool exhausted_ = false;
  std::int64_t last_offset_90k_ = INT64_MIN;
  std::uint64_t unit_index_ = 0;
  double tb_fill_ = 0;  // bytes
  std::int64_t tb_time_ = 0;
  std::deque<std::int64_t> free_slots_;                            // times of free slots in the last second
  std::deque<std::pair<std::int64_t, std::size_t>> recent_units_;  // (pts, packets) of the last second
  MuxStats stats_;
};

}  // namespace signts::ts::detail
