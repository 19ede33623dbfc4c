// SPDX-License-Identifier: MIT
// The mux loop (run) and the public entry points (see mux_engine.hpp).
#include "mux_engine.hpp"

#include <array>
#include <cstring>

namespace signts::ts::detail {

Result<void> MuxEngine::on_read(const Slot& s) {
  const std::uint16_t pid = s.pid();
  if (probed_ && pid == pid_ && !dropped(pid)) {
    if (live_ == nullptr)
      return Error(ErrorCode::PidInUse, "PID " + hex_pid(pid) + " already carries packets in the input",
                   core::Location::at_packet(s.index, s.byte_offset));
    // Live, the service stays on air: the input's packets on our PID become
    // null packets from here on, as a motion stream taken out (--replace-motion).
    free_[pid] = true;
    ++nulls_ahead_;  // add_record() counted this one as not free
    if (pid != clock_src_.pid) watch_[pid] = 0;
    stats_.warnings.push_back(
        "packet " + std::to_string(s.index) + ": the input began to carry PID " + hex_pid(pid) +
        ", the motion's: its packets are replaced by null packets (--pid chooses another)");
    return {};
  }
  const bool psi_pid = pid == kPatPid || psi_.is_pmt_pid(pid);
  if (!psi_pid && probed_ && pid != clock_src_.pid) return {};  // nothing to learn from this packet
  if (!psi_pid && probed_ && !clock_src_.from_pts) {            // the clock PID: only a PCR matters
    const std::uint8_t* b = s.rec + s.prefix;
    if ((b[3] & 0x20) == 0 || b[4] == 0 || (b[5] & 0x10) == 0) return {};  // no PCR_flag: no PCR
  }
  auto view = PacketView::parse(s.packet());
  if (!view) return {};
  const bool changed = psi_pid && psi_.feed(*view, s.index, cc_.check(*view));
  for (const Section& sec : psi_.last_sections())
    if (!probed_ && sec.table_id() == 0x02)
      pmt_seen_.push_back({sec.first_packet_index, pid, sec.table_id_extension()});
  if (probed_ && changed) SIGNTS_RETURN_IF_ERROR(on_pmt_change());
  if (probed_) feed_clock(clock_, s, clock_src_, last_stamp_);
  if (!probed_ && view->pcr() && pcrs_seen_[pid]++ == 0) pcr_pids_.push_back(pid);
  if (!probed_ && view->pusi() && view->scrambling() != 0) scrambled_[pid] = true;
  if (!probed_ && view->pusi() && !view->transport_error() && view->scrambling() == 0) {
    const bool want_first = first_pts_.count(pid) == 0;
    auto& log = pts_log_[pid];
    const bool want_log = log.size() < kPtsLogSize;
    if (want_first || want_log) {  // the probe parses each PES header once
      auto h = parse_pes_header(view->payload());
      if (h && h->pts) {
        if (want_first) first_pts_[pid] = {s.index, h->pts->ticks};
        if (want_log) log.emplace_back(s.index, h->pts->ticks);
      }
    }
  }
  return {};
}

Result<MuxStats> MuxEngine::run() {
  SIGNTS_RETURN_IF_ERROR(cfg_.validate());
  stats_.format = in_.format();
  ring_.init(stats_.format.record_size);
  while (!eof_) {
    if (live_ != nullptr && stop_requested()) {
      eof_ = true;
      stats_.ended_by = "stop";
      break;
    }
    if (window_size() >= kMaxLookahead) {  // full: no time for the front yet; extrapolate
      if (!probed_) SIGNTS_RETURN_IF_ERROR(try_probe(true));
      SIGNTS_RETURN_IF_ERROR(emit_through(front_ + 1, true));
      continue;
    }
    SIGNTS_RETURN_IF_ERROR(read_block());
  }
  if (!probed_) {
    if (front_ == tail_) return Error(ErrorCode::NotFound, "the input holds no packets");
    SIGNTS_RETURN_IF_ERROR(try_probe(true));
  }
  if (front_ < tail_) {
    if (live_ == nullptr) {  // the input ends: units due after its end may go early
      end_known_ = true;
      if (const auto end = clock_.time_of(tail_ - 1, true)) sched_->set_end(end->ticks);
    }
    if (!clock_.time_of(front_, true))
      return Error(ErrorCode::NoPcr, "no PCR after packet " + std::to_string(front_) + " to time the motion");
    SIGNTS_RETURN_IF_ERROR(emit_through(tail_, true));
  }
  // The input's last record: the prefix or trailer of packets that go after it.
  std::array<std::uint8_t, 204> last{};
  const std::size_t rs = ring_.record_size();
  const bool have_last = front_ > 0;  // emit_through(tail_) above: front_ is tail_
  if (have_last) std::memcpy(last.data(), ring_.at(front_ - 1), rs);
  SIGNTS_RETURN_IF_ERROR(write_out(front_));
  if (live_ != nullptr) {
    flush_pack();
    sched_->source_ended();
  }
  if (have_last)  // insert mode and live: a PES begun goes out whole, after the input's end
    for (const Packet& p : sched_->take_unfinished()) {
      std::memcpy(last.data() + stats_.format.prefix, p.bytes.data(), kPacketSize);
      ++stats_.packets_out;
      ++inserted_;
      SIGNTS_RETURN_IF_ERROR(out_.write(std::span<const std::uint8_t>(last.data(), rs)));
    }
  SIGNTS_RETURN_IF_ERROR(sched_->finish(last_time_, cfg_.truncate_at_end || live_ != nullptr));
  SIGNTS_RETURN_IF_ERROR(out_.flush());
  const MuxStats& s = sched_->stats();
  stats_.motion_packets = s.motion_packets;
  stats_.pes_count = s.pes_count;
  stats_.units_left = s.units_left;
  stats_.units_skipped = s.units_skipped;
  stats_.units_skipped_no_room = s.units_skipped_no_room;
  stats_.units_late = s.units_late;
  if (s.units_late > 0)
    stats_.warnings.push_back(
        std::to_string(s.units_late) +
        " motion unit(s) dropped: no free slot came before their PTS (too few null " +
        (live_ != nullptr
             ? std::string("packets in the live input for a while); receivers held the last pose")
             : std::string("packets in a stretch of the input; --strict fails instead, --insert adds "
                           "packets); receivers hold the last pose")));
  stats_.first_pts = s.first_pts;
  stats_.last_pts = s.last_pts;
  stats_.min_margin_s = s.min_margin_s;
  stats_.max_lead_s = s.max_lead_s;
  stats_.pcr_discontinuities = clock_.discontinuities();
  stats_.pcr_outliers = clock_.outliers();
  if (stats_.pcr_outliers > 0)
    stats_.warnings.push_back(
        std::to_string(stats_.pcr_outliers) + " PCR(s) of PID " + hex_pid(clock_src_.pid) +
        " rejected as isolated outliers (off the timeline the PCRs around them agree on)");
  stats_.psi_repaired = psi_.stats().repaired_sections;
  if (stats_.psi_repaired > 0)
    stats_.warnings.push_back(std::to_string(stats_.psi_repaired) +
                              " PAT/PMT section(s) rebuilt from damaged copies (every copy failed its CRC; "
                              "byte-wise majority of the copies, CRC verified): a damaged capture");
  stats_.reader = in_.stats();
  return stats_;
}

}  // namespace signts::ts::detail

namespace signts::ts {

using core::Error;
using core::ErrorCode;
using core::Result;
using detail::MuxEngine;

Result<void> MuxConfig::validate() const {
  if (pid && (*pid < 0x0020 || *pid > 0x1FFA))
    return Error(ErrorCode::InvalidConfig, "the motion PID must be in 0x0020-0x1FFA (13818-1 Table 2-3)");
  if (max_bitrate_bps < 0 || max_bitrate_bps > 0x3FFFFF * 400.0)
    return Error(ErrorCode::InvalidConfig, "maximum bitrate out of range");
  if (early_guard_s.value_or(0) < 0 || late_guard_s.value_or(0) < 0 ||
      early_guard_s.value_or(0) + late_guard_s.value_or(0) >= 1.0)
    return Error(ErrorCode::InvalidConfig, "timing guards must be >= 0 and leave room in the 1 s window");
  if (!(target_lead_s >= 0 && target_lead_s <= 1.0))
    return Error(ErrorCode::InvalidConfig, "target lead must be between 0 and 1 s");
  return {};
}

Result<MuxStats> mux_motion(PacketReader& input, UnitSource units, PacketSink& output,
                            const MuxConfig& config) {
  MuxEngine engine(input, std::move(units), output, config);
  return engine.run();
}

UnitSource units_from(const std::vector<MotionUnit>& units) {
  return [&units, i = std::size_t{0}]() mutable -> std::optional<MotionUnit> {
    if (i >= units.size()) return std::nullopt;
    return units[i++];
  };
}

}  // namespace signts::ts
