// SPDX-License-Identifier: MIT
// The mux loop: a read side that looks ahead (PSI, PCRs, first PTS, PID
// clashes) and an emit side that decides what goes into each slot. See the
// READ ME FIRST block in signts/ts/mux.hpp.
#include <algorithm>
#include <array>
#include <cstdio>
#include <deque>
#include <map>
#include <memory>

#include "motion_scheduler.hpp"
#include "pcr_clock.hpp"
#include "pmt_rewriter.hpp"
#include "signts/ts/mux.hpp"
#include "signts/ts/program_map.hpp"

namespace signts::ts {

using core::Error;
using core::ErrorCode;
using core::Result;

namespace {
using detail::MotionScheduler;
using detail::PcrClock;
using detail::PmtRewriter;
using detail::SlotTime;

constexpr std::size_t kMaxLookahead = std::size_t{1} << 16;  // packets held ahead at most
constexpr std::uint64_t kPatRepeatsBeforeChoice = 5;
constexpr int kMaxInsertsPerSlot = 16;
constexpr std::size_t kPtsLogSize = 512;            // PES starts remembered per PID during start-up
constexpr std::int64_t kReachMargin = kPcrHz / 25;  // 40 ms between the new PMT and frame 0's PTS  // insert
                                                    // mode: packets added before one input packet at most

std::string hex_pid(std::uint16_t pid) {
  char b[8];
  std::snprintf(b, sizeof b, "0x%04X", pid);
  return b;
}

struct Slot {
  std::array<std::uint8_t, 204> rec{};
  std::uint16_t size = 0;
  std::uint8_t prefix = 0;
  std::uint64_t index = 0;
  std::uint64_t byte_offset = 0;
  std::span<const std::uint8_t, kPacketSize> packet() const {
    return std::span<const std::uint8_t, kPacketSize>(rec.data() + prefix, kPacketSize);
  }
  std::uint16_t pid() const { return raw_pid(packet()); }
};

struct PmtSeen {
  std::uint64_t first_index;
  std::uint16_t pid;
  std::uint16_t program;
};

class MuxEngine {
 public:
  MuxEngine(PacketReader& in, UnitSource units, PacketSink& out, const MuxConfig& cfg)
      : in_(in), out_(out), cfg_(cfg), units_(std::move(units)) {}
  Result<MuxStats> run();

 private:
  Result<bool> read_one();
  Result<void> on_read(const Slot& s);
  Result<bool> try_probe(bool forced);
  Result<void> finish_probe(const PmtTable& pmt, std::optional<std::int64_t> start_wire);
  std::optional<std::uint16_t> choose_program(bool forced) const;
  std::optional<std::int64_t> first_pts_of(const PmtTable& pmt, bool forced) const;
  std::optional<std::int64_t> reachable_start(const PcrClock& clock, std::int64_t first_wire,
                                              bool forced) const;
  PcrClock window_clock(std::uint16_t pcr_pid) const;
  Result<std::uint16_t> choose_pid(const PmtTable& pmt) const;
  bool pid_used(std::uint16_t pid) const;
  Result<void> emit_front(SlotTime t);
  Result<void> write(const Slot& s, const Packet* replacement);
  Result<void> on_pmt_change();

  PacketReader& in_;
  PacketSink& out_;
  MuxConfig cfg_;
  UnitSource units_;
  std::deque<Slot> window_;
  bool eof_ = false;
  ProgramMap psi_;
  ContinuityChecker cc_;
  PcrClock clock_;
  std::array<bool, kMaxPid + 1> seen_{};
  std::array<std::uint32_t, kMaxPid + 1> pcrs_seen_{};                         // before the probe ends
  std::array<bool, kMaxPid + 1> scrambled_{};                                  // a PES start seen scrambled
  std::map<std::uint16_t, std::pair<std::uint64_t, std::int64_t>> first_pts_;  // PID -> (index, wire PTS)
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::int64_t>>>
      pts_log_;                  // first PES PTS per PID
  std::size_t pts_checked_ = 0;  // PES starts looked at for a reachable frame 0
  std::deque<PmtSeen> pmt_seen_;
  bool probed_ = false;
  std::uint16_t program_ = 0, pmt_pid_ = 0, pcr_pid_ = 0, pid_ = 0;
  std::unique_ptr<PmtRewriter> pmt_;
  std::unique_ptr<MotionScheduler> sched_;
  detail::MotionEs es_;
  PmtTable last_input_pmt_;
  MuxStats stats_;
  std::int64_t last_time_ = 0;
};

Result<bool> MuxEngine::read_one() {
  SIGNTS_ASSIGN_OR_RETURN(const RawPacket* p, in_.next());
  if (p == nullptr) {
    eof_ = true;
    return false;
  }
  Slot s;
  s.size = static_cast<std::uint16_t>(p->record.size());
  s.prefix = in_.format().prefix;
  s.index = p->index;
  s.byte_offset = p->byte_offset;
  std::copy(p->record.begin(), p->record.end(), s.rec.begin());
  SIGNTS_RETURN_IF_ERROR(on_read(s));
  window_.push_back(s);
  return true;
}

Result<void> MuxEngine::on_read(const Slot& s) {
  ++stats_.packets_in;
  const std::uint16_t pid = s.pid();
  seen_[pid] = true;
  if (probed_ && pid == pid_)
    return Error(ErrorCode::PidInUse, "PID " + hex_pid(pid) + " already carries packets in the input",
                 core::Location::at_packet(s.index, s.byte_offset));
  const bool psi_pid = pid == kPatPid || psi_.is_pmt_pid(pid);
  if (!psi_pid && probed_ && pid != pcr_pid_) return {};  // nothing to learn from this packet
  auto view = PacketView::parse(s.packet());
  if (!view) return {};
  const bool changed = psi_pid && psi_.feed(*view, s.index, cc_.check(*view));
  for (const Section& sec : psi_.last_sections())
    if (sec.table_id() == 0x02) pmt_seen_.push_back({sec.first_packet_index, pid, sec.table_id_extension()});
  if (probed_ && changed) SIGNTS_RETURN_IF_ERROR(on_pmt_change());
  if (probed_ && pid == pcr_pid_)
    if (auto pcr = view->pcr()) clock_.add(s.index, pcr->ticks, view->discontinuity_indicator());
  if (!probed_ && view->pcr()) ++pcrs_seen_[pid];
  if (!probed_ && view->pusi() && view->scrambling() != 0) scrambled_[pid] = true;
  if (!probed_ && view->pusi() && !first_pts_.count(pid) && !view->transport_error() &&
      view->scrambling() == 0) {
    auto h = parse_pes_header(view->payload());
    if (h && h->pts) first_pts_[pid] = {s.index, h->pts->ticks};
  }
  if (!probed_ && view->pusi() && !view->transport_error() && view->scrambling() == 0 &&
      pts_log_[pid].size() < kPtsLogSize) {
    auto h = parse_pes_header(view->payload());
    if (h && h->pts) pts_log_[pid].emplace_back(s.index, h->pts->ticks);
  }
  return {};
}

// A new input PMT of our programme (a version change): rebuild ours.
Result<void> MuxEngine::on_pmt_change() {
  const PmtTable* pmt = psi_.pmt(program_);
  if (pmt == nullptr || *pmt == last_input_pmt_) return {};
  last_input_pmt_ = *pmt;
  SIGNTS_RETURN_IF_ERROR(pmt_->set_input(*pmt, es_));
  stats_.pmt_versions = pmt_->versions();
  return {};
}

std::optional<std::uint16_t> MuxEngine::choose_program(bool forced) const {
  if (cfg_.program) return psi_.pmt(*cfg_.program) ? cfg_.program : std::nullopt;
  const auto& pat = psi_.pat();
  if (!pat) return std::nullopt;
  bool all = true;
  for (const PatProgram& p : pat->programs)
    all &= p.program_number == 0 || psi_.pmt(p.program_number) != nullptr;
  if (!all && !forced && psi_.stats().pat_sections < kPatRepeatsBeforeChoice) return std::nullopt;
  auto scrambled_video = [&](const PmtTable& pmt) {
    return std::any_of(pmt.streams.begin(), pmt.streams.end(), [&](const PmtStream& es) {
      return classify_stream(es) == StreamKind::Video && scrambled_[es.pid];
    });
  };
  for (const bool allow_scrambled : {false, true})  // a programme in the clear first
    for (const PatProgram& p : pat->programs) {
      const PmtTable* pmt = p.program_number ? psi_.pmt(p.program_number) : nullptr;
      if (pmt != nullptr && pmt->pcr_pid != kNullPid && (allow_scrambled || !scrambled_video(*pmt)))
        return p.program_number;
    }
  for (const PatProgram& p : pat->programs)
    if (p.program_number && psi_.pmt(p.program_number)) return p.program_number;
  return std::nullopt;
}

// Frame 0 goes at the first video PTS. Without a readable video PTS (no
// video, or video scrambled at TS level) the first audio PTS, then any.
std::optional<std::int64_t> MuxEngine::first_pts_of(const PmtTable& pmt, bool forced) const {
  bool wait_video = false;
  std::optional<std::pair<std::uint64_t, std::int64_t>> kind_best[3];  // video, audio, any
  for (const PmtStream& es : pmt.streams) {
    const StreamKind k = classify_stream(es);
    if (k == StreamKind::Video && !scrambled_[es.pid]) wait_video = true;
    auto it = first_pts_.find(es.pid);
    if (it == first_pts_.end()) continue;
    auto keep_earliest = [&](int slot) {
      if (!kind_best[slot] || it->second.first < kind_best[slot]->first) kind_best[slot] = it->second;
    };
    if (k == StreamKind::Video) keep_earliest(0);
    if (k == StreamKind::Audio) keep_earliest(1);
    keep_earliest(2);
  }
  if (kind_best[0]) return kind_best[0]->second;
  if (wait_video && !forced) return std::nullopt;
  if (kind_best[1]) return kind_best[1]->second;
  if (kind_best[2]) return kind_best[2]->second;
  return std::nullopt;
}

bool MuxEngine::pid_used(std::uint16_t pid) const {
  if (seen_[pid] || psi_.kind(pid) != PidKind::Unreferenced) return true;
  for (std::uint16_t r : cfg_.reserved_pids)
    if (r == pid) return true;
  for (const auto& [n, pmt] : psi_.pmts())
    if (pmt.find_stream(pid) || pmt.pcr_pid == pid) return true;
  return false;
}

Result<std::uint16_t> MuxEngine::choose_pid(const PmtTable&) const {
  if (cfg_.pid) {
    if (pid_used(*cfg_.pid))
      return Error(ErrorCode::PidInUse, "PID " + hex_pid(*cfg_.pid) + " is already in use in the input");
    return *cfg_.pid;
  }
  for (std::uint16_t pid = 0x0100; pid <= 0x1FFA; ++pid)
    if (!pid_used(pid)) return pid;
  return Error(ErrorCode::PidInUse, "no free PID between 0x0100 and 0x1FFA");
}

// Tries to finish the start-up look-ahead. Returns true when done. With
// `forced` (end of input or a full window) missing pieces become errors.
Result<bool> MuxEngine::try_probe(bool forced) {
  const auto program = choose_program(forced);
  if (!program) {
    if (!forced) return false;
    if (!psi_.pat())
      return Error(ErrorCode::NotFound, "no PAT found: cannot find a programme to carry the motion");
    if (cfg_.program)
      return Error(ErrorCode::NotFound, "programme " + std::to_string(*cfg_.program) + " not found");
    return Error(ErrorCode::NotFound, "no PMT of any programme in the PAT was found");
  }
  const PmtTable pmt = *psi_.pmt(*program);
  if (pmt.pcr_pid == kNullPid)
    return Error(ErrorCode::NoPcr, "programme " + std::to_string(*program) + " has no PCR (PCR_PID 0x1FFF)");
  if (pcrs_seen_[pmt.pcr_pid] < 2) {
    if (!forced) return false;
    return Error(ErrorCode::NoPcr, "fewer than two PCRs on PCR PID " + hex_pid(pmt.pcr_pid) +
                                       " of programme " + std::to_string(*program) +
                                       ": no clock to time the motion");
  }
  std::optional<std::int64_t> start =
      cfg_.start ? std::optional<std::int64_t>(cfg_.start->wire_value()) : first_pts_of(pmt, forced);
  if (!start) {
    if (!forced) return false;
    return Error(ErrorCode::Timing, "no PES with a PTS in programme " + std::to_string(*program) +
                                        ": give the start PTS (--start)");
  }
  if (!cfg_.start && !forced) {  // wait until a frame the motion can reach is in view
    std::size_t logged = 0;
    for (const auto& [pid, log] : pts_log_) logged += log.size();
    if (logged == pts_checked_) return false;
    pts_checked_ = logged;
    program_ = *program;
    if (!reachable_start(window_clock(pmt.pcr_pid), *start, false)) return false;
  }
  SIGNTS_RETURN_IF_ERROR(finish_probe(pmt, start));
  return true;
}

Result<void> MuxEngine::finish_probe(const PmtTable& pmt, std::optional<std::int64_t> start_wire) {
  program_ = pmt.program_number;
  pmt_pid_ = *psi_.pmt_pid(program_);
  pcr_pid_ = pmt.pcr_pid;
  for (const PmtSeen& p : pmt_seen_)
    if (p.pid == pmt_pid_ && p.program != program_)
      return Error(ErrorCode::Unsupported,
                   "PMT PID " + hex_pid(pmt_pid_) + " also carries the PMT of programme " +
                       std::to_string(p.program) + "; a shared PMT PID is not supported");
  SIGNTS_ASSIGN_OR_RETURN(pid_, choose_pid(pmt));
  es_ = detail::MotionEs{pid_, cfg_.max_bitrate_bps};
  pmt_ = std::make_unique<PmtRewriter>(pmt_pid_);
  last_input_pmt_ = pmt;
  SIGNTS_RETURN_IF_ERROR(pmt_->set_input(pmt, es_));
  for (const Slot& s : window_)
    if (s.pid() == pcr_pid_)
      if (auto v = PacketView::parse(s.packet()); v && v->pcr())
        clock_.add(s.index, v->pcr()->ticks, v->discontinuity_indicator());
  std::int64_t start = 0;
  if (cfg_.start) {
    const auto t0 = clock_.time_of(window_.front().index, true);
    start = clock_.continuous_pts(*start_wire, t0->ticks, t0->offset);
  } else {
    start = *reachable_start(clock_, *start_wire, true);
    const auto t0 = clock_.time_of(window_.front().index, true);
    start_wire = wrap_mod(start - t0->offset, kPcrWrap) / kPcrPerPts;
  }
  const bool insert = cfg_.mode == MuxMode::Insert;
  const double early = cfg_.early_guard_s.value_or(insert ? 0.1 : 0.001);
  const double late = cfg_.late_guard_s.value_or(insert ? 0.1 : 0.001);
  sched_ = std::make_unique<MotionScheduler>(
      std::move(units_), detail::SchedulerConfig{pid_, start, static_cast<std::int64_t>(early * kPcrHz),
                                                 static_cast<std::int64_t>(late * kPcrHz), insert,
                                                 static_cast<std::int64_t>(cfg_.target_lead_s * kPcrHz)});
  stats_.program = program_;
  stats_.pid = pid_;
  stats_.pmt_pid = pmt_pid_;
  stats_.pcr_pid = pcr_pid_;
  stats_.start = Pts90k{*start_wire};
  stats_.pmt_versions = pmt_->versions();
  probed_ = true;
  for (const Slot& s : window_)
    if (s.pid() == pid_)
      return Error(ErrorCode::PidInUse, "PID " + hex_pid(pid_) + " already carries packets in the input",
                   core::Location::at_packet(s.index, s.byte_offset));
  return {};
}

// Frame 0 goes with the first frame of the reference ES (the one that gave
// `first_wire`) presented after the first new PMT can be out: the PMT PUSI
// after the first PAT in the window, plus kReachMargin. Earlier frames could
// not get their motion in time, so starting there would only fail. nullopt:
// no such frame in the window yet (with `forced`: the first frame then).
std::optional<std::int64_t> MuxEngine::reachable_start(const PcrClock& clock, std::int64_t first_wire,
                                                       bool forced) const {
  std::optional<std::uint64_t> pat_at, pmt_at;
  const auto pmt_pid = psi_.pmt_pid(program_);
  for (const Slot& s : window_) {
    const bool pusi = (s.packet()[1] & 0x40) != 0;
    if (!pat_at && s.pid() == kPatPid && pusi) pat_at = s.index;
    if (pat_at && pmt_pid && s.pid() == *pmt_pid && pusi) {
      pmt_at = s.index;
      break;
    }
  }
  const auto t_ready = clock.time_of(pmt_at.value_or(window_.front().index), true);
  if (!t_ready) return std::nullopt;
  std::optional<std::int64_t> first;
  for (const auto& [pid, log] : pts_log_) {
    if (log.empty() || log.front().second != first_wire) continue;
    for (const auto& [index, wire] : log) {
      const auto t = clock.time_of(index, true);
      if (!t) continue;
      const std::int64_t cont = clock.continuous_pts(wire, t->ticks, t->offset);
      if (!first) first = cont;
      if (cont >= t_ready->ticks + kReachMargin) return cont;
    }
  }
  return forced ? first : std::nullopt;
}

PcrClock MuxEngine::window_clock(std::uint16_t pcr_pid) const {
  PcrClock c;
  for (const Slot& s : window_)
    if (s.pid() == pcr_pid)
      if (auto v = PacketView::parse(s.packet()); v && v->pcr())
        c.add(s.index, v->pcr()->ticks, v->discontinuity_indicator());
  return c;
}

Result<void> MuxEngine::write(const Slot& s, const Packet* replacement) {
  ++stats_.packets_out;
  if (replacement == nullptr) return out_.write(std::span<const std::uint8_t>(s.rec.data(), s.size));
  std::array<std::uint8_t, 204> rec = s.rec;  // keep the slot's M2TS prefix or 204-byte trailer
  std::copy(replacement->bytes.begin(), replacement->bytes.end(), rec.begin() + s.prefix);
  return out_.write(std::span<const std::uint8_t>(rec.data(), s.size));
}

Result<void> MuxEngine::emit_front(SlotTime t) {
  struct PopFront {  // the slot leaves the window however this returns
    std::deque<Slot>& w;
    ~PopFront() { w.pop_front(); }
  } pop{window_};
  const Slot& s = window_.front();
  last_time_ = t.ticks;
  SIGNTS_RETURN_IF_ERROR(sched_->check_deadline(t.ticks, s.index, pmt_->first_out()));
  const std::uint16_t pid = s.pid();
  const bool insert = cfg_.mode == MuxMode::Insert;
  if (pid == kPatPid && (s.packet()[1] & 0x40)) pmt_->pat_sent();
  if (pid == pmt_pid_) {
    const Packet p = pmt_->replace(s.packet());
    ++stats_.pmt_packets;
    return write(s, &p);
  }
  if (insert) {  // new packets go in before this one
    while (pmt_->has_extra()) {
      const Packet p = pmt_->take_extra();
      ++stats_.pmt_packets;
      SIGNTS_RETURN_IF_ERROR(write(s, &p));
    }
    // Several packets may go in at one boundary (a low-rate input has few);
    // the transport-buffer model in offer() still spreads them out.
    for (int k = 0; pmt_->first_out() && k < kMaxInsertsPerSlot; ++k) {
      sched_->note_free_slot(t.ticks);
      SIGNTS_ASSIGN_OR_RETURN(const Packet* m, sched_->offer(t.ticks, t.offset));
      if (m == nullptr) break;
      SIGNTS_RETURN_IF_ERROR(write(s, m));
    }
    return write(s, nullptr);
  }
  if (pid != kNullPid) return write(s, nullptr);
  sched_->note_free_slot(t.ticks);
  if (pmt_->has_extra()) {
    const Packet p = pmt_->take_extra();
    ++stats_.pmt_packets;
    ++stats_.nulls_replaced;
    return write(s, &p);
  }
  if (!pmt_->first_out()) return write(s, nullptr);
  SIGNTS_ASSIGN_OR_RETURN(const Packet* m, sched_->offer(t.ticks, t.offset));
  if (m != nullptr) ++stats_.nulls_replaced;
  return write(s, m);
}

Result<MuxStats> MuxEngine::run() {
  SIGNTS_RETURN_IF_ERROR(cfg_.validate());
  stats_.format = in_.format();
  for (;;) {
    if (!eof_ && (window_.size() < kMaxLookahead)) {
      SIGNTS_ASSIGN_OR_RETURN(const bool got, read_one());
      if (got && !probed_) SIGNTS_RETURN_IF_ERROR(try_probe(false));
      if (got && probed_) {
        while (!window_.empty()) {  // emit whatever has a known time
          const auto t = clock_.time_of(window_.front().index, false);
          if (!t) break;
          SIGNTS_RETURN_IF_ERROR(emit_front(*t));
        }
        clock_.forget_before(window_.empty() ? 0 : window_.front().index);
      }
      if (got) continue;
    }
    if (!probed_) {
      if (window_.empty()) return Error(ErrorCode::NotFound, "the input holds no packets");
      SIGNTS_ASSIGN_OR_RETURN(const bool ok, try_probe(true));
      (void)ok;
    }
    if (window_.empty()) break;
    const auto t = clock_.time_of(window_.front().index, true);
    if (!t)
      return Error(ErrorCode::NoPcr,
                   "no PCR after packet " + std::to_string(window_.front().index) + " to time the motion");
    SIGNTS_RETURN_IF_ERROR(emit_front(*t));
    clock_.forget_before(window_.empty() ? 0 : window_.front().index);
  }
  SIGNTS_RETURN_IF_ERROR(sched_->finish(last_time_, cfg_.truncate_at_end));
  const MuxStats& s = sched_->stats();
  stats_.motion_packets = s.motion_packets;
  stats_.pes_count = s.pes_count;
  stats_.units_left = s.units_left;
  stats_.first_pts = s.first_pts;
  stats_.last_pts = s.last_pts;
  stats_.min_margin_s = s.min_margin_s;
  stats_.max_lead_s = s.max_lead_s;
  stats_.pcr_discontinuities = clock_.discontinuities();
  stats_.reader = in_.stats();
  return stats_;
}

}  // namespace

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
