// SPDX-License-Identifier: MIT
#include <algorithm>
#include <cstdio>
#include <deque>
#include <utility>

#include "signts/ts/carriage.hpp"
#include "signts/ts/demux.hpp"
#include "signts/ts/pes.hpp"
#include "signts/ts/program_map.hpp"

namespace signts::ts {

using core::Error;
using core::ErrorCode;
using core::Result;

namespace {
constexpr std::size_t kBlockRecords = std::size_t{1} << 14;  // records per read block at most
// A framed unit's size from its first 3 bytes (docs/format/stream.md §2: type, length).
std::size_t unit_size(const std::uint8_t* h) { return 3 + ((static_cast<std::size_t>(h[1]) << 8) | h[2]); }
}  // namespace

struct MotionDemuxer::Impl {
  DemuxConfig cfg;
  ProgramMap psi;
  ContinuityChecker cc;
  PesAssembler pes;
  Unwrapper unwrap{kPtsWrap};
  std::int64_t last_pts = 0;
  std::vector<PesPacket> done;
  DemuxStats stats;
  // Split payloads (docs/format/ts-carriage.md §1.2): the unit the last PES left unfinished.
  std::vector<std::uint8_t> pending;
  std::uint64_t pending_first_packet = 0;
  std::int64_t pending_pts = 0;
  std::uint64_t loss_mark = 0;  // damage counters at the last PES delivered
  bool loss_unsaid = false;     // a loss no yielded unit has carried in after_loss yet
  // The programme clock: the last PCR (90 kHz, unwrapped) of one PCR PID.
  struct PcrClock {
    std::uint16_t pid = kNullPid;
    Unwrapper unwrap{kPtsWrap};
    std::optional<std::int64_t> last;
    void note(std::span<const std::uint8_t, kPacketSize> b) {
      if (const auto base = raw_pcr_base(b)) last = unwrap.unwrap(*base);
    }
  };
  PcrClock clock;  // of the motion's programme, once it is known
  // Before it is known (a PID found by its content), every programme's PCR
  // PID's, so that the first PES has its clock.
  std::vector<PcrClock> early_clocks;
  // The clock at the first packet of each motion PES not yet delivered.
  std::deque<std::pair<std::uint64_t, std::int64_t>> pes_start_pcr;
  void update_pcr_pid() {
    const auto it = psi.pmts().find(stats.program);
    const std::uint16_t pid = it != psi.pmts().end() ? it->second.pcr_pid : kNullPid;
    if (pid == clock.pid) return;
    const auto early = std::find_if(early_clocks.begin(), early_clocks.end(),
                                    [&](const PcrClock& c) { return c.pid == pid; });
    clock = early != early_clocks.end() ? *early : PcrClock{pid};
  }
  void note_early_pcr(std::span<const std::uint8_t, kPacketSize> b, std::uint16_t pid) {
    const bool listed = std::any_of(psi.pmts().begin(), psi.pmts().end(),
                                    [&](const auto& p) { return p.second.pcr_pid == pid; });
    if (!listed) return;
    auto c = std::find_if(early_clocks.begin(), early_clocks.end(),
                          [&](const PcrClock& x) { return x.pid == pid; });
    if (c == early_clocks.end()) {
      if (early_clocks.size() >= 16) return;
      c = early_clocks.insert(early_clocks.end(), PcrClock{pid});
    }
    c->note(b);
  }
  std::optional<std::int64_t> arrival_of(std::uint64_t first_packet) {
    while (!pes_start_pcr.empty() && pes_start_pcr.front().first < first_packet) pes_start_pcr.pop_front();
    if (pes_start_pcr.empty() || pes_start_pcr.front().first != first_packet) return std::nullopt;
    return pes_start_pcr.front().second;
  }

  // A PID switch begun (the old PID left the PSI) and not yet ended by a new PID.
  std::optional<std::uint16_t> left_pid;
  std::uint64_t left_at = 0;
  // A programme the current PAT lists (every programme before any PAT): a
  // PMT of a programme that a new PAT dropped stays in psi.pmts().
  bool current(std::uint16_t program) const { return !psi.pat() || psi.pmt_pid(program).has_value(); }
  void follow_psi(std::uint64_t index, std::vector<DemuxedUnit>& out);
  void note_switch();

  void find_pid();
  void find_by_content(const PacketView& view);
  void deliver(std::vector<DemuxedUnit>& out);
  void deliver_split(PesPacket& p, std::int64_t pts, bool has_pts, bool lost, std::vector<DemuxedUnit>& out);
  void note_bad_split(const PesPacket& p) {
    ++stats.bad_split;
    if (!stats.first_bad_split_packet) stats.first_bad_split_packet = p.first_packet_index;
  }
  void drop_pending() {
    if (pending.empty()) return;
    ++stats.partial_units_dropped;
    pending.clear();
  }
  void sync_stats();
  // Once the PID is known, packets of other PIDs matter only as PSI.
  bool known() const { return stats.pid && stats.program != 0; }
  bool passes_by(std::uint16_t pid) const {
    return pid != *stats.pid && pid != kPatPid && !psi.is_pmt_pid(pid) && pid != clock.pid;
  }
};

MotionDemuxer::MotionDemuxer(DemuxConfig config) : impl_(std::make_unique<Impl>()) {
  impl_->cfg = config;
  impl_->stats.pid = config.pid;
  if (config.pid) impl_->stats.found_by = "given";
}

bool starts_with_stream_header(std::span<const std::uint8_t> p) {
  if (!p.empty() && (p[0] & kSplitMarker) != 0) {  // a split payload: its first unit
    if (p.size() < kSplitPrefix) return false;
    const std::size_t offset = split_first_unit_offset(p);
    if (offset == kSplitNoUnitStart || offset > p.size() - kSplitPrefix) return false;
    p = p.subspan(kSplitPrefix + offset);
  }
  // unit_type u8 = 1 (stream_header), unit_length u16, then the magic.
  return p.size() >= 7 && p[0] == 0x01 && p[3] == 'S' && p[4] == 'G' && p[5] == 'N' && p[6] == 'T';
}

// No descriptor: a PID (of the programme, if one was given) whose PES starts
// with a stream header is ours. Only the first packet of a PES is looked at.
bool starts_motion_stream(const PacketView& view) {
  if (!view.pusi() || view.transport_error() || view.scrambling() != 0) return false;
  auto h = parse_pes_header(view.payload());
  return h && h->header_size <= view.payload().size() &&
         starts_with_stream_header(view.payload().subspan(h->header_size));
}

void MotionDemuxer::Impl::find_by_content(const PacketView& view) {
  const std::uint16_t pid = view.pid();
  if (pid == kPatPid || pid == kNullPid || psi.is_pmt_pid(pid)) return;
  if (cfg.program && psi.program_of(pid) != *cfg.program) return;
  if (!starts_motion_stream(view)) return;
  stats.pid = pid;
  stats.program = psi.program_of(pid);
  stats.found_by = "content";
}
MotionDemuxer::~MotionDemuxer() = default;
MotionDemuxer::MotionDemuxer(MotionDemuxer&&) noexcept = default;
MotionDemuxer& MotionDemuxer::operator=(MotionDemuxer&&) noexcept = default;
const DemuxStats& MotionDemuxer::stats() const { return impl_->stats; }

// The first ES (programme order, then ES order) registered as 'SGNT'. A PID
// already found by its content (its stream header came before any PMT that
// lists it) is kept: its units went out, and switching to a PID a later PMT
// registers mixed two streams into one output. Only its programme is found
// then, and it counts as registered if that PMT registers it; the other
// motion PIDs are reported at the end (other_motion_pids).
void MotionDemuxer::Impl::find_pid() {
  const std::optional<std::uint16_t> keep = cfg.pid ? cfg.pid : stats.pid;
  for (const auto& [program, pmt] : psi.pmts()) {
    if ((cfg.program && program != *cfg.program) || !current(program)) continue;
    if (keep) {
      if (const PmtStream* es = pmt.find_stream(*keep)) {
        stats.program = program;
        if (!cfg.pid && registration_format(es->descriptors) == kMotionFormatId)
          stats.found_by = "registration";
        return;
      }
      continue;
    }
    for (const PmtStream& es : pmt.streams)
      if (registration_format(es.descriptors) == kMotionFormatId) {
        stats.pid = es.pid;
        stats.program = program;
        stats.found_by = "registration";
        return;
      }
  }
}

// Joined recordings of two muxes may carry the motion on two PIDs: once a PAT
// or PMT change leaves the PID demuxed out of every current programme (of
// --program, if given), the old PID's last PES is finished and the next
// motion PID is looked for, by registration and then by content, so that the
// second recording is demuxed too. A PID given with --pid is kept.
void MotionDemuxer::Impl::follow_psi(std::uint64_t index, std::vector<DemuxedUnit>& out) {
  if (cfg.pid || !stats.pid || stats.program == 0 || !psi.pat()) return;
  for (const auto& [program, pmt] : psi.pmts())
    if ((!cfg.program || program == *cfg.program) && current(program) && pmt.find_stream(*stats.pid)) return;
  pes.flush(done);
  sync_stats();
  deliver(out);
  if (!pending.empty()) {  // the first recording's last unit, cut by the join: not a loss
    ++stats.units_cut_at_end;
    pending.clear();
  }
  pes_start_pcr.clear();
  left_pid = stats.pid;
  left_at = index;
  stats.pid.reset();
  stats.program = 0;
  stats.found_by.clear();
}

void MotionDemuxer::Impl::note_switch() {
  if (!left_pid || !stats.pid) return;
  ++stats.pid_switch_count;
  if (stats.pid_switches.size() < 64)
    stats.pid_switches.push_back(DemuxStats::PidSwitch{left_at, *left_pid, *stats.pid, stats.found_by});
  left_pid.reset();
}

void MotionDemuxer::Impl::sync_stats() {
  const PesAssemblerStats& s = pes.stats();
  stats.pes_dropped = s.pes_dropped;
  stats.cc_errors = s.cc_errors;
  stats.transport_errors = s.transport_errors;
  stats.scrambled = s.scrambled;
}

void MotionDemuxer::Impl::deliver(std::vector<DemuxedUnit>& out) {
  for (PesPacket& p : done) {
    // A PES lost or damaged since the last one delivered (counted by the assembler).
    const std::uint64_t mark = stats.pes_dropped + stats.cc_errors + stats.transport_errors;
    const bool lost = mark != loss_mark;
    loss_mark = mark;
    if (lost) loss_unsaid = true;  // said on the next unit yielded (a PES may yield none)
    ++stats.pes;
    if (p.header.stream_id != kStreamIdPrivate1) ++stats.other_stream_id;
    const bool has_pts = p.header.pts.has_value();
    if (!has_pts) {  // an FFmpeg remux drops them: the receiver rebuilds the time
      ++stats.missing_pts;
    } else {
      const bool started = unwrap.started();
      const std::int64_t pts = unwrap.unwrap(p.header.pts->ticks);
      if (started && pts > last_pts && pts / kPtsWrap > last_pts / kPtsWrap) ++stats.pts_wraps;
      last_pts = pts;
      if (!stats.first_pts) stats.first_pts = Pts90k{pts};
      stats.last_pts = Pts90k{pts};
    }
    if (!p.payload.empty() && (p.payload[0] & kSplitMarker) != 0) {
      deliver_split(p, last_pts, has_pts, lost, out);
      continue;
    }
    drop_pending();  // a PES of whole units: nothing can finish the unit
    ++stats.units;
    out.push_back(DemuxedUnit{std::move(p.payload), Pts90k{last_pts}, has_pts, p.first_packet_index,
                              p.last_packet_index});
    out.back().after_loss = std::exchange(loss_unsaid, false);
    out.back().arrival_90k = arrival_of(p.first_packet_index);
  }
  done.clear();
}

// A split payload (docs/format/ts-carriage.md §1.2): the bytes before
// first_unit_offset finish the pending unit (unless a PES was lost between, or
// the receiver joined after its start: then they are skipped), the whole units
// from there are yielded with the PES's PTS, and the last one, if the PES
// ends inside it, waits for the next PES.
void MotionDemuxer::Impl::deliver_split(PesPacket& p, std::int64_t pts, bool has_pts, bool lost,
                                        std::vector<DemuxedUnit>& out) {
  ++stats.split_pes;
  const std::span<const std::uint8_t> payload(p.payload);
  const std::size_t offset = payload.size() < kSplitPrefix ? 0 : split_first_unit_offset(payload);
  const bool starts = offset != kSplitNoUnitStart;
  if (payload.size() < kSplitPrefix || (starts && offset > payload.size() - kSplitPrefix)) {
    note_bad_split(p);  // counted once: the pending unit goes with it
    pending.clear();
    return;
  }
  const std::span<const std::uint8_t> body = payload.subspan(kSplitPrefix);
  if (lost) drop_pending();
  const std::span<const std::uint8_t> cont = body.first(starts ? offset : body.size());
  if (!pending.empty()) {
    pending.insert(pending.end(), cont.begin(), cont.end());
    const std::size_t need = pending.size() < 3 ? SIZE_MAX : unit_size(pending.data());
    if (pending.size() == need) {
      ++stats.units;
      out.push_back(DemuxedUnit{std::move(pending), Pts90k{pending_pts}, false, pending_first_packet,
                                p.last_packet_index, true});
      pending = {};
    } else if (starts || pending.size() > need) {
      note_bad_split(p);  // the unit does not end where the next one starts (counted once)
      pending.clear();
    }
  }
  if (!starts) return;
  const std::span<const std::uint8_t> units = body.subspan(offset);
  std::size_t whole = 0;
  while (units.size() - whole >= 3) {
    const std::size_t size = unit_size(units.data() + whole);
    if (size > units.size() - whole) break;
    whole += size;
  }
  if (whole > 0) {
    ++stats.units;
    out.push_back(DemuxedUnit{std::vector<std::uint8_t>(units.begin(), units.begin() + whole), Pts90k{pts},
                              has_pts, p.first_packet_index, p.last_packet_index});
    out.back().after_loss = std::exchange(loss_unsaid, false);
    out.back().arrival_90k = arrival_of(p.first_packet_index);
  }
  // The unfinished unit: its time follows the units before it (continued).
  pending.assign(units.begin() + static_cast<std::ptrdiff_t>(whole), units.end());
  pending_first_packet = p.first_packet_index;
  pending_pts = pts;
}

void MotionDemuxer::feed(std::span<const std::uint8_t, kPacketSize> bytes, std::uint64_t index,
                         std::vector<DemuxedUnit>& out) {
  Impl& m = *impl_;
  ++m.stats.packets_in;
  if (m.known() && m.passes_by(raw_pid(bytes))) return;
  auto view = PacketView::parse(bytes);
  if (!view) return;
  if (view->pid() == m.clock.pid)
    m.clock.note(bytes);
  else if (m.stats.program == 0)
    m.note_early_pcr(bytes, view->pid());
  const CcStatus cc = m.cc.check(*view);
  if (m.psi.feed(*view, index, cc)) {
    m.follow_psi(index, out);
    if (!m.stats.pid || m.stats.program == 0) m.find_pid();
    m.update_pcr_pid();
  }
  if (!m.stats.pid) m.find_by_content(*view);
  if (m.left_pid) m.note_switch();
  if (m.clock.pid == kNullPid && m.stats.program != 0) m.update_pcr_pid();  // found by content
  if (!m.stats.pid || view->pid() != *m.stats.pid) return;
  ++m.stats.pid_packets;
  if (view->pusi() && m.clock.last && m.pes_start_pcr.size() < 4096)
    m.pes_start_pcr.emplace_back(index, *m.clock.last);
  m.pes.feed(*view, index, cc, m.done);
  m.sync_stats();
  m.deliver(out);
}

void MotionDemuxer::feed_block(const RecordBlock& block, PacketFormat format, std::vector<DemuxedUnit>& out) {
  Impl& m = *impl_;
  const std::uint8_t* p = block.bytes.data() + format.prefix;
  for (std::size_t i = 0; i < block.count;) {
    if (m.known()) {  // the test of feed(), without a call per packet
      const std::size_t from = i;
      for (; i < block.count; ++i, p += format.record_size) {
        const std::uint16_t pid = raw_pid(std::span<const std::uint8_t, kPacketSize>(p, kPacketSize));
        if (pid == m.clock.pid && pid != *m.stats.pid && !m.psi.is_pmt_pid(pid) && pid != kPatPid) {
          m.clock.note(std::span<const std::uint8_t, kPacketSize>(p, kPacketSize));  // read in place
          continue;
        }
        if (!m.passes_by(pid)) break;
      }
      m.stats.packets_in += i - from;
      if (i == block.count) break;
    }
    feed(std::span<const std::uint8_t, kPacketSize>(p, kPacketSize), block.first_index + i, out);
    ++i;
    p += format.record_size;
  }
}

void MotionDemuxer::finish(std::vector<DemuxedUnit>& out) {
  impl_->pes.flush(impl_->done);
  impl_->sync_stats();
  auto& others = impl_->stats.other_motion_pids;
  others.clear();
  for (const auto& [program, pmt] : impl_->psi.pmts()) {
    if (!impl_->current(program)) continue;  // a programme of a recording joined before
    for (const PmtStream& es : pmt.streams)
      if (registration_format(es.descriptors) == kMotionFormatId && es.pid != impl_->stats.pid)
        others.emplace_back(program, es.pid);
  }
  impl_->stats.programs.clear();
  if (const auto& pat = impl_->psi.pat())
    for (const PatProgram& p : pat->programs)
      if (p.program_number != 0) impl_->stats.programs.push_back(p.program_number);
  impl_->deliver(out);
  if (!impl_->pending.empty()) {  // cut by the end of the input: not a loss
    ++impl_->stats.units_cut_at_end;
    impl_->pending.clear();
  }
}

Result<DemuxStats> demux_motion(PacketReader& input, const DemuxConfig& config, const UnitSink& sink) {
  MotionDemuxer d(config);
  std::vector<DemuxedUnit> out;
  const PacketFormat f = input.format();
  for (;;) {  // large blocks straight from the read buffer
    SIGNTS_ASSIGN_OR_RETURN(const RecordBlock b, input.next_block(kBlockRecords));
    if (b.count == 0) break;
    d.feed_block(b, f, out);  // the units of one block at most: bounded
    for (DemuxedUnit& u : out) SIGNTS_RETURN_IF_ERROR(sink(std::move(u)));
    out.clear();
  }
  d.finish(out);
  for (DemuxedUnit& u : out) SIGNTS_RETURN_IF_ERROR(sink(std::move(u)));
  DemuxStats s = d.stats();
  s.reader = input.stats();
  if (!s.pid && config.program) {  // say where the motion is, or which programmes there are
    std::string elsewhere, listed;
    for (const auto& [program, pid] : s.other_motion_pids)
      elsewhere += (elsewhere.empty() ? "" : ", ") + std::string("programme ") + std::to_string(program) +
                   " on PID " + hex_pid(pid);
    for (const std::uint16_t p : s.programs) listed += (listed.empty() ? "" : ", ") + std::to_string(p);
    const bool in_pat = std::find(s.programs.begin(), s.programs.end(), *config.program) != s.programs.end();
    return Error(
        ErrorCode::NotFound,
        (in_pat ? "no motion stream in programme " + std::to_string(*config.program)
                : "no programme " + std::to_string(*config.program) + " in the PAT" +
                      (listed.empty() ? std::string(" (none seen)") : " (it lists " + listed + ")")) +
            (elsewhere.empty() ? std::string() : "; the motion is in " + elsewhere));
  }
  if (!s.pid)
    return Error(ErrorCode::NotFound,
                 "no motion stream in the input: no PMT lists a PID with registration 'SGNT' and no "
                 "PES starts with a motion stream header; give the PID (--pid)");
  return s;
}

}  // namespace signts::ts
