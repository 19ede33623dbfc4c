// SPDX-License-Identifier: MIT
#pragma once
// Independent checks of a mux output against its input: packet positions,
// the new PMT, arrival times rebuilt from the output's own PCRs, round trip.
#include <gtest/gtest.h>

#include "signts/ts/demux.hpp"
#include "signts/ts/mux.hpp"
#include "signts/ts/pcr_timeline.hpp"
#include "signts/ts/program_map.hpp"
#include "ts_test_util.hpp"

namespace signts::ts::test {

using core::Error;
using core::ErrorCode;
using core::Result;

struct MuxRun {
  std::vector<std::uint8_t> bytes;
  MuxStats stats;
};

inline Result<MuxRun> run_mux(const std::vector<std::uint8_t>& input, const std::vector<MotionUnit>& units,
                              const MuxConfig& cfg) {
  MemorySource src(input);
  SIGNTS_ASSIGN_OR_RETURN(PacketReader reader, PacketReader::open(src));
  VectorSink sink;
  SIGNTS_ASSIGN_OR_RETURN(MuxStats st, mux_motion(reader, units_from(units), sink, cfg));
  return MuxRun{std::move(sink.bytes), st};
}

struct DemuxRun {
  std::vector<DemuxedUnit> units;
  DemuxStats stats;
};

inline Result<DemuxRun> run_demux(const std::vector<std::uint8_t>& bytes, DemuxConfig cfg = {}) {
  MemorySource src(bytes);
  SIGNTS_ASSIGN_OR_RETURN(PacketReader reader, PacketReader::open(src));
  DemuxRun r;
  SIGNTS_ASSIGN_OR_RETURN(r.stats, demux_motion(reader, cfg, [&](DemuxedUnit&& u) -> Result<void> {
                            r.units.push_back(std::move(u));
                            return {};
                          }));
  return r;
}

/// Records of a stream in `record` bytes each.
inline std::vector<std::span<const std::uint8_t>> records(const std::vector<std::uint8_t>& b,
                                                          std::size_t record) {
  std::vector<std::span<const std::uint8_t>> out;
  for (std::size_t i = 0; i + record <= b.size(); i += record) out.emplace_back(b.data() + i, record);
  return out;
}

inline std::uint16_t pid_of(std::span<const std::uint8_t> rec, std::size_t prefix) {
  return static_cast<std::uint16_t>(((rec[prefix + 1] & 0x1F) << 8) | rec[prefix + 2]);
}

/// Every packet that is neither null nor on the PMT PID is byte-identical at
/// the same index (replace mode), or in the same order (insert mode).
inline void expect_untouched(const std::vector<std::uint8_t>& in, const std::vector<std::uint8_t>& out,
                             const MuxStats& st, bool insert, const std::string& what) {
  const auto a = records(in, st.format.record_size), b = records(out, st.format.record_size);
  const std::size_t pre = st.format.prefix;
  std::size_t changed = 0, j = 0;
  if (!insert) {
    ASSERT_EQ(a.size(), b.size()) << what;
  }
  for (std::size_t i = 0; i < a.size(); ++i, ++j) {
    while (insert && j < b.size() && pid_of(b[j], pre) == st.pid) ++j;
    ASSERT_LT(j, b.size()) << what;
    const std::uint16_t pa = pid_of(a[i], pre), pb = pid_of(b[j], pre);
    if (pa == st.pmt_pid) {
      changed += pb != st.pmt_pid;
      while (insert && j + 1 < b.size() && pid_of(b[j + 1], pre) == st.pmt_pid &&
             (i + 1 >= a.size() || pid_of(a[i + 1], pre) != st.pmt_pid))
        ++j;  // extra PMT packets
      continue;
    }
    if (pa == kNullPid && !insert) {
      changed += pb != kNullPid && pb != st.pid && pb != st.pmt_pid;
      if (pb == kNullPid) changed += !std::equal(a[i].begin(), a[i].end(), b[j].begin());
      continue;
    }
    changed += !std::equal(a[i].begin(), a[i].end(), b[j].begin());
  }
  EXPECT_EQ(changed, 0u) << what << ": packets changed that must not be";
}

/// The output's PMT: version + 1, our ES with 'SGNT' and max bitrate, CRC
/// good (decode checks it), sent whole before the first motion packet.
inline void expect_new_pmt(const std::vector<std::uint8_t>& out, const MuxStats& st, std::uint8_t old_version,
                           const std::string& what) {
  MemorySource src(out);
  auto reader = PacketReader::open(src);
  ASSERT_TRUE(reader) << what;
  SectionAssembler sa;
  ContinuityChecker cc;
  std::vector<Section> secs;
  std::uint64_t first_motion = ~0ull, first_pmt_done = ~0ull, cc_errors = 0, index = 0;
  for (;;) {
    auto p = reader->next();
    ASSERT_TRUE(p);
    if (*p == nullptr) break;
    auto v = PacketView::parse((*p)->packet());
    if (!v) continue;
    index = (*p)->index;
    if (v->pid() == st.pid && first_motion == ~0ull) first_motion = index;
    if (v->pid() != st.pmt_pid) continue;
    const CcStatus s = cc.check(*v);
    cc_errors += s == CcStatus::Error;
    const std::size_t before = secs.size();
    sa.feed(*v, index, s, secs);
    if (secs.size() > before && first_pmt_done == ~0ull) first_pmt_done = index;
  }
  ASSERT_FALSE(secs.empty()) << what;
  EXPECT_EQ(cc_errors, 0u) << what << ": PMT PID continuity";
  EXPECT_EQ(sa.stats().crc_errors, 0u) << what;
  int bad = 0;
  for (const Section& s : secs) {
    if (s.table_id() != 0x02 || s.table_id_extension() != st.program) continue;
    auto pmt = decode_pmt(s.bytes);
    if (!pmt) {
      ++bad;
      continue;
    }
    const PmtStream* es = pmt->find_stream(st.pid);
    bad +=
        es == nullptr || es->stream_type != 0x06 || registration_format(es->descriptors) != kMotionFormatId;
    bad += pmt->version != ((old_version + 1) & 31) && secs.size() == 1;
  }
  EXPECT_EQ(bad, 0) << what;
  if (st.motion_packets > 0) {
    EXPECT_LT(first_pmt_done, first_motion) << what;
  }
}

/// Rebuilds arrival times from the output's PCRs and checks every motion PES
/// lies in (PTS - 1 s, PTS]. `slack_s` allows for insert-mode rate changes.
/// A unit a split PES finished (continued) is due at the time that follows the
/// payload before it: its PTS plus one frame of `frame_ticks_90k` for each
/// access unit (type 2) in it; it must be complete by then (the 1 s before PTS
/// is a rule of the PES, which the payloads with their PES's PTS check).
/// A damaged capture's isolated corrupt PCRs are left out as a receiver
/// would leave them out (signts/ts/pcr_timeline.hpp); on a clean stream every
/// PCR is used.
inline void expect_arrival_window(const std::vector<std::uint8_t>& out, const MuxStats& st, double slack_s,
                                  const std::string& what, std::int64_t frame_ticks_90k = 3600) {
  const auto recs = records(out, st.format.record_size);
  std::vector<std::pair<std::uint64_t, std::int64_t>> pcrs;  // (index, unwrapped)
  Unwrapper uw(kPcrWrap);
  PcrTimeline timeline;
  for (std::size_t i = 0; i < recs.size(); ++i) {
    auto v = PacketView::parse(recs[i].subspan(st.format.prefix, 188));
    if (v && v->pid() == st.pcr_pid && v->pcr())
      for (const PcrStep& s : timeline.add(i, v->pcr()->ticks, v->discontinuity_indicator()))
        pcrs.emplace_back(s.index, uw.unwrap(s.wire));
  }
  ASSERT_GE(pcrs.size(), 2u) << what;
  auto time_at = [&](std::uint64_t i) {
    std::size_t k = 1;
    while (k + 1 < pcrs.size() && pcrs[k].first <= i) ++k;
    const auto& [i0, t0] = pcrs[k - 1];
    const auto& [i1, t1] = pcrs[k];
    return static_cast<double>(t0) + static_cast<double>(t1 - t0) *
                                         (static_cast<double>(i) - static_cast<double>(i0)) /
                                         static_cast<double>(i1 - i0);
  };
  auto demux = run_demux(out);
  ASSERT_TRUE(demux) << what;
  int late = 0, early = 0;
  double worst_margin = 1e9, worst_lead = 0;
  std::int64_t next_pts = 0;  // of the unit after the last payload
  for (const DemuxedUnit& u : demux->units) {
    const std::int64_t pts = u.continued ? next_pts : u.pts.ticks;
    std::size_t aus = 0;
    for (std::size_t o = 0; o + 3 <= u.payload.size(); o += 3 + ((u.payload[o + 1] << 8) | u.payload[o + 2]))
      aus += u.payload[o] == 2;
    next_pts = pts + static_cast<std::int64_t>(aus) * frame_ticks_90k;
    const auto near = static_cast<std::int64_t>(time_at(u.last_packet_index));
    const double margin =
        static_cast<double>(wrap_delta(wrap_mod(near, kPcrWrap), wrap_mod(pts, kPtsWrap) * 300, kPcrWrap)) +
        static_cast<double>(near) - time_at(u.last_packet_index);
    const double lead = margin + time_at(u.last_packet_index) - time_at(u.first_packet_index);
    worst_margin = std::min(worst_margin, margin / kPcrHz);
    late += margin < -slack_s * kPcrHz;
    if (u.continued) continue;  // it began in a PES checked (by its own PTS) before
    worst_lead = std::max(worst_lead, lead / kPcrHz);
    early += lead > (1.0 + slack_s) * kPcrHz;
  }
  EXPECT_EQ(late, 0) << what << ": PES complete after PTS (worst margin " << worst_margin << " s)";
  EXPECT_EQ(early, 0) << what << ": PES started more than 1 s before PTS (worst lead " << worst_lead << " s)";
}

/// Demuxed units equal the muxed ones, payload and PTS (wire, mod 2^33).
inline void expect_round_trip(const std::vector<std::uint8_t>& out, const std::vector<MotionUnit>& units,
                              const MuxStats& st, const std::string& what) {
  auto d = run_demux(out);
  ASSERT_TRUE(d) << what << ": " << d.error().message();
  EXPECT_EQ(d->stats.pid, st.pid) << what;
  ASSERT_EQ(d->units.size(), st.pes_count) << what;
  ASSERT_LE(d->units.size() + st.units_skipped, units.size()) << what;
  int wrong = 0;
  const std::size_t k = st.units_skipped;  // leading units the first PMT came too late for
  for (std::size_t i = 0; i < d->units.size(); ++i) {
    wrong += d->units[i].payload != units[k + i].payload;
    wrong += wrap_mod(d->units[i].pts.ticks, kPtsWrap) !=
             wrap_mod(st.start.ticks + units[k + i].pts_offset_90k, kPtsWrap);
    if (i > 0)
      wrong += d->units[i].pts.ticks - d->units[i - 1].pts.ticks !=
               units[k + i].pts_offset_90k - units[k + i - 1].pts_offset_90k;
  }
  EXPECT_EQ(wrong, 0) << what << ": units or PTS differ after the round trip";
  EXPECT_LE(d->stats.pes_dropped, st.units_left > 0 ? 1u : 0u) << what;  // a unit cut by the end of input
  EXPECT_EQ(d->stats.cc_errors, 0u) << what;
}

}  // namespace signts::ts::test
