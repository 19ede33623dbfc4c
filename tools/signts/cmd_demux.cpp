// SPDX-License-Identifier: MIT
// signts demux: get a motion stream back out of a TS (docs/tools/demux.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include "cli.hpp"
#include "codec_options.hpp"
#include "commands.hpp"
#include "json_out.hpp"
#include "sibling.hpp"
#include "signts/codec/baf.hpp"
#include "signts/codec/codec.hpp"
#include "signts/codec/stream_decoder.hpp"
#include "signts/core/file.hpp"
#include "signts/import/pose_export.hpp"
#include "signts/ts/demux.hpp"
#include "ts_io_options.hpp"
#include "unit_timer.hpp"

namespace signts::tools {

namespace {
// Streams what the demuxer yields: the stream units from the first stream header
// on go straight to --es (a receiver cannot decode before one), and are decoded
// on the fly into BAF frames that keep their PTS. Constant memory; damaged
// access units are dropped and counted, not fatal.
struct Collector {
  core::AtomicFile* es = nullptr;
  core::AtomicFile* baf = nullptr;
  std::string pose_path;                         // -o CLIP.pose: keypoints (import.md §4.1), frame by frame
  std::optional<import::PoseStreamWriter> pose;  // made at the first decoded frame (it needs the header)
  codec::StreamDecoder decoder;
  std::vector<codec::Frame> frames;  // frames of the current unit only
  std::size_t frames_written = 0;
  bool header_written = false;
  bool es_started = false;                                      // --es: the first header written
  std::optional<std::int64_t> first_frame_pts, last_frame_pts;  // of the decoded frames
  UnitTimer timer{decoder};

  // -o keeps what decoded: no invented frames (held units dropped).
  Collector() { decoder.drop_held(true); }

  core::Result<void> take(ts::DemuxedUnit&& u) {
    return timer.take(std::move(u),
                      [this](ts::DemuxedUnit&& x, std::int64_t pts) { return process(std::move(x), pts); });
  }
  core::Result<void> finish() {
    return timer.finish([this](ts::DemuxedUnit&& x, std::int64_t pts) { return process(std::move(x), pts); });
  }

  core::Result<void> process(ts::DemuxedUnit&& u, std::int64_t pts) {
    frames.clear();
    const bool decode = baf != nullptr || !pose_path.empty();
    const std::size_t frames_before = decoder.stats().frames,
                      skipped_before = decoder.stats().skipped_before_header;
    if (!decode)
      decoder.check(u.payload);  // --es only: the same counts, no frames made
    else
      decoder.push(u.payload, pts, frames);
    // The first and last decoded frames' PTS (a packed v4 PES carries several).
    if (const std::size_t n = decoder.stats().frames - frames_before; n > 0 && decoder.header()) {
      const codec::FrameRate rate = decoder.header()->rate;
      const auto at = [&](std::size_t k) {
        return pts + std::llround(static_cast<double>(k) * 90000.0 * rate.den / rate.num);
      };
      const std::size_t skipped = decoder.stats().skipped_before_header - skipped_before;
      const std::int64_t first = frames.empty() ? at(skipped) : frames.front().pts_90k.value_or(at(skipped));
      const std::int64_t last =
          frames.empty() ? at(skipped + n - 1) : frames.back().pts_90k.value_or(at(skipped + n - 1));
      if (!first_frame_pts) first_frame_pts = first;
      last_frame_pts = last;
    }
    if (decoder.header() == nullptr) return {};  // still waiting for a stream header
    if (es != nullptr) {
      if (!es_started) {  // from the first header on: units before it no reader can decode
        auto units = codec::split_units(u.payload);
        if (!units) return {};
        const auto first = std::find_if(units->begin(), units->end(), [](const codec::Unit& x) {
          return x.type == codec::UnitType::StreamHeader;
        });
        if (first != units->end())
          SIGNTS_RETURN_IF_ERROR(
              es->write(u.payload.data() + first->offset, u.payload.size() - first->offset));
        es_started = true;
      } else {
        SIGNTS_RETURN_IF_ERROR(es->write(u.payload));
      }
    }
    if (!decode || frames.empty()) return {};
    if (!header_written) {
      const codec::Clip h = clip_header(*decoder.header());
      if (baf != nullptr) SIGNTS_RETURN_IF_ERROR(baf->write(codec::baf_header(h)));
      if (!pose_path.empty()) {
        SIGNTS_ASSIGN_OR_RETURN(auto w, import::PoseStreamWriter::create(pose_path, h.skeleton, h.rate));
        pose.emplace(std::move(w));
      }
      header_written = true;
    }
    for (const auto& f : frames) {
      if (baf != nullptr) SIGNTS_RETURN_IF_ERROR(baf->write(codec::baf_frame(frames_written, f)));
      if (pose) SIGNTS_RETURN_IF_ERROR(pose->add(f));
      ++frames_written;
    }
    return {};
  }

  static codec::Clip clip_header(const codec::StreamHeader& h) {
    codec::DecodedStream d;
    d.header = h;
    codec::Clip c = codec::clip_from_stream(d);
    c.set_meta("source", "signts demux (" + codec::codec_name(h.codec) + " stream)");
    return c;
  }
};

Json report(const ts::DemuxStats& s, const Collector& c, const std::string& in) {
  const codec::StreamDecoderStats& d = c.decoder.stats();
  Json j = json_report("demux");
  j["input"] = in;
  j["pid"] = s.pid ? Json(*s.pid) : Json(nullptr);
  j["program"] = s.program;
  j["packets"] = s.packets_in;
  j["pid_packets"] = s.pid_packets;
  j["pes_count"] = s.pes;
  j["split_pes"] = s.split_pes;
  j["stream_headers"] = d.headers;
  j["access_units"] = d.access_units;
  j["frames"] = d.frames;
  // The first and last decoded frames (a packed PES's PTS is its first unit's).
  j["first_pts"] = c.first_frame_pts ? Json(*c.first_frame_pts)
                   : s.first_pts     ? Json(s.first_pts->ticks)
                                     : Json(nullptr);
  j["last_pts"] = c.last_frame_pts ? Json(*c.last_frame_pts)
                  : s.last_pts     ? Json(s.last_pts->ticks)
                                   : Json(nullptr);
  j["errors"] = Json{
      {"pes_dropped", s.pes_dropped},
      {"cc_errors", s.cc_errors},
      {"transport_errors", s.transport_errors},
      {"scrambled", s.scrambled},
      {"missing_pts", s.missing_pts},
      {"partial_units_dropped", s.partial_units_dropped},
      {"bad_split", s.bad_split},
      {"first_bad_split_packet", s.first_bad_split_packet ? Json(*s.first_bad_split_packet) : Json(nullptr)},
      {"damaged_units", d.damaged_units + d.bad_framing + d.bad_headers},
      {"held_units", d.held_units},
      {"skipped_before_header", d.skipped_before_header},
      {"sync_losses", s.reader.sync_losses},
      {"bytes_skipped", s.reader.bytes_skipped},
      {"trailing_bytes", s.reader.trailing_bytes}};
  j["units_cut_at_end"] = s.units_cut_at_end;
  j["pts_wraps"] = s.pts_wraps;
  j["found_by"] = s.found_by;
  Json others = Json::array();
  for (const auto& [program, pid] : s.other_motion_pids)
    others.push_back(Json{{"program", program}, {"pid", pid}});
  j["other_motion_pids"] = others;
  Json switches = Json::array();
  for (const ts::DemuxStats::PidSwitch& w : s.pid_switches)
    switches.push_back(
        Json{{"packet", w.packet_index}, {"from", w.from}, {"to", w.to}, {"found_by", w.found_by}});
  j["pid_switches"] = switches;
  j["pts_rebuilt"] = c.timer.pts_rebuilt;
  j["pts_outliers"] = c.timer.pts_outliers;
  j["pts_jumps"] = c.timer.pts_jumps;
  j["losses_without_pts"] = c.timer.losses_untimed;
  return j;
}

// The fallbacks and damage of a run, one line each (without "IN: "): stderr and
// the JSON's "warnings".
std::vector<std::string> warnings_of(const ts::DemuxStats& s, const Collector& c) {
  const codec::StreamDecoderStats& d = c.decoder.stats();
  std::vector<std::string> w;
  for (const std::string& n : reader_notes(s.reader, "not read")) w.push_back(n);
  if (!s.other_motion_pids.empty() && s.pid) {
    std::string list;
    for (const auto& [program, pid] : s.other_motion_pids)
      list += (list.empty() ? "" : ", ") + pid_hex(pid) + " (programme " + std::to_string(program) + ")";
    w.push_back(std::to_string(s.other_motion_pids.size()) + " more motion PID" +
                (s.other_motion_pids.size() > 1 ? "s" : "") + " in the input: " + list + "; demuxed " +
                pid_hex(*s.pid) + " (" + s.found_by + "); --pid chooses another");
  }
  for (std::string& x : pid_switch_notes(s)) w.push_back(std::move(x));
  if (s.found_by == "content" && s.pid)
    w.push_back("no PMT registers 'SGNT' (a remux dropped the descriptor): motion PID " +
                std::to_string(*s.pid) + " found by its stream header");
  for (std::string& x : c.timer.warnings()) w.push_back(std::move(x));
  if (s.first_bad_split_packet)
    w.push_back(std::to_string(s.bad_split) +
                " split payloads do not fit the unit before them (docs/format/ts-carriage.md §1.2), the "
                "first in the PES from packet " +
                std::to_string(*s.first_bad_split_packet) + ": their units are skipped");
  const std::size_t damaged = d.damaged_units + d.bad_framing + d.bad_headers;
  const std::uint64_t partial = s.partial_units_dropped + s.bad_split;
  if (d.held_units > 0)
    w.push_back(std::to_string(d.held_units) +
                " access units depend on one that was lost (v4 decodes again from the next key frame, "
                "docs/format/v4.md §7): their frames are left out, not held");
  if (s.pes_dropped + s.cc_errors + s.transport_errors + s.scrambled + damaged + d.skipped_before_header +
          partial ==
      0)
    return w;
  char line[512];
  std::snprintf(
      line, sizeof line,
      "%llu damaged PES, %llu units cut by a loss and %zu undecodable units dropped, %llu CC errors, "
      "%llu transport errors, %llu scrambled packets, %zu units before the first stream header "
      "skipped%s%s",
      static_cast<unsigned long long>(s.pes_dropped), static_cast<unsigned long long>(partial), damaged,
      static_cast<unsigned long long>(s.cc_errors), static_cast<unsigned long long>(s.transport_errors),
      static_cast<unsigned long long>(s.scrambled), d.skipped_before_header,
      d.first_problem.empty() ? "" : "; first: ", d.first_problem.c_str());
  w.push_back(line);
  return w;
}
}  // namespace

namespace {
int render_from_ts(const std::string& in, const std::string& out, const ts::DemuxStats& stats,
                   int verbosity) {
  std::vector<std::string> a = {in, "-o", out};
  if (stats.pid) a.insert(a.end(), {"--pid", std::to_string(*stats.pid)});
  if (verbosity < 0) a.push_back("-q");
  const int rc = run_sibling("signts-render", a);
  return rc == kExitOk
             ? rc
             : fail("demux", "rendering " + out + " failed (signts-render exit " + std::to_string(rc) + ")",
                    rc);
}

std::optional<std::uint16_t> parse_u16_option(const ArgParser& args, const char* name, long lo, long hi,
                                              int& error) {
  auto v = args.get(name);
  if (!v) return std::nullopt;
  auto p = parse_int(*v);
  if (!p || *p < lo || *p > hi) {
    error =
        fail("demux", std::string("--") + name + " must be " + std::to_string(lo) + ".." + std::to_string(hi),
             kExitUsage);
    return std::nullopt;
  }
  return static_cast<std::uint16_t>(*p);
}

core::Result<std::optional<core::AtomicFile>> open_output(const std::optional<std::string>& path) {
  if (!path) return std::optional<core::AtomicFile>();
  SIGNTS_ASSIGN_OR_RETURN(auto f, core::AtomicFile::create(*path));
  return std::optional<core::AtomicFile>(std::move(f));
}
}  // namespace

int cmd_demux(int argc, char** argv) {
  ArgParser args("demux", "IN.ts (-o CLIP.baf | --es STREAM.sgn | --render OUT.mp4)",
                 "Extract the motion stream from a transport stream.");
  args.option("output", 'o', "FILE",
              "decoded motion clip (BAF: every frame keeps its PTS; CLIP.pose: MediaPipe Holistic keypoints)")
      .option("es", 0, "FILE", "the motion stream as carried (.sgn)")
      .option("render", 0, "FILE", "also render the signer, timed by the PTS (.mp4 or frames/%05d.png)")
      .option("pid", 0, "PID", "motion PID (default: found by its 'SGNT' registration descriptor)")
      .option("program", 0, "N", "look only in this programme")
      .flag("json", 0, "print a JSON report on stdout")
      .epilog(
          "IN.ts: a file, - (standard input) or udp://[@][ADDRESS]:PORT[?options]\n"
          "Example:\n  signts demux out.ts -o clip.baf --render signer.mp4");
  add_ts_input_options(args);
  add_read_ahead_option(args);
  if (!args.parse(argc, argv)) return args.help_requested() ? kExitOk : usage_error(args);
  std::string read_ahead;
  if (const std::string e = read_ahead_mode(args, read_ahead); !e.empty())
    return fail("demux", e, kExitUsage);
  if (args.positionals().size() != 1) return fail("demux", "give exactly one input TS", kExitUsage);
  const std::string in = args.positionals()[0];
  const auto baf = args.get("output"), es = args.get("es"), render = args.get("render");
  if (!baf && !es && !render)
    return fail("demux", "give -o CLIP.baf, --es STREAM.sgn or --render OUT.mp4", kExitUsage);
  for (const auto& o : {baf, es, render})
    if (o)
      if (auto r = core::check_output_is_not_input(*o, in); !r) return fail("demux", r.error(), kExitUsage);
  if (args.has("json") && ((baf && *baf == "-") || (es && *es == "-") || (render && *render == "-")))
    return fail("demux", "--json and an output to - would both write standard output", kExitUsage);
  if (auto r = core::check_outputs_differ(
          {{"-o", baf.value_or("")}, {"--es", es.value_or("")}, {"--render", render.value_or("")}});
      !r)
    return fail("demux", r.error(), kExitUsage);
  ts::DemuxConfig cfg;
  int bad = kExitOk;
  cfg.pid = parse_u16_option(args, "pid", 0, 0x1FFF, bad);
  cfg.program = parse_u16_option(args, "program", 1, 0xFFFF, bad);
  if (bad != kExitOk) return bad;
  if (render && (in == "-" || ts::is_udp_url(in)))
    return fail("demux", "--render reads the input a second time: give a file (or demux -o, then render)",
                kExitUsage);
  auto src = open_ts_input(in, args);
  if (!src) return fail("demux", src.error().in_file(in), ts_io_exit_code(src.error(), kExitBadInput));
  enable_read_ahead(*src, read_ahead);
  auto reader = ts::PacketReader::open(*src->source);
  if (!reader) return fail("demux", src->explain(reader.error()), kExitBadInput);
  auto es_file = open_output(es);
  if (!es_file) return fail("demux", es_file.error(), kExitOutput);
  // -o CLIP.pose: keypoints in the MediaPipe Holistic layout instead of BAF.
  const bool as_pose = baf && names_pose_file(*baf);
  auto baf_file = open_output(as_pose ? std::nullopt : baf);
  if (!baf_file) return fail("demux", baf_file.error(), kExitOutput);
  Collector c;
  c.es = *es_file ? &**es_file : nullptr;
  c.baf = *baf_file ? &**baf_file : nullptr;
  if (as_pose) c.pose_path = *baf;
  auto stats = ts::demux_motion(*reader, cfg, [&](ts::DemuxedUnit&& u) { return c.take(std::move(u)); });
  if (stats)
    if (auto r = c.finish(); !r) return fail("demux", r.error(), exit_code_for(r.error()));
  if (!stats)
    return fail("demux", stats.error().file.empty() ? stats.error().in_file(in) : stats.error(),
                exit_code_for(stats.error()));
  if (c.decoder.header() == nullptr) {
    const std::string pid = stats->pid ? pid_hex(*stats->pid) : "?";
    if (cfg.pid && stats->pid_packets == 0)
      return fail("demux", in + ": PID " + pid + " has no packets in the input", kExitBadInput);
    if (cfg.pid)
      return fail("demux",
                  in + ": PID " + pid + " carries no signts motion stream (no stream header in its " +
                      std::to_string(stats->pes) + " PES)",
                  kExitBadInput);
    return fail("demux", in + ": no usable stream header on motion PID " + pid + ": nothing to decode",
                kExitBadInput);
  }
  if ((c.baf || !c.pose_path.empty()) && !c.header_written)
    return fail("demux", in + ": no access unit could be decoded", kExitBadInput);
  for (auto* f : {c.es, c.baf})
    if (f != nullptr)
      if (auto r = f->commit(); !r) return fail("demux", r.error(), kExitOutput);
  if (c.pose)
    if (auto r = c.pose->finish(); !r) return fail("demux", r.error(), kExitOutput);
  const std::vector<std::string> warnings = warnings_of(*stats, c);
  if (args.verbosity() >= 0)
    for (const std::string& w : warnings) warn("demux", in + ": " + w);
  if (args.verbosity() >= 1 && stats->units_cut_at_end > 0)
    warn("demux", in + ": the input ends inside a motion unit (its PES never came): that unit is dropped");
  src->report("demux", args.verbosity());
  if (args.has("json")) {
    Json j = report(*stats, c, in);
    std::vector<std::string> all = warnings;
    for (std::string& w : src->warnings()) all.push_back(std::move(w));  // a udp:// input's
    j["warnings"] = all;
    j["udp_input"] = src->json();
    print_json(j);
  }
  if (render) return render_from_ts(in, *render, *stats, args.verbosity());
  return kExitOk;
}

}  // namespace signts::tools
