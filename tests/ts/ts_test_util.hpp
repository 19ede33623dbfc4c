// SPDX-License-Identifier: MIT
#pragma once
// Helpers for the TS tests: packet builders, real-file lookup.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "signts/ts/packet.hpp"
#include "test_data.hpp"

namespace signts::ts::test {

using core::Error;
using core::ErrorCode;
using core::Result;

/// Path of a real capture in ../shared/data/ts, or "" when the folder is absent.
inline std::string shared_ts(const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(signts::test::shared_dir()) / "data" / "ts" / name;
  return std::filesystem::exists(p) ? p.string() : std::string();
}

/// Every *.ts file in ../shared/data/ts, sorted by name.
inline std::vector<std::string> shared_ts_files() {
  std::vector<std::string> out;
  const std::filesystem::path dir = std::filesystem::path(signts::test::shared_dir()) / "data" / "ts";
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return out;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".ts") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

/// A packet with `payload` (AF-stuffed when short).
inline Packet make_packet(std::uint16_t pid, std::uint8_t cc, std::vector<std::uint8_t> payload = {},
                          bool pusi = false) {
  PacketFields f;
  f.pid = pid;
  f.cc = cc;
  f.pusi = pusi;
  std::size_t taken = 0;
  if (payload.empty()) payload.assign(184, 0xAB);
  return build_packet(f, payload, taken);
}

inline void append(std::vector<std::uint8_t>& out, const Packet& p) {
  out.insert(out.end(), p.bytes.begin(), p.bytes.end());
}

}  // namespace signts::ts::test

#include "signts/ts/psi_tables.hpp"
#include "signts/ts/section.hpp"

namespace signts::ts::test {

/// Packets of one section on `pid` with continuity kept in `cc`.
inline std::vector<Packet> section_packets(std::uint16_t pid, const std::vector<std::uint8_t>& section,
                                           std::uint8_t& cc) {
  SectionPacketizer sp(pid, cc);
  std::vector<Packet> out;
  sp.packetize(section, out);
  cc = sp.next_cc();
  return out;
}

/// PAT (programme 1 -> PMT 0x1000) and a PMT with video 0x100 (PCR), audio 0x101
/// and a motion PID 0x102 ('SGNT' registration).
inline PatTable synth_pat() { return PatTable{1, 0, true, {{1, 0x1000}}}; }
inline PmtTable synth_pmt(bool with_motion = true) {
  PmtTable t;
  t.program_number = 1;
  t.version = 4;
  t.pcr_pid = 0x100;
  t.streams = {PmtStream{0x1B, 0x100, {}}, PmtStream{0x0F, 0x101, {Descriptor{0x0A, {'e', 'n', 'g', 0}}}}};
  if (with_motion)
    t.streams.push_back(PmtStream{0x06, 0x102, {make_registration_descriptor(kMotionFormatId)}});
  return t;
}

}  // namespace signts::ts::test

#include <cmath>
#include <functional>
#include <optional>

#include "signts/ts/mux.hpp"
#include "signts/ts/pes.hpp"

namespace signts::ts::test {

/// Collects output records in memory.
class VectorSink final : public PacketSink {
 public:
  Result<void> write(std::span<const std::uint8_t> record) override {
    bytes.insert(bytes.end(), record.begin(), record.end());
    return {};
  }
  std::vector<std::uint8_t> bytes;
};

/// A CBR test stream: periods of 100 packets (PAT, PMT, 60 video with a PES
/// start + PTS and a PCR on the first, 10 audio, then nulls). `null_per_period`
/// of the 28 remaining slots are nulls, the rest go to a data PID 0x103.
struct CbrSpec {
  double ts_bps = 10'000'000;
  std::size_t periods = 300;
  int null_per_period = 28;
  std::int64_t pcr_start = 27'000'000;  ///< PCR of packet 0
  double video_delay_s = 0.5;           ///< PTS - PCR of each video PES
  std::uint8_t pmt_version = 4;
  std::size_t record_prefix = 0;      ///< 4: write 192-byte M2TS records
  std::size_t nulls_from_period = 0;  ///< periods before it carry data packets in the null slots
  /// From this period on (0: never) the PMT is version + 1 and lists one more
  /// stream (PID 0x104, a 120-byte descriptor): a larger section.
  std::size_t pmt_grows_at_period = 0;
  /// The grown PMT keeps the version (a nonconforming input, or two files cat'ed together).
  bool pmt_grows_same_version = false;
  /// From pmt_grows_at_period on, the PAT (version + 1) maps the programme to this PMT PID.
  std::optional<std::uint16_t> pmt_moves_to;
  /// A PMT entry registered 'SGNT' on this PID (a signed TS, or a hostile PMT).
  std::optional<std::uint16_t> motion_entry_pid;
  /// Every `null_gap_every` periods (0: never), the first `null_gap_periods`
  /// carry data packets in their null slots: a video encoder's I-frame burst.
  std::size_t null_gap_every = 0, null_gap_periods = 0;
};

inline std::vector<std::uint8_t> make_cbr_stream(const CbrSpec& spec) {
  std::vector<std::uint8_t> out;
  std::uint8_t cc_pat = 0, cc_pmt = 0, cc_v = 0, cc_a = 0, cc_d = 0;
  PmtTable pmt = synth_pmt(false);
  pmt.version = spec.pmt_version;
  pmt.streams.push_back(PmtStream{0x06, 0x103, {}});
  if (spec.motion_entry_pid)
    pmt.streams.push_back(
        PmtStream{0x06, *spec.motion_entry_pid, {make_registration_descriptor(kMotionFormatId)}});
  const auto pat_s = *generate_pat(synth_pat());
  const auto pmt_s = *generate_pmt(pmt);
  PmtTable grown = pmt;
  if (!spec.pmt_grows_same_version) grown.version = static_cast<std::uint8_t>((pmt.version + 1) & 31);
  grown.streams.push_back(PmtStream{0x06, 0x104, {Descriptor{0xFE, std::vector<std::uint8_t>(120, 0x55)}}});
  const auto grown_s = *generate_pmt(grown);
  PatTable moved_pat = synth_pat();
  moved_pat.version = 1;
  if (spec.pmt_moves_to) moved_pat.programs[0].pid = *spec.pmt_moves_to;
  const auto moved_pat_s = *generate_pat(moved_pat);
  std::uint8_t cc_moved = 0;
  std::size_t index = 0;
  auto put = [&](const Packet& p) {
    for (std::size_t k = 0; k < spec.record_prefix; ++k)
      out.push_back(static_cast<std::uint8_t>(index >> (8 * k)));
    append(out, p);
    ++index;
  };
  for (std::size_t period = 0; period < spec.periods; ++period) {
    const bool grew = spec.pmt_grows_at_period > 0 && period >= spec.pmt_grows_at_period;
    const bool moved = grew && spec.pmt_moves_to;
    put(section_packets(0, moved ? moved_pat_s : pat_s, cc_pat)[0]);
    for (const Packet& p : section_packets(moved ? *spec.pmt_moves_to : std::uint16_t{0x1000},
                                           grew ? grown_s : pmt_s, moved ? cc_moved : cc_pmt))
      put(p);
    for (int k = 0; k < 60; ++k) {
      PacketFields f{.pid = 0x100, .pusi = k == 0, .cc = cc_v};
      cc_v = (cc_v + 1) & 15;
      std::vector<std::uint8_t> pl(170, static_cast<std::uint8_t>(period));
      if (k == 0) {
        const double t = static_cast<double>(index) * 1504.0 / spec.ts_bps;
        const std::int64_t pcr = spec.pcr_start + std::llround(t * kPcrHz);
        f.pcr = Pcr27M{wrap_mod(pcr, kPcrWrap)};
        const std::int64_t pts = wrap_mod(pcr / 300 + std::llround(spec.video_delay_s * kPtsHz), kPtsWrap);
        std::vector<std::uint8_t> body(150, 0x22);
        pl = *write_pes(body, Pts90k{pts});
        pl[4] = pl[5] = 0;  // video PES: unbounded length
      }
      std::size_t taken = 0;
      put(build_packet(f, pl, taken));
    }
    for (int k = 0; k < 10; ++k) put(make_packet(0x101, cc_a++ & 15));
    const bool burst = spec.null_gap_every > 0 && period % spec.null_gap_every < spec.null_gap_periods;
    const int nulls = period < spec.nulls_from_period || burst ? 0 : spec.null_per_period;
    for (int k = 0; k < 28 - nulls; ++k) put(make_packet(0x103, cc_d++ & 15));
    for (int k = 0; k < nulls; ++k) put(null_packet());
  }
  return out;
}

/// `packets` records of distinct PIDs and counters, each 188-byte packet with
/// `prefix` bytes before it (192-byte M2TS: 4) and `suffix` after it (204: 16).
inline std::vector<std::uint8_t> record_stream(int packets, std::size_t prefix, std::size_t suffix) {
  std::vector<std::uint8_t> out;
  for (int i = 0; i < packets; ++i) {
    for (std::size_t k = 0; k < prefix; ++k) out.push_back(static_cast<std::uint8_t>(0x10 + k));
    append(out,
           make_packet(static_cast<std::uint16_t>(0x100 + i % 0x1000), static_cast<std::uint8_t>(i & 15)));
    out.insert(out.end(), suffix, 0x00);
  }
  return out;
}

/// Units of varying size at `fps`, offsets n / fps.
inline std::vector<MotionUnit> make_units(std::size_t count, double fps, std::size_t max_size = 300) {
  std::vector<MotionUnit> u(count);
  for (std::size_t i = 0; i < count; ++i) {
    u[i].payload.resize(10 + (i * 37) % max_size);
    for (std::size_t k = 0; k < u[i].payload.size(); ++k)
      u[i].payload[k] = static_cast<std::uint8_t>(i + k * 3);
    // A motion PES payload starts with a unit_type (1 or 2; a first byte with
    // its top bit set is a split payload, ts-carriage.md §1.2).
    u[i].payload[0] = 0x02;
    u[i].pts_offset_90k = std::llround(static_cast<double>(i) * kPtsHz / fps);
  }
  return u;
}

}  // namespace signts::ts::test
