// SPDX-License-Identifier: MIT
// signts render: draw the avatar of a motion clip into an H.264 video or PNG
// frames, headless (OSMesa). Parse -> run (signts::render) -> report.
#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>

#include "cli.hpp"
#include "codec_options.hpp"
#include "commands.hpp"
#include "json_out.hpp"
#include "progress.hpp"
#include "signts/codec/baf.hpp"
#include "signts/codec/stream_decoder.hpp"
#include "signts/core/file.hpp"
#include "signts/render/frame_sink.hpp"
#include "signts/render/scene_file.hpp"
#include "signts/render/stream_renderer.hpp"
#include "signts/ts/demux.hpp"
#include "signts/ts/packet_reader.hpp"
#include "ts_io_options.hpp"
#include "unit_timer.hpp"

namespace signts::tools {
namespace {

constexpr const char* kCmd = "render";

/// A usage or input failure: the message has been printed, `code` is the exit code.
struct Failed {
  int code;
};

void define_options(ArgParser& a) {
  a.option("output", 'o', "FILE", "out.mp4 (or .mkv, .mov), frames/%05d.png, or still.png (one frame)")
      .option(
          "format", 'f', "NAME",
          "png, or a container (mp4, matroska or mkv, mov, mpegts or ts, avi, h264) when -o does not tell: "
          "a device, or '-' for standard output")
      .option("size", 0, "WxH", "size of one view in pixels (default 640x480)")
      .option("pid", 0, "PID", "TS input: the motion PID (default: found by its 'SGNT' registration)")
      .option("frames", 0, "A:B", "frames A to B-1 (default all); 'N' for frame N alone; A: or :B")
      .option("background", 0, "COLOUR", "#rrggbb or r,g,b in [0, 1]")
      .option("scene", 0, "FILE", "scene file: camera, lights, background (docs/tools/render.md)")
      .option("camera-location", 0, "X,Y,Z", "camera position in mm (default 0,1385,2500)")
      .option("camera-direction", 0, "X,Y,Z", "viewing direction (default 0,0,-1)")
      .option("camera-target", 0, "X,Y,Z", "look at this point (sets the direction)")
      .option("camera-up", 0, "X,Y,Z", "camera up vector (default 0,1,0)")
      .option("fov", 0, "DEG", "vertical field of view in degrees (default 19)")
      .option("aspect", 0, "R", "width/height of the projection; 0 = from --size (default)")
      .option("near", 0, "MM", "near clipping distance (default 100)")
      .option("far", 0, "MM", "far clipping distance (default 10000)")
      .option("light", 0, "'NAME PROP V..'", "create or change a light, e.g. 'key diffuse 1 1 1'", true)
      .option("global-light", 0, "COLOUR", "global ambient light colour")
      .option("compare", 0, "FILE.baf", "draw this clip beside the input (e.g. the decoded one)")
      .option("supersample", 0, "N", "anti-aliasing: render N x N larger and filter down, 1..4 (default 2)")
      .option("crf", 0, "N", "H.264 quality, 0 (lossless) .. 51 (default 20)")
      .flag("print-scene", 0, "print the effective scene file and exit")
      .flag("json", 0, "print a JSON summary on stdout")
      .epilog(
          "Examples:\n  signts render clip.baf -o clip.mp4\n  signts render clip.baf --frames 0:10 -o "
          "frames/%05d.png\n"
          "  signts render clip.baf --compare decoded.baf -o compare.mp4\n"
          "  signts render clip.baf -f matroska -o - | ffplay -\n");
}

std::optional<std::pair<int, int>> parse_size(const std::string& s) {
  const auto x = s.find('x');
  if (x == std::string::npos) return std::nullopt;
  auto w = parse_int(s.substr(0, x)), h = parse_int(s.substr(x + 1));
  if (!w || !h || *w < 16 || *h < 16 || *w > 4096 || *h > 4096) return std::nullopt;
  return std::pair<int, int>{static_cast<int>(*w), static_cast<int>(*h)};
}

std::optional<render::FrameRange> parse_range(const std::string& s) {
  const auto colon = s.find(':');
  auto bound = [](const std::string& t, std::size_t fallback) -> std::optional<std::size_t> {
    if (t.empty()) return fallback;
    auto v = parse_int(t);
    if (!v || *v < 0) return std::nullopt;
    return static_cast<std::size_t>(*v);
  };
  if (colon == std::string::npos) {
    auto n = bound(s, 0);
    if (!n || s.empty()) return std::nullopt;
    return render::FrameRange{*n, *n + 1};
  }
  auto a = bound(s.substr(0, colon), 0), b = bound(s.substr(colon + 1), SIZE_MAX);
  if (!a || !b || *a >= *b) return std::nullopt;
  return render::FrameRange{*a, *b};
}

/// Applies "KEYWORD VALUE" to the scene, failing as a usage error.
std::optional<Failed> apply(render::Scene& scene, const std::string& option, const std::string& statement) {
  auto r = render::apply_scene_statement(statement, scene);
  if (r) return std::nullopt;
  return Failed{fail(kCmd, "--" + option + ": " + r.error().detail, kExitUsage)};
}

std::optional<Failed> apply_vector(render::Scene& scene, const ArgParser& a, const char* option,
                                   const char* prop) {
  const auto v = a.get(option);
  if (!v) return std::nullopt;
  auto p = render::parse_vec3(*v);
  if (!p) return Failed{fail(kCmd, std::string("--") + option + ": " + p.error().detail, kExitUsage)};
  return apply(scene, option,
               std::string("camera ") + prop + " " + std::to_string(p->x) + " " + std::to_string(p->y) + " " +
                   std::to_string(p->z));
}

std::optional<Failed> apply_colour(render::Scene& scene, const ArgParser& a, const char* option,
                                   const char* kw) {
  const auto v = a.get(option);
  if (!v) return std::nullopt;
  auto c = render::parse_colour(*v);
  if (!c) return Failed{fail(kCmd, std::string("--") + option + ": " + c.error().detail, kExitUsage)};
  return apply(
      scene, option,
      std::string(kw) + " " + std::to_string(c->r) + " " + std::to_string(c->g) + " " + std::to_string(c->b));
}

/// Standard scene, then --scene, then the single options, in that order.
std::optional<Failed> build_scene(const ArgParser& a, render::Scene& scene) {
  if (auto file = a.get("scene")) {
    if (auto r = render::apply_scene_file(*file, scene); !r)
      return Failed{fail(kCmd, r.error(), kExitBadInput)};
  }
  for (const auto& [opt, prop] : {std::pair{"camera-location", "location"},
                                  {"camera-direction", "direction"},
                                  {"camera-target", "target"},
                                  {"camera-up", "up"}})
    if (auto f = apply_vector(scene, a, opt, prop)) return f;
  for (const auto& [opt, prop] :
       {std::pair{"fov", "fov"}, {"aspect", "aspect"}, {"near", "near"}, {"far", "far"}})
    if (auto v = a.get(opt)) {
      if (!parse_double(*v))
        return Failed{fail(kCmd, std::string("--") + opt + " must be a number", kExitUsage)};
      if (auto f = apply(scene, opt, std::string("camera ") + prop + " " + *v)) return f;
    }
  if (auto f = apply_colour(scene, a, "background", "background")) return f;
  if (auto f = apply_colour(scene, a, "global-light", "global_light")) return f;
  for (const auto& l : a.get_all("light"))
    if (auto f = apply(scene, "light", "light " + l)) return f;
  return std::nullopt;
}

/// Reads the input clip. BAF today; the motion stream (.sgn) and TS inputs
/// are added here when their decoders exist.

struct Request {
  std::string input, output;
  std::optional<std::string> compare;
  std::optional<std::uint16_t> pid;
  render::FrameRange range;
  render::StreamRenderOptions options;
  int crf = 20;
  std::string format;
  bool json = false;
  int verbosity = 0;
};

std::optional<Failed> parse_numbers(const ArgParser& a, Request& q) {
  const auto size = parse_size(a.get_or("size", "640x480"));
  if (!size)
    return Failed{fail(kCmd, "--size must be WxH with 16..4096 pixels each way, e.g. 640x480", kExitUsage)};
  q.options.view.width = size->first;
  q.options.view.height = size->second;
  auto ss = parse_int(a.get_or("supersample", "2"));
  if (!ss || *ss < 1 || *ss > 4) return Failed{fail(kCmd, "--supersample must be 1..4", kExitUsage)};
  q.options.view.supersample = static_cast<int>(*ss);
  auto crf = parse_int(a.get_or("crf", "20"));
  if (!crf || *crf < 0 || *crf > 51) return Failed{fail(kCmd, "--crf must be 0..51", kExitUsage)};
  q.crf = static_cast<int>(*crf);
  if (auto fr = a.get("frames")) {
    auto r = parse_range(*fr);
    if (!r) return Failed{fail(kCmd, "--frames must be A:B with A < B, A:, :B or N", kExitUsage)};
    q.range = *r;
  }
  q.format = a.get_or("format", "");
  if (render::sink_kind(a.get_or("output", ""), q.format) == render::SinkKind::SinglePng)
    q.range.end = q.range.first + 1;
  return std::nullopt;
}

std::optional<Failed> parse_request(const ArgParser& a, Request& q) {
  const bool print_only = a.has("print-scene");
  if (a.positionals().size() != (print_only ? a.positionals().size() : 1))
    return Failed{fail(kCmd, "give exactly one input clip (see --help)", kExitUsage)};
  if (!print_only) q.input = a.positionals()[0];
  q.json = a.has("json");
  q.verbosity = a.verbosity();
  q.compare = a.get("compare");
  if (auto v = a.get("pid")) {
    auto p = parse_int(*v);
    if (!p || *p < 0 || *p > 0x1FFF) return Failed{fail(kCmd, "--pid must be 0..0x1FFF", kExitUsage)};
    q.pid = static_cast<std::uint16_t>(*p);
  }
  if (auto f = parse_numbers(a, q)) return f;
  if (auto f = build_scene(a, q.options.scene)) return f;
  if (print_only) return std::nullopt;
  auto out = a.get("output");
  if (!out) return Failed{fail(kCmd, "no output: give -o out.mp4 or -o frames/%05d.png", kExitUsage)};
  q.output = *out;
  if (q.json && q.output == "-")
    return Failed{fail(kCmd, "--json and -o - would both write standard output", kExitUsage)};
  for (const std::optional<std::string>& from : {std::optional<std::string>(q.input), q.compare})
    if (from)
      if (auto r = core::check_output_is_not_input(q.output, *from); !r)
        return Failed{fail(kCmd, r.error(), kExitUsage)};
  return std::nullopt;
}

// The report's keys up to `seconds`, the same for clip and TS inputs (render.md, JSON).
Json video_report(const Request& q, std::uint64_t frames, int width, int height, codec::FrameRate rate,
                  double seconds) {
  Json j = json_report(kCmd);
  j["input"] = q.input;
  j["compare"] = q.compare ? Json(*q.compare) : Json(nullptr);
  j["output"] = q.output;
  const auto kind = render::sink_kind(q.output, q.format);
  j["format"] = kind == render::SinkKind::Video         ? "h264"
                : kind == render::SinkKind::PngSequence ? "png_sequence"
                                                        : "png";
  j["first_frame"] = q.range.first;
  j["frames"] = frames;
  j["width"] = width;
  j["height"] = height;
  j["frame_rate"] = std::to_string(rate.num) + "/" + std::to_string(rate.den);
  j["seconds"] = round_to(seconds, 3);
  return j;
}

void report(const Request& q, const codec::Clip& clip, const render::RenderSummary& s,
            const std::vector<std::string>& warnings) {
  if (!q.json) return;
  Json j = video_report(q, s.frames, s.width, s.height, clip.rate, s.seconds);
  j["warnings"] = warnings;
  print_json(j);
}

// TS input: demux, decode and render frame by frame, each at its own PTS
// (constant memory). The sink opens at the first stream header, which gives the rate.
struct TsRender {
  const Request& q;
  codec::StreamDecoder decoder;
  std::unique_ptr<render::FrameSink> sink;
  std::optional<render::StreamRenderer> renderer;
  std::vector<codec::Frame> frames;
  std::size_t index = 0;
  std::optional<std::int64_t> first_pts;
  std::int64_t last_pts = 0;
  UnitTimer timer{decoder};  // the avatar holds over held units (the decoder gives them)
  std::uint64_t jumps_seen = 0;
  std::int64_t shift = 0;  // a confirmed jump (a join) continues the video instead of a gap

  core::Result<void> take(ts::DemuxedUnit&& u) {
    return timer.take(std::move(u),
                      [this](ts::DemuxedUnit&& x, std::int64_t pts) { return process(x, pts); });
  }
  core::Result<void> finish() {
    return timer.finish([this](ts::DemuxedUnit&& x, std::int64_t pts) { return process(x, pts); });
  }
  core::Result<void> process(const ts::DemuxedUnit& u, std::int64_t pts) {
    frames.clear();
    decoder.push(u.payload, pts, frames);
    if (timer.pts_jumps != jumps_seen && !frames.empty() && first_pts) {
      jumps_seen = timer.pts_jumps;
      const codec::FrameRate rate = decoder.header()->rate;
      shift = last_pts + std::llround(90000.0 * rate.den / rate.num) - frames.front().pts_90k.value_or(pts);
    }
    for (auto& f : frames) {
      const std::size_t n = index++;
      if (n < q.range.first || n >= q.range.end) continue;
      if (!renderer) SIGNTS_RETURN_IF_ERROR(open(decoder.header()->rate));
      const std::int64_t at = f.pts_90k.value_or(pts) + shift;
      if (!first_pts) first_pts = at;
      last_pts = at;
      SIGNTS_RETURN_IF_ERROR(renderer->push(f, static_cast<double>(at - *first_pts) / 90000.0));
    }
    return {};
  }
  core::Result<void> open(codec::FrameRate rate) {
    SIGNTS_ASSIGN_OR_RETURN(sink, render::open_frame_sink(q.output, {rate, q.crf, q.range.first, q.format}));
    SIGNTS_ASSIGN_OR_RETURN(auto r, render::StreamRenderer::create(q.options, *sink));
    renderer.emplace(std::move(r));
    return {};
  }
};

int run_ts(const Request& q, const std::vector<std::uint8_t>* bytes) {
  if (q.compare) return fail(kCmd, "--compare needs clip inputs, not a transport stream", kExitUsage);
  std::optional<ts::MemorySource> memory;
  std::unique_ptr<ts::FileSource> file;
  ts::ByteSource* source = nullptr;
  if (bytes != nullptr) {
    memory.emplace(*bytes);
    source = &*memory;
  } else {
    auto src = ts::FileSource::open(q.input);
    if (!src) return fail(kCmd, src.error(), kExitBadInput);
    file = std::move(src).value();
    source = file.get();
  }
  auto reader = ts::PacketReader::open(*source);
  if (!reader) return fail(kCmd, reader.error().in_file(q.input), kExitBadInput);
  TsRender t{q};
  ts::DemuxConfig cfg;
  cfg.pid = q.pid;
  auto stats = ts::demux_motion(*reader, cfg, [&](ts::DemuxedUnit&& u) { return t.take(std::move(u)); });
  if (stats)
    if (auto r = t.finish(); !r) return fail(kCmd, r.error(), kExitOutput);
  if (!stats) {
    const auto code = stats.error().code;
    const int exit = code == core::ErrorCode::Io                ? kExitOutput
                     : code == core::ErrorCode::InvalidArgument ? kExitUsage
                                                                : kExitBadInput;
    return fail(kCmd, stats.error().file.empty() ? stats.error().in_file(q.input) : stats.error(), exit);
  }
  if (!t.renderer) {
    // Say why: a PID with no packets, or none of a signts stream, before the range.
    char pid[16];
    std::snprintf(pid, sizeof pid, "0x%04X", static_cast<unsigned>(q.pid.value_or(0)));
    if (q.pid && stats->pid_packets == 0)
      return fail(kCmd, q.input + ": PID " + pid + " has no packets", kExitBadInput);
    if (q.pid && t.decoder.stats().headers == 0)
      return fail(kCmd, q.input + ": PID " + pid + " carries no signts motion stream (no stream header)",
                  kExitBadInput);
    return fail(kCmd, q.input + ": no decodable motion frames in the range", kExitBadInput);
  }
  if (auto r = t.renderer->finish(); !r) return fail(kCmd, r.error(), kExitOutput);
  // What demux would warn of: the video holds the last pose over what was lost.
  const auto& d = t.decoder.stats();
  const std::size_t damaged = d.damaged_units + d.bad_framing + d.bad_headers;
  std::vector<std::string> warnings = reader_notes(stats->reader, "not read");
  for (std::string& w : pid_switch_notes(*stats)) warnings.push_back(std::move(w));
  for (std::string& w : t.timer.warnings()) warnings.push_back(std::move(w));
  if (t.timer.pts_jumps > 0)
    warnings.push_back("the video goes on from one frame to the next across the PTS jumps, without a gap");
  {
    std::string lost;
    const auto add = [&](std::uint64_t n, const char* what) {
      if (n > 0) lost += (lost.empty() ? "" : ", ") + std::to_string(n) + " " + what;
    };
    add(stats->cc_errors, "CC errors");
    add(stats->pes_dropped, "damaged PES");
    add(stats->partial_units_dropped + stats->bad_split, "units cut by a loss");
    add(stats->transport_errors, "transport errors");
    add(stats->scrambled, "scrambled packets");
    add(damaged, "undecodable units");
    if (!lost.empty())
      warnings.push_back(
          lost + ": the avatar holds its last pose over the loss (signts demux --json counts each kind)");
  }
  if (q.verbosity >= 0)
    for (const auto& w : warnings) warn(kCmd, q.input + ": " + w);
  if (q.json) {
    const codec::FrameRate rate = t.decoder.header()->rate;
    // seconds: the output's own length (gaps in the stream stay gaps, frames at one time follow each other).
    Json j = video_report(q, t.renderer->frames(), q.options.view.width, q.options.view.height, rate,
                          static_cast<double>(t.sink->frame_periods()) * rate.den / rate.num);
    j["pid"] = stats->pid ? Json(*stats->pid) : Json(nullptr);
    j["cc_errors"] = stats->cc_errors;
    j["damaged_units"] = damaged;
    j["warnings"] = warnings;
    print_json(j);
  }
  return kExitOk;
}

bool is_transport_stream(const std::string& path) {
  auto src = ts::FileSource::open(path);
  if (!src) return false;
  return ts::PacketReader::open(**src).ok();
}

int run(const Request& q) {
  // Standard input is read once, whole: a TS from it is rendered from memory.
  std::optional<std::vector<std::uint8_t>> stdin_bytes;
  if (q.input == "-") {
    auto b = core::read_file("-");
    if (!b) return fail(kCmd, b.error(), kExitBadInput);
    stdin_bytes = std::move(b).value();
    ts::MemorySource probe(*stdin_bytes);
    if (ts::PacketReader::open(probe).ok()) return run_ts(q, &*stdin_bytes);
  } else if (is_transport_stream(q.input)) {
    return run_ts(q, nullptr);
  }
  auto clip =
      stdin_bytes ? load_clip_bytes(*stdin_bytes, q.input) : load_clip(q.input, kCmd, q.verbosity < 0);
  if (!clip) return fail(kCmd, clip.error(), kExitBadInput);
  std::optional<codec::Clip> other;
  std::vector<std::string> warnings;
  if (q.compare) {
    auto c = load_clip(*q.compare);
    if (!c) return fail(kCmd, c.error(), kExitBadInput);
    other = std::move(c).value();
    // Frames are paired by index at the input's rate: say when that pairs
    // different times, or when the shorter clip ends the video.
    if (!(other->rate == clip->rate))
      warnings.push_back(
          *q.compare + ": its frame rate (" + std::to_string(other->rate.num) + "/" +
          std::to_string(other->rate.den) + ") is not the input's (" + std::to_string(clip->rate.num) + "/" +
          std::to_string(clip->rate.den) +
          "): frames are paired by index, so the two drift apart (resample it: signts import --fps)");
    if (other->frames.size() != clip->frames.size())
      warnings.push_back("the clips have " + std::to_string(clip->frames.size()) + " and " +
                         std::to_string(other->frames.size()) + " frames: the video ends with the shorter");
    if (q.verbosity >= 0)
      for (const auto& w : warnings) warn(kCmd, w);
  }
  if (clip->frames.empty()) return fail(kCmd, q.input + ": the clip has no frames", kExitBadInput);
  auto sink = render::open_frame_sink(q.output, {clip->rate, q.crf, q.range.first, q.format});
  if (!sink) {
    const bool usage = sink.error().code == core::ErrorCode::InvalidArgument;
    return fail(kCmd, sink.error().in_file(q.output), usage ? kExitUsage : kExitOutput);
  }
  const std::size_t end = std::min(q.range.end, clip->frames.size());
  Progress progress(kCmd, end > q.range.first ? end - q.range.first : 0, q.verbosity >= 0);
  auto summary = render::render_clip_to(*clip, other ? &*other : nullptr, q.range, q.options, **sink,
                                        [&](std::uint64_t done, std::uint64_t) { progress.update(done); });
  progress.done();
  if (!summary) {
    const bool usage = summary.error().code == core::ErrorCode::InvalidArgument;
    return fail(kCmd, summary.error(), usage ? kExitUsage : kExitOutput);
  }
  report(q, *clip, *summary, warnings);
  return kExitOk;
}

}  // namespace

int cmd_render(int argc, char** argv) {
  ArgParser args(kCmd, "[options] INPUT.baf|STREAM.sgn|IN.ts -o OUTPUT",
                 "Render the signing avatar of a motion clip (headless).");
  define_options(args);
  if (!args.parse(argc, argv)) return args.help_requested() ? kExitOk : usage_error(args);
  Request q;
  if (auto f = parse_request(args, q)) return f->code;
  if (args.has("print-scene")) {
    const std::string text = render::format_scene(q.options.scene);
    std::fwrite(text.data(), 1, text.size(), stdout);
    return kExitOk;
  }
  return run(q);
}

}  // namespace signts::tools
