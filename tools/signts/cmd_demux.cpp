// SPDX-License-Identifier: MIT
// signts demux: get a motion stream back out of a TS (docs/tools/demux.md).
#include <cstdio>

#include "cli.hpp"
#include "commands.hpp"
#include "json_out.hpp"
#include "signts/codec/baf.hpp"
#include "signts/codec/codec.hpp"
#include "signts/core/file.hpp"
#include "signts/ts/demux.hpp"

namespace signts::tools {

namespace {
// Keeps stream units from the first stream header on (a receiver cannot
// decode before one), as .sgn bytes: written straight to --es, or kept for
// decoding into a BAF clip.
struct Collector {
  core::AtomicFile* es = nullptr;
  std::vector<std::uint8_t> sgn;
  bool keep = false;
  bool seen_header = false;
  std::size_t skipped_before_header = 0, bad_units = 0, headers = 0, access_units = 0;

  core::Result<void> take(ts::DemuxedUnit&& u) {
    auto units = codec::split_units(u.payload);
    if (!units || units->empty()) {
      ++bad_units;
      return {};
    }
    for (const codec::Unit& unit : *units) {
      if (unit.type == codec::UnitType::StreamHeader) {
        seen_header = true;
        ++headers;
      } else if (seen_header) {
        ++access_units;
      }
    }
    if (!seen_header) {
      ++skipped_before_header;
      return {};
    }
    if (es != nullptr) SIGNTS_RETURN_IF_ERROR(es->write(u.payload));
    if (keep) sgn.insert(sgn.end(), u.payload.begin(), u.payload.end());
    return {};
  }
};

Json report(const ts::DemuxStats& s, const Collector& c, std::size_t frames) {
  Json j = json_report("demux");
  j["pid"] = s.pid ? Json(*s.pid) : Json(nullptr);
  j["program"] = s.program;
  j["packets"] = s.packets_in;
  j["pid_packets"] = s.pid_packets;
  j["pes_count"] = s.units;
  j["stream_headers"] = c.headers;
  j["access_units"] = c.access_units;
  j["frames"] = frames;
  j["first_pts"] = s.first_pts ? Json(s.first_pts->ticks) : Json(nullptr);
  j["last_pts"] = s.last_pts ? Json(s.last_pts->ticks) : Json(nullptr);
  j["errors"] = Json{{"pes_dropped", s.pes_dropped},
                     {"cc_errors", s.cc_errors},
                     {"transport_errors", s.transport_errors},
                     {"scrambled", s.scrambled},
                     {"missing_pts", s.missing_pts},
                     {"bad_units", c.bad_units},
                     {"skipped_before_header", c.skipped_before_header},
                     {"sync_losses", s.reader.sync_losses}};
  j["pts_wraps"] = s.pts_wraps;
  return j;
}

void summary(const ts::DemuxStats& s, const Collector& c) {
  if (s.pes_dropped + s.cc_errors + s.transport_errors + c.bad_units + c.skipped_before_header == 0) return;
  std::fprintf(stderr,
               "signts demux: warning: %llu damaged units dropped, %llu CC errors, %llu transport errors, "
               "%zu units before the first stream header skipped\n",
               static_cast<unsigned long long>(s.pes_dropped + c.bad_units),
               static_cast<unsigned long long>(s.cc_errors),
               static_cast<unsigned long long>(s.transport_errors), c.skipped_before_header);
}
}  // namespace

int cmd_demux(int argc, char** argv) {
  ArgParser args("demux", "IN.ts (-o CLIP.baf | --es STREAM.sgn)",
                 "Extract the motion stream from a transport stream.");
  args.option("output", 'o', "FILE", "decoded motion clip (BAF)")
      .option("es", 0, "FILE", "the motion stream as carried (.sgn)")
      .option("pid", 0, "PID", "motion PID (default: found by its 'SGNT' registration descriptor)")
      .option("program", 0, "N", "look only in this programme")
      .flag("json", 0, "print a JSON report on stdout")
      .epilog("Example:\n  signts demux out.ts -o clip.baf");
  if (!args.parse(argc, argv)) return args.help_requested() ? kExitOk : usage_error(args);
  if (args.positionals().size() != 1) return fail("demux", "give exactly one input TS", kExitUsage);
  const std::string in = args.positionals()[0];
  const auto baf = args.get("output"), es = args.get("es");
  if (!baf && !es) return fail("demux", "give -o CLIP.baf or --es STREAM.sgn", kExitUsage);
  ts::DemuxConfig cfg;
  if (auto v = args.get("pid")) {
    auto p = parse_int(*v);
    if (!p || *p < 0 || *p > 0x1FFF) return fail("demux", "--pid must be 0..0x1FFF", kExitUsage);
    cfg.pid = static_cast<std::uint16_t>(*p);
  }
  if (auto v = args.get("program")) {
    auto p = parse_int(*v);
    if (!p || *p < 1 || *p > 0xFFFF) return fail("demux", "--program must be 1..65535", kExitUsage);
    cfg.program = static_cast<std::uint16_t>(*p);
  }
  auto src = ts::FileSource::open(in);
  if (!src) return fail("demux", src.error(), kExitBadInput);
  auto reader = ts::PacketReader::open(**src);
  if (!reader) return fail("demux", reader.error().in_file(in), kExitBadInput);
  std::optional<core::AtomicFile> es_file;
  if (es) {
    auto f = core::AtomicFile::create(*es);
    if (!f) return fail("demux", f.error(), kExitOutput);
    es_file.emplace(std::move(*f));
  }
  Collector c;
  c.es = es_file ? &*es_file : nullptr;
  c.keep = baf.has_value();
  auto stats = ts::demux_motion(*reader, cfg, [&](ts::DemuxedUnit&& u) { return c.take(std::move(u)); });
  if (!stats)
    return fail("demux", stats.error().in_file(in),
                stats.error().code == core::ErrorCode::Io ? kExitOutput : kExitBadInput);
  if (!c.seen_header)
    return fail("demux", in + ": no stream header in the motion PID: nothing to decode", kExitBadInput);
  std::size_t frames = 0;
  if (baf) {
    auto decoded = codec::decode_stream(c.sgn);
    if (!decoded) return fail("demux", decoded.error().in_file(in), kExitBadInput);
    frames = decoded->frames.size();
    if (auto r = codec::write_baf(*baf, codec::clip_from_stream(*decoded)); !r)
      return fail("demux", r.error(), kExitOutput);
  }
  if (es_file)
    if (auto r = es_file->commit(); !r) return fail("demux", r.error(), kExitOutput);
  if (args.verbosity() >= 0) summary(*stats, c);
  if (args.has("json")) print_json(report(*stats, c, frames));
  return kExitOk;
}

}  // namespace signts::tools
