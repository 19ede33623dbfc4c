// SPDX-License-Identifier: MIT
// signts mux: put a motion stream into an existing TS as a new private-data
// PID of one programme (docs/tools/mux.md, docs/format/ts-carriage.md).
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "cli.hpp"
#include "codec_options.hpp"
#include "commands.hpp"
#include "json_out.hpp"
#include "motion_cost.hpp"
#include "signts/codec/baf.hpp"
#include "signts/core/file.hpp"
#include "signts/import/importer.hpp"
#include "signts/ts/bitrate.hpp"  // parse_rate_text
#include "signts/ts/carriage.hpp"
#include "signts/ts/mux.hpp"
#include "ts_io_options.hpp"

namespace signts::tools {

/// A motion stream as PES payloads: each MotionUnit is one stream unit
/// (docs/format/stream.md: type, length, payload); the stream header unit is
/// repeated before the first access unit of every second and shares its PTS.
struct MotionUnits {
  std::vector<ts::MotionUnit> units;
  codec::StreamHeader header;
  double fps = 0;
  std::size_t access_units = 0;
  std::size_t frames = 0;  ///< frames the access units cover
  /// Stream units per second (access units and repeated headers).
  double units_per_second() const {
    return frames == 0 ? fps : static_cast<double>(units.size()) * fps / static_cast<double>(frames);
  }
};

/// Reads a .sgn stream or encodes a BAF clip (with --codec etc.). Also used by
/// `signts bitrate --stream` (declared there).
core::Result<MotionUnits> load_motion_units(const std::string& path, const ArgParser& args);

namespace {
// The engine's hold (ts::MuxConfig::hold_s) for a udp:// input.
constexpr double kLiveInputHoldS = 0.1;
std::vector<std::uint8_t> as_unit(codec::UnitType type, core::ByteSpan payload) {
  std::vector<std::uint8_t> out;
  codec::append_unit(out, type, payload);
  return out;
}

// The carriage rules live in signts/ts/carriage.hpp; this only supplies what
// the codec knows (the header bytes, its cadence, the frame rate).
// `framed`: the access units already framed as stream units (as_unit).
void add_framed_units(MotionUnits& m, std::vector<std::vector<std::uint8_t>> framed,
                      const std::vector<std::size_t>& first_frame) {
  const auto header = as_unit(codec::UnitType::StreamHeader, codec::write_stream_header(m.header));
  const ts::CarriageRules rules{m.header.rate.num, m.header.rate.den, header_interval(m.header), 0};
  m.access_units = framed.size();
  m.fps = m.header.rate.fps();
  m.frames = framed.empty() ? 0 : first_frame.back() + m.header.frames_per_au;
  m.units = ts::carry_units(header, std::move(framed), first_frame, rules);
}

void add_units(MotionUnits& m, const std::vector<std::vector<std::uint8_t>>& aus,
               const std::vector<std::size_t>& first_frame) {
  std::vector<std::vector<std::uint8_t>> framed;
  framed.reserve(aus.size());
  for (const auto& au : aus) framed.push_back(as_unit(codec::UnitType::AccessUnit, au));
  add_framed_units(m, std::move(framed), first_frame);
}

// docs/format/ts-carriage.md §1.1-1.2: v4 units are packed. v4: the file
// mux's split payloads (ts::pack_units_split) or whole units cut for the fewest
// packets (--pack-mode whole), or with `live` (bitrate --stream --live) the
// live mux's cuts as the units arrive (either mode).
void pack_units(MotionUnits& m, double max_delay_ms, bool live, ts::PackMode mode, const ArgParser& args) {
  if (m.header.codec != codec::CodecId::V4) {
    // Only v4 units are packed (ts-carriage.md §1): say so rather than take the option in silence.
    for (const char* o : {"pack-ms", "pack-mode"})
      if (args.has(o) && args.verbosity() >= 0)
        warn(args.command(), std::string("--") + o +
                                 " applies to v4 streams (their units are packed), not to " +
                                 codec::codec_name(m.header.codec) + ": ignored (a unit a PES)");
    return;
  }
  if (live) return ts::pack_units_live(m.units, max_delay_ms, m.header.rate.num, m.header.rate.den, mode);
  if (mode == ts::PackMode::Split) return ts::pack_units_split(m.units, max_delay_ms);
  ts::pack_units(m.units, max_delay_ms);
}

core::Result<MotionUnits> from_sgn(core::ByteSpan bytes) {
  SIGNTS_ASSIGN_OR_RETURN(const auto units, codec::split_units(bytes));
  MotionUnits m;
  bool have_header = false;
  std::vector<std::vector<std::uint8_t>> framed;  // framed straight from the file's bytes (one copy)
  std::vector<std::size_t> first;
  std::size_t frame = 0;
  for (const codec::Unit& u : units) {
    if (u.type == codec::UnitType::StreamHeader) {
      if (have_header) continue;  // repeats are re-inserted at the right cadence
      SIGNTS_ASSIGN_OR_RETURN(m.header, codec::parse_stream_header(u.payload));
      have_header = true;
      continue;
    }
    if (!have_header) continue;  // access units before the first header cannot be decoded
    framed.push_back(as_unit(codec::UnitType::AccessUnit, u.payload));
    first.push_back(frame);
    frame += m.header.frames_per_au;
  }
  if (!have_header) return core::Error(core::ErrorCode::NotFound, "the stream has no stream header unit");
  add_framed_units(m, std::move(framed), first);
  return m;
}
}  // namespace

namespace {
// "split", "whole", or "" when each unit has its own PES.
std::string pack_mode_of(const MotionUnits& m) {
  if (m.units.empty() || m.units.size() >= m.access_units) return "";
  return ts::pack_mode_name(m.units.front().aligned ? ts::PackMode::Whole : ts::PackMode::Split);
}
}  // namespace

core::Result<MotionUnits> load_motion_units(const std::string& path, const ArgParser& args) {
  SIGNTS_ASSIGN_OR_RETURN(const auto file, core::FileBytes::open(path));
  const core::ByteSpan bytes = file.bytes();
  double pack_ms = ts::kDefaultPackMs;
  if (auto v = args.get("pack-ms")) {
    auto d = parse_double(*v);
    if (!d || *d < 0 || *d > 1000)
      return core::Error(core::ErrorCode::InvalidConfig, "--pack-ms needs a delay 0..1000 ms");
    pack_ms = *d;
  }
  ts::PackMode mode = ts::PackMode::Split;
  if (auto v = args.get("pack-mode")) {
    const auto m = ts::parse_pack_mode(*v);
    if (!m)
      return core::Error(core::ErrorCode::InvalidConfig, "--pack-mode is split or whole, not '" + *v + "'");
    mode = *m;
  }
  // A signts stream (.sgn: a stream header unit first) is carried as it is;
  // any other motion (BAF, BVH, .pose, keypoint JSON) is loaded and encoded.
  // (By the bytes already mapped: detect_format() would read the file again.)
  const bool is_stream = codec::looks_like_stream(bytes);
  if (is_stream || import::detect_format_of(bytes, path) == import::MotionFormat::Unknown) {
    auto m = from_sgn(bytes);
    if (!m && !is_stream && ts::detect_packet_format(bytes))  // the TS given as the motion
      return core::Error(core::ErrorCode::BadMagic,
                         "not a motion file: an MPEG-2 transport stream (a signed TS's motion comes out with "
                         "signts demux IN.ts --es OUT.sgn)")
          .in_file(path);
    if (!m && !is_stream)  // neither a stream nor any other motion file
      return core::Error(core::ErrorCode::BadMagic, "not a motion file: not a signts stream (" +
                                                        m.error().message() +
                                                        ") nor a BAF, .pose, BVH or JSON file")
          .in_file(path);
    if (!m) return m.error().in_file(path);
    // A stream is carried as it is: the encoder's options do not apply to it.
    std::string given;
    for (const char* o : {"codec", "threshold", "zero-interval", "one-interval", "tables", "max-error-mm",
                          "kbps", "key-interval", "v4-revision"})
      if (args.has(o) && !(o == std::string_view("codec") &&
                           codec::parse_codec_id(*args.get(o)) == std::optional(m->header.codec)))
        given += (given.empty() ? "--" : ", --") + std::string(o);
    if (!given.empty() && args.verbosity() >= 0)
      warn(args.command(),
           path + ": " + given + " applies to a motion file encoded here, not to a signts stream (" +
               codec::codec_name(m->header.codec) +
               "), which is carried as it is: ignored (signts decode, then encode, codes it again)");
    pack_units(*m, pack_ms, args.has("live"), mode, args);
    return m;
  }
  SIGNTS_ASSIGN_OR_RETURN(const codec::EncoderConfig config, codec_config_from(args));
  // "-": the bytes read above are all there is (standard input cannot be read again).
  SIGNTS_ASSIGN_OR_RETURN(const codec::Clip clip, path == "-" ? load_clip_bytes(bytes, path)
                                                              : load_clip(path, "mux", args.verbosity() < 0));
  auto stream = codec::encode_clip(clip, config);
  if (!stream) return stream.error().in_file(path);
  MotionUnits m;
  m.header = stream->header;
  add_units(m, stream->units, stream->first_frame);
  pack_units(m, pack_ms, args.has("live"), mode, args);
  return m;
}

/// Shared with cmd_bitrate.cpp (`signts bitrate --stream`).

core::Result<MotionCostInput> motion_cost_input(const std::string& path, const ArgParser& args) {
  SIGNTS_ASSIGN_OR_RETURN(const MotionUnits m, load_motion_units(path, args));
  MotionCostInput c;
  for (const ts::MotionUnit& u : m.units) {
    c.sizes.push_back(u.payload.size());
    c.pts_offsets_90k.push_back(u.pts_offset_90k);
  }
  c.units_per_second = m.units_per_second();
  c.fps = m.fps;
  if (m.fps > 0) c.duration_s = static_cast<double>(m.frames) / m.fps;
  c.pack_mode = pack_mode_of(m);
  return c;
}

namespace {
// The maximum_bitrate_descriptor value when --budget is not given: the
// motion's highest 1 s TS rate, rounded up to the descriptor's 400 bit/s unit.
core::Result<double> default_budget(const MotionUnits& m) { return ts::announced_bitrate(m.units); }

// Frames in the first `units` carried units (the ones skipped): up to the PTS
// of the first unit sent (a packed v4 unit holds several frames), or all of
// them when none was sent.
std::size_t frames_in(const MotionUnits& m, std::uint64_t units) {
  if (units == 0 || m.units.empty()) return 0;
  if (units >= m.units.size()) return m.frames;
  // The PTS of the first unit that starts in it (a split PES: after the unit it finishes).
  const ts::MotionUnit& first = m.units[units];
  const double frames =
      static_cast<double>(first.pts_offset_90k + first.pes_pts_delta_90k - m.units[0].pts_offset_90k) *
      m.fps / 90000;
  return std::min(m.frames, static_cast<std::size_t>(std::llround(frames)));
}

// Frames whose units are whole in the first `sent` carried units: up to the PTS
// of the first unit that has a byte in the first one not sent (a split PES
// finishes a unit the PES before began: that unit is not whole).
std::size_t frames_carried(const MotionUnits& m, std::uint64_t sent) {
  if (sent >= m.units.size()) return m.frames;
  const double frames =
      static_cast<double>(m.units[sent].pts_offset_90k - m.units[0].pts_offset_90k) * m.fps / 90000;
  return std::min(m.frames, static_cast<std::size_t>(std::llround(frames)));
}

Json report(const ts::MuxStats& s, const std::string& in, const std::string& out, std::size_t skipped_frames,
            double max_bitrate_bps) {
  Json j = json_report("mux");
  j["input"] = in;
  j["output"] = out;
  j["program"] = s.program;
  j["pid"] = s.pid;
  j["pmt_pid"] = s.pmt_pid;
  j["pcr_pid"] = s.pcr_pid;
  j["max_bitrate_kbps"] = round_to(max_bitrate_bps / 1000, 3);
  j["packet_size"] = s.format.record_size;
  j["packets_in"] = s.packets_in;
  j["packets_written"] = s.packets_out;
  j["motion_packets"] = s.motion_packets;
  j["nulls_replaced"] = s.nulls_replaced;
  j["pmt_packets"] = s.pmt_packets;
  j["pes_count"] = s.pes_count;
  j["units_left"] = s.units_left;
  j["units_skipped"] = s.units_skipped;
  j["frames_skipped"] = skipped_frames;
  j["units_skipped_no_room"] = s.units_skipped_no_room;
  j["units_late"] = s.units_late;
  j["clock"] = s.clock;
  j["start_from"] = s.start_from;
  j["mode"] = s.mode;
  j["warnings"] = Json(s.warnings);
  j["start_pts"] = s.start.ticks;
  j["first_pts"] = s.first_pts ? Json(s.first_pts->ticks) : Json(nullptr);
  j["last_pts"] = s.last_pts ? Json(s.last_pts->ticks) : Json(nullptr);
  j["min_margin_s"] = round_to(s.min_margin_s, 6);
  j["max_lead_s"] = round_to(s.max_lead_s, 6);
  j["errors"] = Json{{"sync_losses", s.reader.sync_losses},
                     {"bytes_skipped", s.reader.bytes_skipped},
                     {"trailing_bytes", s.reader.trailing_bytes},
                     {"pcr_discontinuities", s.pcr_discontinuities},
                     {"pcr_outliers", s.pcr_outliers},
                     {"psi_repaired", s.psi_repaired}};
  return j;
}

// --pid, --program, --start, --budget, --insert, --truncate. Errors: a usage message.
core::Result<ts::MuxConfig> config_from(const ArgParser& args) {
  auto bad = [](const std::string& m) { return core::Error(core::ErrorCode::InvalidArgument, m); };
  ts::MuxConfig cfg;
  if (args.has("insert") && args.has("replace-nulls"))
    return bad("give --insert or --replace-nulls, not both");
  // Default: replace null packets, or insert into an input that has none
  // (decided by the probe; a live udp:// input keeps its rate: cmd below).
  cfg.mode = args.has("insert")          ? ts::MuxMode::Insert
             : args.has("replace-nulls") ? ts::MuxMode::ReplaceNulls
                                         : ts::MuxMode::Auto;
  if (args.has("truncate") && args.has("strict")) return bad("give --truncate or --strict, not both");
  // Motion longer than the TS: carried up to the end of the input, with a
  // warning (the default, as ffmpeg and TSDuck's inject do); --strict fails.
  cfg.truncate_at_end = !args.has("strict");
  cfg.skip_late_start = !args.has("strict");
  cfg.replace_motion = args.has("replace-motion");
  if (auto v = args.get("pid")) {
    auto p = parse_int(*v);
    if (!p) return bad("--pid needs a number (0x0102 or 258), not '" + *v + "'");
    if (*p < 0x20 || *p > 0x1FFA) return bad("--pid must be 0x0020..0x1FFA");
    cfg.pid = static_cast<std::uint16_t>(*p);
  }
  if (auto v = args.get("program")) {
    auto p = parse_int(*v);
    if (!p || *p < 1 || *p > 0xFFFF) return bad("--program must be 1..65535");
    cfg.program = static_cast<std::uint16_t>(*p);
  }
  if (auto v = args.get("start")) {
    auto p = parse_int(*v);
    if (!p || *p < 0 || *p >= ts::kPtsWrap) return bad("--start must be a PTS 0..2^33-1");
    cfg.start = ts::Pts90k{*p};
  }
  if (auto v = args.get("budget")) {
    auto r = ts::parse_rate_text(*v);
    if (!r || *r <= 0) return bad("--budget needs a rate like 200k");
    // maximum_bitrate counts units of 50 bytes/s: under 400 bit/s it announced 0.
    if (*r < 400) return bad("--budget " + *v + " is under 400 bit/s, the maximum_bitrate_descriptor's unit");
    cfg.max_bitrate_bps = *r;
  }
  return cfg;
}

}  // namespace

namespace {
// The motion units are one heap allocation each (and the file read before
// them): on this VM a 4 KiB page fault costs about 9 us, 400-odd of them some
// 3 ms of mux's run. glibc's heap is grown once by `bytes` and advised into
// transparent huge pages (honoured under the common "madvise" policy): a
// fault per 2 MiB. Process-wide, as the renderer's tuning (decision 0006);
// every step may fail harmlessly (the heap then grows as before).
void prefer_huge_heap(std::size_t bytes) {
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // the default threshold would mmap large vectors page by page
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  mallopt(M_TOP_PAD, static_cast<int>(bytes));
  // The heap grows by 1 MiB + the pad, and keeps it (volatile: a malloc/free
  // pair with nothing between may be elided by the compiler).
  void* volatile grow = std::malloc(1 << 20);
  std::free(grow);
  mallopt(M_TOP_PAD, 128 << 10);
  std::FILE* maps = std::fopen("/proc/self/maps", "r");
  if (maps == nullptr) return;
  char line[512];
  unsigned long lo = 0, hi = 0;
  while (std::fgets(line, sizeof line, maps) != nullptr)
    if (std::strstr(line, "[heap]") != nullptr) std::sscanf(line, "%lx-%lx", &lo, &hi);
  std::fclose(maps);
  const std::uintptr_t a = (lo + kHuge - 1) & ~(kHuge - 1), b = hi & ~(kHuge - 1);
  if (b > a) ::madvise(reinterpret_cast<void*>(a), b - a, MADV_HUGEPAGE);
}
}  // namespace

int cmd_mux(int argc, char** argv) {
  prefer_huge_heap(std::size_t{16} << 20);  // before the motion is loaded
  ArgParser args("mux", "IN.ts --motion STREAM.sgn|CLIP.baf|MOTION.bvh|.pose|.json -o OUT.ts",
                 "Carry a motion stream in a transport stream as a new private-data PID.");
  add_codec_options(args);
  add_ts_input_options(args);
  add_read_ahead_option(args);
  add_ts_output_options(args);
  add_mux_live_options(args);
  args.option("motion", 'm', "FILE",
              "motion stream (.sgn), or a motion file (BAF, BVH, .pose, JSON: encoded with --codec), or "
              "udp://:PORT (live, signts send)")
      .option("output", 'o', "FILE", "output transport stream")
      .option("pid", 0, "PID", "PID for the motion (default: first free from 0x0100)")
      .option("program", 0, "N", "programme number (default: first in the PAT with a PCR)")
      .option("start", 0, "PTS", "PTS (90 kHz) of frame 0 (default: first video PTS)")
      .option("budget", 0, "RATE", "maximum_bitrate_descriptor value, e.g. 200k (default: the motion's peak)")
      .option("pack-ms", 0, "MS",
              "v4: pack units into one PES up to MS of delay (default 120; 0: one per PES)")
      .option("pack-mode", 0, "MODE",
              "v4: split (default) lets units flow across PES that fill whole TS packets; "
              "whole keeps each unit in one PES, for receivers older than split payloads")
      .flag("insert", 0,
            "add packets instead of replacing null packets (default: only into an input without nulls)")
      .flag("replace-nulls", 0, "only replace null packets: fail when the input has too few, never insert")
      .flag(
          "replace-motion", 0,
          "re-sign: take out the motion stream the programme carries (its PMT entry goes, its packets become "
          "null packets) and carry this one on its PID")
      .flag("truncate", 0,
            "motion longer than the TS: stop at its end and report what was left (the default)")
      .flag("strict", 0,
            "fail instead of skipping leading frames that the first PMT comes too late for, or trailing "
            "ones the input ends before")
      .option("copy-path", 0, "MODE",
              "file to file: on copies untouched packets inside the kernel (copy_file_range, a writer "
              "thread), off writes every byte from memory, auto (default) takes on when a CPU is idle")
      .flag("json", 0, "print a JSON report on stdout")
      .epilog(
          "IN.ts and OUT.ts: a file, - (standard input/output) or udp://[@][ADDRESS]:PORT[?options]\n"
          "Example:\n  signts mux in.ts --motion clip.baf --codec v1 -o out.ts\n"
          "  cat in.ts | signts mux - --motion c.sgn -o udp://239.1.1.1:1234 --ttl 2\n"
          "  signts mux udp://@:1234 --motion udp://:5000 -o udp://127.0.0.1:1235   (live)");
  if (!args.parse(argc, argv)) return args.help_requested() ? kExitOk : usage_error(args);
  std::string read_ahead;
  if (const std::string e = read_ahead_mode(args, read_ahead); !e.empty()) return fail("mux", e, kExitUsage);
  if (args.positionals().size() != 1) return fail("mux", "give exactly one input TS", kExitUsage);
  const std::string in = args.positionals()[0];
  const auto out = args.get("output");
  const auto motion = args.get("motion");
  if (!out || !motion) return fail("mux", "give --motion FILE and -o OUT.ts", kExitUsage);
  for (const std::string& from : {in, *motion})
    if (auto r = core::check_output_is_not_input(*out, from); !r) return fail("mux", r.error(), kExitUsage);
  auto cfg = config_from(args);
  if (!cfg) return fail("mux", cfg.error().detail, kExitUsage);
  const std::string copy_mode = args.get("copy-path").value_or("auto");
  if (copy_mode != "auto" && copy_mode != "on" && copy_mode != "off")
    return fail("mux", "--copy-path must be auto, on or off", kExitUsage);
  if (ts::is_udp_url(*motion)) return mux_live_command(args, in, *out, *motion, *cfg);
  if (args.get("delay")) return fail("mux", "--delay goes with a live --motion udp://", kExitUsage);
  auto units = load_motion_units(*motion, args);
  if (!units)
    return fail("mux", units.error(),
                units.error().code == core::ErrorCode::InvalidConfig ? kExitUsage : kExitBadInput);
  // The motion's peak: the budget when none is given, and what a given one is held against.
  const auto peak = default_budget(*units);
  const bool budget_given = cfg->max_bitrate_bps > 0;
  if (!budget_given) {
    if (!peak) return fail("mux", peak.error().in_file(*motion), kExitBadInput);
    cfg->max_bitrate_bps = *peak;
  }
  if (*out == "-" && args.has("json"))
    return fail("mux", "--json and -o - would both write standard output", kExitUsage);
  const std::string full_speed = full_speed_udp_warning(in, *out, args);
  if (!full_speed.empty() && args.verbosity() >= 0) warn("mux", full_speed);  // at once: the run may be long
  auto src = open_ts_input(in, args);
  if (!src) return fail("mux", src.error().in_file(in), ts_io_exit_code(src.error(), kExitBadInput));
  // One helper thread for the second CPU: the read-ahead (53 against 57 ms for
  // the copy path's writer on the bench TS, quiet 2-CPU machine); both at once
  // lose (decision 0015 and its addendum). --copy-path on gives it the writer.
  // Pinned: the engine keeps the records in the blocks they were read into
  // (no copy into its ring; decision 0016). 20 slots of 1 MiB hold the largest
  // window (kMaxLookahead + kWriteBlock records of 204 bytes, 13.4 MB) and the
  // blocks read ahead; a 16 Mbit/s input uses about 8.
  ts::ReadAheadOptions pinned;
  pinned.pinned_slots = 20;
  enable_read_ahead(*src, read_ahead,
                    copy_mode == "on" && copy_path_planned(*out, args, copy_mode)
                        ? "--copy-path on: the copy path's writer thread has the second CPU"
                        : "",
                    pinned);
  if (src->live || args.has("realtime")) cfg->truncate_at_end = true;  // the input may stop at any time
  // A live multiplex (udp://) keeps its rate: only null packets are replaced.
  // A file played out (--realtime, --duration) is still ours to insert into.
  if (src->udp != nullptr && cfg->mode == ts::MuxMode::Auto) cfg->mode = ts::MuxMode::ReplaceNulls;
  // A live multiplex passes with as little delay as the clock allows (the
  // engine held a second of a file's input back: 1.2 s of delay, then a burst).
  if (src->udp != nullptr) cfg->hold_s = kLiveInputHoldS;
  auto reader = ts::PacketReader::open(*src->source);
  if (!reader) return fail("mux", src->explain(reader.error()), kExitBadInput);
  auto output = open_ts_output(*out, args, reader->format());
  if (!output) return fail("mux", output.error(), ts_io_exit_code(output.error(), kExitOutput));
  enable_copy_path(*src, *output, copy_mode,
                   src->read_ahead_refused.empty() ? "the read-ahead has the second CPU" : "");
  // The payloads move into the engine as it pulls them (no copy per unit);
  // frames_in() below only reads the PTS offsets, which stay.
  ts::UnitSource pull = [&u = units->units, i = std::size_t{0}]() mutable -> std::optional<ts::MotionUnit> {
    if (i >= u.size()) return std::nullopt;
    return std::move(u[i++]);
  };
  auto stats = ts::mux_motion(*reader, std::move(pull), output->sink(), *cfg);
  if (!stats) return fail("mux", stats.error().in_file(in), exit_code_for(stats.error()));
  // Nothing carried (the input ends before frame 0 is due): no output file
  // that looks signed and is not.
  if (stats->pes_count == 0 && stats->units_left > 0)
    return fail("mux",
                in + ": the input ends before the motion's first unit could go out (frame 0 at PTS " +
                    std::to_string(stats->start.wire_value()) + ", from " + stats->start_from +
                    "): nothing carried; give --start PTS to begin earlier",
                kExitBadInput);
  if (auto r = output->sink().finish(); !r) return fail("mux", r.error(), kExitOutput);
  // Stopped (SIGINT, SIGTERM, --duration): the input did not end, the run did.
  // The packet the stop cut off is no "cut packet" of the input.
  const bool stopped = src->stopped();
  if (stopped) stats->reader.trailing_bytes = 0;
  if (const ts::CopyPathStats c = output->copy_path(); args.verbosity() >= 1 && !c.fallback.empty())
    note("mux", *out + ": " + (c.on ? "copy path: " : "copy path off: ") + c.fallback);
  src->report("mux", args.verbosity());
  output->report("mux", args.verbosity());
  const std::size_t skipped_frames = frames_in(*units, stats->units_skipped);
  // Every fallback, one line each, on stderr and in the JSON's "warnings".
  // The engine's units are PES payloads: a packed v4 stream's hold several
  // frames, so the lines count frames and name the PES.
  std::vector<std::string> warnings = stats->warnings;
  const bool packed = !pack_mode_of(*units).empty();
  const auto count = [&](std::uint64_t n) {
    return std::to_string(n) + (packed ? " PES" : n == 1 ? " unit" : " units");
  };
  std::size_t left_frames = 0;
  if (stats->units_skipped > 0) {
    const std::uint64_t late = stats->units_skipped - stats->units_skipped_no_room;
    const std::string why =
        stats->units_skipped_no_room == 0 ? "the first PMT comes too late for the start of the motion"
        : late == 0
            ? "no null packet comes in time for the start of the motion (the input opens without any)"
            : "the first PMT comes too late for the start of the motion, and then no null packet in time";
    warnings.push_back(why + ": " + std::to_string(skipped_frames) + " frames (" +
                       count(stats->units_skipped) +
                       ") skipped; the motion starts at the next stream header (--strict: fail)");
  }
  if (stats->units_left > 0) {
    left_frames = units->frames - frames_carried(*units, units->units.size() - stats->units_left);
    char span[96];
    std::snprintf(span, sizeof span, "%.2f s of the clip's %.2f s",
                  units->fps > 0 ? left_frames / units->fps : 0.0,
                  units->fps > 0 ? static_cast<double>(units->frames) / units->fps : 0.0);
    warnings.push_back(
        (stopped ? "the run was stopped before the last " : "the input ends before the last ") +
        std::to_string(left_frames) + " frames (" + count(stats->units_left) + ", " + span +
        (stopped ? "): they are not carried" : "): they are not carried (--strict: fail instead)"));
  }
  if (budget_given && peak && *peak > cfg->max_bitrate_bps * 1.0001) {
    char b[200];
    std::snprintf(b, sizeof b,
                  "--budget %.1fk is under the motion's peak of %.1f kbit/s (with its catch-up room): the "
                  "descriptor announces %.1f kbit/s and the motion's 1 s peak may exceed it",
                  cfg->max_bitrate_bps / 1000, *peak / 1000, cfg->max_bitrate_bps / 1000);
    warnings.push_back(b);
  }
  for (const std::string& n : reader_notes(stats->reader, "not in the output")) warnings.push_back(n);
  if (stopped && src->udp == nullptr)
    warnings.push_back("stopped (a signal, or --duration) after " + std::to_string(stats->packets_in) +
                       " packets: the output holds what was muxed up to there");
  if (args.verbosity() >= 0) {
    for (const std::string& w : warnings) warn("mux", in + ": " + w);
    say_replaced_motion(in, *stats);
  }
  if (args.has("json")) {
    Json j = report(*stats, in, *out, skipped_frames, cfg->max_bitrate_bps);
    if (!full_speed.empty()) warnings.insert(warnings.begin(), full_speed);
    for (std::string& w : src->warnings()) warnings.push_back(std::move(w));  // udp:// input, --realtime
    for (std::string& w : output->warnings()) warnings.push_back(std::move(w));
    j["warnings"] = Json(warnings);
    j["frames_left"] = left_frames;
    add_replaced_motion_json(j, *stats);
    add_io_json(j, *src, *output);
    if (stopped && j["realtime"].is_object()) j["realtime"]["stopped"] = true;  // by a signal, too
    j["stopped"] = stopped;
    j["copy_path"] = output->copy_path_json();
    // v4: how the units were cut into PES (docs/format/ts-carriage.md §1.1, §1.2).
    const std::string mode = pack_mode_of(*units);
    j["pack_mode"] = mode.empty() ? Json(nullptr) : Json(mode);
    print_json(j);
  }
  return kExitOk;
}

}  // namespace signts::tools
