// SPDX-License-Identifier: MIT
// signts eval: encode and decode a clip, report bitrate and error (docs/tools/eval.md).
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>

#include "cli.hpp"
#include "codec_options.hpp"
#include "commands.hpp"
#include "json_out.hpp"
#include "progress.hpp"
#include "signts/codec/baf.hpp"
#include "signts/codec/evaluate.hpp"
#include "signts/codec/v4_params.hpp"
#include "signts/core/file.hpp"
#include "v4_report.hpp"

namespace signts::tools {
namespace {

using Clock = std::chrono::steady_clock;

struct Run {
  codec::EncodedStream stream;
  codec::Clip decoded;
  double encode_us = 0, decode_us = 0;  // per frame
  int delay_frames = 0;
  std::size_t header_bytes = 0;
  codec::BitAccount bits;  // where the units' bits go (a codec that can tell: v4)
  bool has_bits = false;
};

// Codec speed (docs/tools/eval.md): the encoder and the decoder alone, in a
// steady state. The encoder's passes run first, then the decoder's (so that
// each finds its own state in the caches, as in a sender or a receiver that
// runs on). Each pass codes the whole clip with a fresh encoder or decoder made
// outside the timing, into storage the passes reuse; the fastest pass counts.
// Passes go on until at least kMinPasses have run and kMinSeconds have gone by
// (or kMaxSeconds): a clip of a few frames is timed over many passes. The
// measured run's times would also count the clip's output storage (a fresh
// page for every decoded frame on first touch), which is the caller's.
constexpr int kMinPasses = 3;
constexpr int kMaxPasses = 2000;
constexpr double kMinSeconds = 0.025, kMaxSeconds = 0.25;

// The fastest of repeated passes of `pass` (returns its seconds), in seconds.
template <class Pass>
core::Result<double> fastest_pass(Pass&& pass, Progress& bar) {
  double best = 1e300, total = 0;
  for (int k = 0; k < kMaxPasses; ++k) {
    SIGNTS_ASSIGN_OR_RETURN(const double t, pass());
    best = std::min(best, t);
    total += t;
    bar.update(static_cast<std::uint64_t>(k) + 1);
    if ((k + 1 >= kMinPasses && total >= kMinSeconds) || total >= kMaxSeconds) break;
  }
  return best;
}

core::Result<void> time_codec(const codec::Clip& clip, const codec::EncoderConfig& config, Run& run,
                              Progress& bar) {
  const double n = static_cast<double>(std::max<std::size_t>(1, clip.frames.size()));
  std::vector<codec::AccessUnit> units;
  units.reserve(run.stream.units.size() + 8);
  auto encode_pass = [&]() -> core::Result<double> {
    SIGNTS_ASSIGN_OR_RETURN(auto enc, codec::create_encoder(clip, config));
    units.clear();
    const auto t0 = Clock::now();
    for (const codec::Frame& f : clip.frames) enc->encode(f, units);
    enc->flush(units);
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  std::vector<codec::Frame> frames;
  frames.reserve(16);
  auto decode_pass = [&]() -> core::Result<double> {
    SIGNTS_ASSIGN_OR_RETURN(auto dec, codec::create_decoder(run.stream.header));
    const auto t0 = Clock::now();
    for (const auto& au : run.stream.units) {
      frames.clear();
      SIGNTS_RETURN_IF_ERROR(dec->decode(au, frames));
    }
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  SIGNTS_ASSIGN_OR_RETURN(const double enc, fastest_pass(encode_pass, bar));
  SIGNTS_ASSIGN_OR_RETURN(const double dec, fastest_pass(decode_pass, bar));
  run.encode_us = enc * 1e6 / n;
  run.decode_us = dec * 1e6 / n;
  return {};
}

core::Result<Run> run_codec(const codec::Clip& clip, const codec::EncoderConfig& requested, bool progress) {
  SIGNTS_ASSIGN_OR_RETURN(const codec::EncoderConfig config, codec::resolve_rate_target(clip, requested));
  Run run;
  SIGNTS_ASSIGN_OR_RETURN(auto enc, codec::create_encoder(clip, config));
  run.stream.header = enc->header();
  run.delay_frames = enc->delay_frames();
  run.header_bytes = codec::write_stream_header(run.stream.header).size() + codec::kUnitHeaderSize;
  Progress bar("encoding", clip.frames.size(), progress);
  std::size_t first = 0;
  for (std::size_t i = 0; i < clip.frames.size(); ++i) {
    const std::size_t before = run.stream.units.size();
    enc->encode(clip.frames[i], run.stream.units);
    for (std::size_t k = before; k < run.stream.units.size(); ++k, first += run.stream.header.frames_per_au)
      run.stream.first_frame.push_back(first);
    if ((i & 255) == 0) bar.update(i);
  }
  const std::size_t before = run.stream.units.size();
  enc->flush(run.stream.units);
  for (std::size_t k = before; k < run.stream.units.size(); ++k, first += run.stream.header.frames_per_au)
    run.stream.first_frame.push_back(first);
  bar.done();
  SIGNTS_ASSIGN_OR_RETURN(auto dec, codec::create_decoder(run.stream.header));
  run.has_bits = dec->account_bits(&run.bits);
  run.decoded.skeleton = clip.skeleton;  // the clip less its frames
  run.decoded.rate = clip.rate;
  run.decoded.meta = clip.meta;
  run.decoded.frames.reserve(clip.frames.size());
  for (const auto& au : run.stream.units) SIGNTS_RETURN_IF_ERROR(dec->decode(au, run.decoded.frames));
  dec->account_bits(nullptr);
  Progress timing("timing passes", 0, progress);
  SIGNTS_RETURN_IF_ERROR(time_codec(clip, config, run, timing));
  timing.done();
  return run;
}

Json stats_json(const codec::GroupErrors& g) {
  Json j;
  auto put = [&](const char* name, const codec::ErrorStats& s, bool rms) {
    j[std::string(name) + "_max"] = round_to(s.max, 4);
    j[std::string(name) + "_p99"] = round_to(s.p99, 4);
    if (rms) j[std::string(name) + "_rms"] = round_to(s.rms, 4);
  };
  put("orient_deg", g.orient_deg, true);
  put("end_mm", g.end_mm, true);
  put("tip_mm", g.tip_mm, true);
  put("shell_mm", g.shell_mm, true);
  put("face_mm", g.face_mm, true);
  return j;
}

Json report_json(const std::string& in, const codec::Clip& clip, const Run& run, const codec::ErrorReport& e,
                 const codec::RateStats& r,
                 const std::array<codec::MotionActivity, codec::kGroupCount>& activity) {
  Json j = json_report("eval");
  j["input"] = in;
  j["codec"] = codec::codec_name(run.stream.header.codec);
  j["frames"] = clip.frames.size();
  j["frames_compared"] = e.frames_compared;
  j["fps"] = round_to(clip.rate.fps(), 3);
  j["access_units"] = run.stream.units.size();
  j["delay_frames"] = run.delay_frames;
  j["es_bytes"] = r.bytes;
  j["es_kbps_mean"] = round_to(r.kbps_mean, 3);
  j["es_kbps_peak"] = round_to(r.kbps_peak, 3);
  j["header_bytes"] = run.header_bytes;
  j["header_kbps_at_1s_repeat"] = round_to(static_cast<double>(run.header_bytes) * 8 / 1000, 3);
  // The stream as serialised: access units and the header repeated at the
  // codec's interval (before every v4 key frame, else once a second), no unit framing.
  const std::size_t interval = codec::header_interval_frames(run.stream.header);
  const std::size_t total = codec::stream_payload_bytes(run.stream, interval);
  j["header_interval_frames"] = interval;
  j["es_total_bytes"] = total;
  j["es_kbps_total_mean"] =
      round_to(clip.frames.empty() ? 0.0 : static_cast<double>(total) * 8 / clip.duration_s() / 1000, 3);
  // Where es_kbps_total_mean goes: each group's bones, the rest of the units,
  // and the headers (docs/tools/eval.md).
  j["es_kbps_split"] = run.has_bits && !clip.frames.empty()
                           ? bit_split_json(run.bits, clip.duration_s(),
                                            static_cast<double>(total - std::min(total, r.bytes)) * 8)
                           : Json(nullptr);
  if (auto p = codec::v4_parameters(run.stream.header)) j["v4"] = v4_parameters_json(*p);
  const Json overall = stats_json(e.overall);
  j.update(overall);
  j["encode_us_per_frame"] = round_to(run.encode_us, 3);
  j["decode_us_per_frame"] = round_to(run.decode_us, 3);
  Json groups;
  for (std::size_t g = 0; g < codec::kGroupCount; ++g) {
    Json gj = stats_json(e.groups[g]);
    gj["input_step_mm_rms"] = round_to(activity[g].step_mm_rms, 3);
    gj["input_accel_mm_rms"] = round_to(activity[g].accel_mm_rms, 3);
    groups[std::string(codec::group_name(static_cast<codec::Group>(g)))] = gj;
  }
  j["groups"] = groups;
  return j;
}

void print_text(const std::string& in, const Json& j) {
  std::printf("%s: codec %s, %zu frames at %.3f fps, delay %d frames\n", in.c_str(),
              j["codec"].get<std::string>().c_str(), j["frames"].get<std::size_t>(), j["fps"].get<double>(),
              j["delay_frames"].get<int>());
  std::printf("  elementary stream: %.3f kbit/s mean, %.3f kbit/s peak (1 s), header %zu bytes\n",
              j["es_kbps_mean"].get<double>(), j["es_kbps_peak"].get<double>(),
              j["header_bytes"].get<std::size_t>());
  std::printf("  with the header every %zu frames: %.3f kbit/s mean\n",
              j["header_interval_frames"].get<std::size_t>(), j["es_kbps_total_mean"].get<double>());
  if (j.contains("v4"))
    std::printf("  v4: tolerance %.3f mm (%s), key frame every %d frames\n",
                j["v4"]["max_error_mm"].get<double>(),
                j["v4"]["mode"].get<std::string>() == "rate"
                    ? ("searched for " + std::to_string(j["v4"]["target_kbps"].get<double>()).substr(0, 5) +
                       " kbit/s")
                          .c_str()
                    : "as asked",
                j["v4"]["key_interval"].get<int>());
  if (const Json& split = j["es_kbps_split"]; split.is_object())
    std::printf("  %s\n", bit_split_line(split).c_str());
  std::printf("  input motion, RMS step / second difference per frame, mm:");
  for (auto& [name, g] : j["groups"].items())
    std::printf(" %s %.2f / %.2f", name.c_str(), g["input_step_mm_rms"].get<double>(),
                g["input_accel_mm_rms"].get<double>());
  std::printf("\n");
  std::printf("  time: encode %.2f us/frame, decode %.2f us/frame\n", j["encode_us_per_frame"].get<double>(),
              j["decode_us_per_frame"].get<double>());
  std::printf("  %-11s %9s %9s %9s %9s %9s %9s %9s %9s\n", "group", "orient°max", "orient°rms", "end mm max",
              "tip mm max", "tip p99", "shell max", "shell p99", "face max");
  auto row = [](const char* name, const Json& g) {
    std::printf("  %-11s %9.4f %9.4f %9.3f %9.3f %9.3f %9.3f %9.3f %9.3f\n", name,
                g["orient_deg_max"].get<double>(), g["orient_deg_rms"].get<double>(),
                g["end_mm_max"].get<double>(), g["tip_mm_max"].get<double>(), g["tip_mm_p99"].get<double>(),
                g["shell_mm_max"].get<double>(), g["shell_mm_p99"].get<double>(),
                g["face_mm_max"].get<double>());
  };
  for (auto& [name, g] : j["groups"].items()) row(name.c_str(), g);
  row("all", j);
}

}  // namespace

int cmd_eval(int argc, char** argv) {
  ArgParser args("eval", "[options] CLIP.baf", "Encode and decode a clip; report bitrate, error and speed.");
  add_codec_options(args);
  args.flag("json", 0, "print one JSON object on stdout")
      .option("decoded", 'o', "FILE", "also write the decoded clip (BAF)")
      .epilog(
          "Errors are measured in object space against the input; frames or groups flagged\n"
          "invalid are left out. Bitrate counts access-unit bytes (no container framing).\n"
          "Example:\n  signts eval --codec v1 clip.baf --json");
  if (!args.parse(argc, argv)) return args.help_requested() ? kExitOk : usage_error(args);
  if (args.positionals().size() != 1) return fail("eval", "give exactly one input clip", kExitUsage);
  auto config = codec_config_from(args);
  if (!config)
    return config.error().file.empty() ? fail("eval", config.error().detail, kExitUsage)
                                       : fail("eval", config.error(), kExitBadInput);
  const std::string& in = args.positionals()[0];
  if (auto d = args.get("decoded")) {
    if (auto r = core::check_output_is_not_input(*d, in); !r) return fail("eval", r.error(), kExitUsage);
    if (*d == "-") return fail("eval", "-o - and the report would both write standard output", kExitUsage);
  }
  auto clip = load_clip(in, "eval", args.verbosity() < 0);
  if (!clip) return fail("eval", clip.error(), kExitBadInput);
  auto run = run_codec(*clip, *config, args.verbosity() >= 0);
  if (!run) return fail("eval", run.error().in_file(in), kExitBadInput);
  const auto errors = codec::compare_clips(*clip, run->decoded);
  std::vector<std::size_t> sizes;
  for (const auto& u : run->stream.units) sizes.push_back(u.size());
  const auto rate = codec::es_rate(sizes, run->stream.first_frame, clip->rate, clip->frames.size());
  if (auto d = args.get("decoded")) {
    if (auto r = codec::write_baf(*d, run->decoded); !r) return fail("eval", r.error(), kExitOutput);
  }
  Json j = report_json(in, *clip, *run, errors, rate, codec::measure_activity(*clip));
  Json warnings = Json::array();
  std::vector<std::string> said = {
      header_size_warning(run->stream.header),
      rate_target_missed(*config, run->stream.header, j["es_kbps_total_mean"].get<double>())};
  for (std::string& w : clip_warnings(*clip, run->stream.header)) said.push_back(std::move(w));
  for (const std::string& w : said)
    if (!w.empty()) {
      if (args.verbosity() >= 0) warn("eval", in + ": " + w);
      warnings.push_back(w);
    }
  j["warnings"] = warnings;
  if (args.has("json"))
    print_json(j);
  else
    print_text(in, j);
  return kExitOk;
}

}  // namespace signts::tools
