// SPDX-License-Identifier: MIT
// signts encode: BAF clip -> motion stream (.sgn).
#include <string>
#include <vector>

#include "cli.hpp"
#include "codec_options.hpp"
#include "commands.hpp"
#include "json_out.hpp"
#include "signts/core/file.hpp"
#include "v4_report.hpp"

namespace signts::tools {

int cmd_encode(int argc, char** argv) {
  ArgParser args("encode", "[options] CLIP.baf -o OUT.sgn", "Compress a motion clip into a signts stream.");
  add_codec_options(args);
  args.option("output", 'o', "FILE", "output stream file ('-' for stdout)")
      .option("header-interval", 0, "FRAMES",
              "repeat the stream header every FRAMES frames (default: 1 s of frames; 0 = once)")
      .flag("json", 0, "print a JSON report on stdout")
      .epilog("Example:\n  signts encode --codec v1 clip.baf -o clip.sgn");
  if (!args.parse(argc, argv)) return args.help_requested() ? kExitOk : usage_error(args);
  if (args.positionals().size() != 1) return fail("encode", "give exactly one input clip", kExitUsage);
  auto out = args.get("output");
  if (!out) return fail("encode", "no output file: give -o OUT.sgn", kExitUsage);
  if (args.has("json") && *out == "-")
    return fail("encode", "--json and -o - would both write standard output", kExitUsage);
  if (auto r = core::check_output_is_not_input(*out, args.positionals()[0]); !r)
    return fail("encode", r.error(), kExitUsage);
  auto config = codec_config_from(args);
  if (!config)
    return config.error().file.empty() ? fail("encode", config.error().detail, kExitUsage)
                                       : fail("encode", config.error(), kExitBadInput);

  auto clip = load_clip(args.positionals()[0], "encode", args.verbosity() < 0);
  if (!clip) return fail("encode", clip.error(), kExitBadInput);
  auto stream = codec::encode_clip(*clip, *config);
  if (!stream) return fail("encode", stream.error().in_file(args.positionals()[0]), kExitBadInput);
  const std::string& in = args.positionals()[0];
  std::vector<std::string> warnings;
  auto say = [&](const std::string& w) {
    if (args.verbosity() >= 0) warn("encode", in + ": " + w);
    warnings.push_back(w);
  };
  if (const std::string w = header_size_warning(stream->header); !w.empty()) say(w);
  for (const std::string& w : clip_warnings(*clip, stream->header)) say(w);
  std::size_t interval = header_interval(stream->header);
  if (auto hi = args.get("header-interval")) {
    auto v = parse_int(*hi);
    if (!v || *v < 0) return fail("encode", "--header-interval needs a frame count >= 0", kExitUsage);
    interval = static_cast<std::size_t>(*v);
    // v4 decoders start at a key frame that a header precedes (docs/format/v4.md
    // §7): a header between key frames starts nothing, so the interval goes up
    // to the next whole number of key intervals.
    if (const auto p = codec::v4_parameters(stream->header); p && interval != 0) {
      const std::size_t key = p->key_interval;
      if (interval % key != 0) {
        const std::size_t up = (interval + key - 1) / key * key;
        say("--header-interval " + std::to_string(interval) + " is not a multiple of the v4 key interval (" +
            std::to_string(key) + " frames): the header goes before " +
            (up == key ? std::string("every key frame") : "one key frame in " + std::to_string(up / key)) +
            " instead, every " + std::to_string(up) + " frames");
        interval = up;
      }
      if (interval > key)
        say("a decoder that joins the stream can start at one key frame in " +
            std::to_string(interval / key) + " only, up to " + std::to_string(interval) +
            " frames after it joins (--header-interval " + std::to_string(interval) + ")");
    }
  }
  const double seconds = clip->frames.empty() ? 0.0 : clip->duration_s();
  const double kbps =
      seconds > 0 ? static_cast<double>(codec::stream_payload_bytes(*stream, interval)) * 8 / seconds / 1000
                  : 0.0;
  if (const std::string w = rate_target_missed(*config, stream->header, round_to(kbps, 3)); !w.empty())
    say(w);
  const auto bytes = codec::serialize_stream(*stream, interval);
  if (auto r = core::write_file_atomic(*out, bytes); !r) return fail("encode", r.error(), kExitOutput);
  if (args.has("json")) {
    Json j = json_report("encode");
    j["input"] = in;
    j["output"] = *out;
    j["codec"] = codec::codec_name(stream->header.codec);
    j["frames"] = clip->frames.size();
    j["access_units"] = stream->units.size();
    j["bytes"] = bytes.size();
    j["header_interval_frames"] = interval;
    // The elementary stream as eval counts it: units and repeated headers, no unit framing.
    j["es_kbps_total_mean"] = round_to(kbps, 3);
    if (auto p = codec::v4_parameters(stream->header)) j["v4"] = v4_parameters_json(*p);
    j["warnings"] = warnings;
    print_json(j);
  }
  return kExitOk;
}

}  // namespace signts::tools
