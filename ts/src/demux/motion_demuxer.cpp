// SPDX-License-Identifier: MIT
#include <cstdio>

#include "signts/ts/demux.hpp"
#include "signts/ts/pes.hpp"
#include "signts/ts/program_map.hpp"

namespace signts::ts {

using core::Error;
using core::ErrorCode;
using core::Result;

namespace {
constexpr std::size_t kBlockRecords = std::size_t{1} << 14;  // records per read block at most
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

  void find_pid();
  void find_by_content(const PacketView& view);
  void deliver(std::vector<DemuxedUnit>& out);
  void sync_stats();
  // Once the PID is known, packets of other PIDs matter only as PSI.
  bool known() const { return stats.pid && stats.program != 0; }
  bool passes_by(std::uint16_t pid) const {
    return pid != *stats.pid && pid != kPatPid && !psi.is_pmt_pid(pid);
  }
};

MotionDemuxer::MotionDemuxer(DemuxConfig config) : impl_(std::make_unique<Impl>()) {
  impl_->cfg = config;
  impl_->stats.pid = config.pid;
  if (config.pid) impl_->stats.found_by = "given";
}

bool starts_with_stream_header(std::span<const std::uint8_t> p) {
  // unit_type u8 = 1 (stream_header), unit_length u16, then the magic.
  return p.size() >= 7 && p[0] == 0x01 && p[3] == 'S' && p[4] == 'G' && p[5] == 'N' && p[6] == 'T';
}

// No descriptor: a PID (of the programme, if one was given) whose PES starts
// with a stream header is ours. Only the first packet of a PES is looked at.
void MotionDemuxer::Impl::find_by_content(const PacketView& view) {
  if (!view.pusi() || view.transport_error() || view.scrambling() != 0) return;
  const std::uint16_t pid = view.pid();
  if (pid == kPatPid || pid == kNullPid || psi.is_pmt_pid(pid)) return;
  if (cfg.program && psi.program_of(pid) != *cfg.program) return;
  auto h = parse_pes_header(view.payload());
  if (!h || h->header_size > view.payload().size()) return;
  if (!starts_with_stream_header(view.payload().subspan(h->header_size))) return;
  stats.pid = pid;
  stats.program = psi.program_of(pid);
  stats.found_by = "content";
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
        stats.found_by = "registration";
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
    if (p.header.stream_id != kStreamIdPrivate1) ++stats.other_stream_id;
    if (!p.header.pts) {  // an FFmpeg remux drops them: the receiver rebuilds the time
      ++stats.missing_pts;
      ++stats.units;
      out.push_back(DemuxedUnit{std::move(p.payload), Pts90k{last_pts}, false, p.first_packet_index,
                                p.last_packet_index});
      continue;
    }
    const bool started = unwrap.started();
    const std::int64_t pts = unwrap.unwrap(p.header.pts->ticks);
    if (started && pts > last_pts && pts / kPtsWrap > last_pts / kPtsWrap) ++stats.pts_wraps;
    last_pts = pts;
    if (!stats.first_pts) stats.first_pts = Pts90k{pts};
    stats.last_pts = Pts90k{pts};
    ++stats.units;
    out.push_back(
        DemuxedUnit{std::move(p.payload), Pts90k{pts}, true, p.first_packet_index, p.last_packet_index});
  }
  done.clear();
}

void MotionDemuxer::feed(std::span<const std::uint8_t, kPacketSize> bytes, std::uint64_t index,
                         std::vector<DemuxedUnit>& out) {
  Impl& m = *impl_;
  ++m.stats.packets_in;
  if (m.known() && m.passes_by(raw_pid(bytes))) return;
  auto view = PacketView::parse(bytes);
  if (!view) return;
  const CcStatus cc = m.cc.check(*view);
  if (m.psi.feed(*view, index, cc) && (!m.stats.pid || m.stats.program == 0)) m.find_pid();
  if (!m.stats.pid) m.find_by_content(*view);
  if (!m.stats.pid || view->pid() != *m.stats.pid) return;
  ++m.stats.pid_packets;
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
      while (i < block.count &&
             m.passes_by(raw_pid(std::span<const std::uint8_t, kPacketSize>(p, kPacketSize)))) {
        ++i;
        p += format.record_size;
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
  impl_->deliver(out);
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
  if (!s.pid)
    return Error(ErrorCode::NotFound,
                 "no motion stream in the input: no PMT lists a PID with registration 'SGNT' and no "
                 "PES starts with a motion stream header; give the PID (--pid)");
  return s;
}

}  // namespace signts::ts
