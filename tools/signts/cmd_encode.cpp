// SPDX-License-Identifier: MIT
// signts encode: BAF clip -> motion stream (.sgn).
#include "cli.hpp"
#include "codec_options.hpp"
#include "commands.hpp"
#include "json_out.hpp"
#include "signts/core/file.hpp"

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
  std::size_t interval = header_interval(stream->header);
  if (auto hi = args.get("header-interval")) {
    auto v = parse_int(*hi);
    if (!v || *v < 0) return fail("encode", "--header-interval needs a frame count >= 0", kExitUsage);
    interval = static_cast<std::size_t>(*v);
  }
  const auto bytes = codec::serialize_stream(*stream, interval);
  if (auto r = core::write_file_atomic(*out, bytes); !r) return fail("encode", r.error(), kExitOutput);
  if (args.has("json")) {
    Json j = json_report("encode");
    j["input"] = args.positionals()[0];
    j["output"] = *out;
    j["codec"] = codec::codec_name(stream->header.codec);
    j["frames"] = clip->frames.size();
    j["access_units"] = stream->units.size();
    j["bytes"] = bytes.size();
    j["output"] = *out;
    print_json(j);
  }
  return kExitOk;
}

}  // namespace signts::tools
