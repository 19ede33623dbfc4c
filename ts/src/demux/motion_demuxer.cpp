// SPDX-License-Identifier: MIT
#include <cstdio>

#include "signts/ts/demux.hpp"
#include "signts/ts/pes.hpp"
#include "signts/ts/program_map.hpp"

namespace signts::ts {

using core::Error;
using core::ErrorCode;
using core::Result;

struct MotionDemuxer::Impl {
  DemuxConfig cfg;
  ProgramMap psi;
  ContinuityChecker cc;
  PesAssembler pes;
  Unwrapper unwrap{kPtsWrap};
  std::int64_t last_pts = 0;
  std::vector<PesPacket> done;
  DemuxStats stats;

  void find_pid();
  void deliver(std::vector<DemuxedUnit>& out);
  void sync_stats();
};

MotionDemuxer::MotionDemuxer(DemuxConfig config) : impl_(std::make_unique<Impl>()) {
  impl_->cfg = config;
  impl_->stats.pid = config.pid;
}
MotionDemuxer::~MotionDemuxer() = default;
MotionDemuxer::MotionDemuxer(MotionDemuxer&&) noexcept = default;
MotionDemuxer& MotionDemuxer::operator=(MotionDemuxer&&) noexcept = default;
const DemuxStats& MotionDemuxer::stats() const { return impl_->stats; }

// The first ES (programme order, then ES order) registered as 'SGNT'.
void MotionDemuxer::Impl::find_pid() {
  for (const auto& [program, pmt] : psi.pmts()) {
    if (cfg.program && program != *cfg.program) continue;
    if (cfg.pid) {
      if (pmt.find_stream(*cfg.pid)) stats.program = program;
      continue;
    }
    for (const PmtStream& es : pmt.streams)
      if (registration_format(es.descriptors) == kMotionFormatId) {
        stats.pid = es.pid;
        stats.program = program;
        return;
      }
  }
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
    if (!p.header.pts) {
      ++stats.missing_pts;
      continue;
    }
    if (p.header.stream_id != kStreamIdPrivate1) ++stats.other_stream_id;
    const bool started = unwrap.started();
    const std::int64_t pts = unwrap.unwrap(p.header.pts->ticks);
    if (started && pts > last_pts && pts / kPtsWrap > last_pts / kPtsWrap) ++stats.pts_wraps;
    last_pts = pts;
    if (!stats.first_pts) stats.first_pts = Pts90k{pts};
    stats.last_pts = Pts90k{pts};
    ++stats.units;
    out.push_back(DemuxedUnit{std::move(p.payload), Pts90k{pts}, p.first_packet_index, p.last_packet_index});
  }
  done.clear();
}

void MotionDemuxer::feed(std::span<const std::uint8_t, kPacketSize> bytes, std::uint64_t index,
                         std::vector<DemuxedUnit>& out) {
  Impl& m = *impl_;
  ++m.stats.packets_in;
  auto view = PacketView::parse(bytes);
  if (!view) return;
  const CcStatus cc = m.cc.check(*view);
  if (m.psi.feed(*view, index, cc) && (!m.stats.pid || m.stats.program == 0)) m.find_pid();
  if (!m.stats.pid || view->pid() != *m.stats.pid) return;
  ++m.stats.pid_packets;
  m.pes.feed(*view, index, cc, m.done);
  m.sync_stats();
  m.deliver(out);
}

void MotionDemuxer::finish(std::vector<DemuxedUnit>& out) {
  impl_->pes.flush(impl_->done);
  impl_->sync_stats();
  impl_->deliver(out);
}

Result<DemuxStats> demux_motion(PacketReader& input, const DemuxConfig& config, const UnitSink& sink) {
  MotionDemuxer d(config);
  std::vector<DemuxedUnit> out;
  for (;;) {
    SIGNTS_ASSIGN_OR_RETURN(const RawPacket* p, input.next());
    if (p == nullptr) break;
    d.feed(p->packet(), p->index, out);
    for (DemuxedUnit& u : out) SIGNTS_RETURN_IF_ERROR(sink(std::move(u)));
    out.clear();
  }
  d.finish(out);
  for (DemuxedUnit& u : out) SIGNTS_RETURN_IF_ERROR(sink(std::move(u)));
  DemuxStats s = d.stats();
  s.reader = input.stats();
  if (!s.pid)
    return Error(ErrorCode::NotFound,
                 "no motion stream (registration 'SGNT') in any PMT; give the PID (--pid)");
  return s;
}

}  // namespace signts::ts
