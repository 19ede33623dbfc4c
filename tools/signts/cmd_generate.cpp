// SPDX-License-Identifier: MIT
// signts generate: a deterministic signing-like clip (BAF) for tests and demos.
#include <cmath>

#include "cli.hpp"
#include "codec_options.hpp"
#include "commands.hpp"
#include "json_out.hpp"
#include "signts/codec/baf.hpp"
#include "signts/codec/generator.hpp"

namespace signts::tools {

int cmd_generate(int argc, char** argv) {
  ArgParser args("generate", "[options] -o OUT.baf", "Make a deterministic signing-like motion clip.");
  args.option("seconds", 's', "N", "length of the clip in seconds (default 10)")
      .option("fps", 0, "RATE", "frame rate, e.g. 25 or 30000/1001 (default 25)")
      .option("seed", 0, "N", "random seed; the same seed gives the same clip (default 1)")
      .option("output", 'o', "FILE", "output BAF file ('-' for stdout)")
      .flag("json", 0, "print a JSON report on stdout")
      .epilog("Example:\n  signts generate --seconds 10 -o clip.baf");
  if (!args.parse(argc, argv)) return args.help_requested() ? kExitOk : usage_error(args);
  if (!args.positionals().empty())
    return fail("generate", "unexpected argument '" + args.positionals()[0] + "'", kExitUsage);
  auto out = args.get("output");
  if (!out) return fail("generate", "no output file: give -o OUT.baf", kExitUsage);
  if (args.has("json") && *out == "-")
    return fail("generate", "--json and -o - would both write standard output", kExitUsage);

  codec::GeneratorOptions opt;
  auto seconds = parse_double(args.get_or("seconds", "10"));
  if (!seconds || *seconds <= 0 || *seconds > 24 * 3600)
    return fail("generate", "--seconds must be a number in (0, 86400]", kExitUsage);
  opt.seconds = *seconds;
  const auto rate = parse_frame_rate(args.get_or("fps", "25"));
  if (!rate)
    return fail("generate", "--fps must be a rate of 0.01 to 1000 frames/s like 25, 12.5 or 30000/1001",
                kExitUsage);
  opt.rate = *rate;
  auto seed = parse_int(args.get_or("seed", "1"));
  if (!seed || *seed < 0 || *seed > 0xFFFFFFFFLL)
    return fail("generate", "--seed must be in 0..4294967295", kExitUsage);
  opt.seed = static_cast<std::uint32_t>(*seed);

  const codec::Clip clip = codec::generate_motion(opt);
  if (auto r = codec::write_baf(*out, clip); !r) return fail("generate", r.error(), kExitOutput);
  if (args.has("json")) {
    Json j = json_report("generate");
    j["output"] = *out;
    j["frames"] = clip.frames.size();
    j["fps"] = round_to(clip.rate.fps(), 6);
    j["frame_rate"] = std::to_string(clip.rate.num) + "/" + std::to_string(clip.rate.den);
    j["seed"] = opt.seed;
    print_json(j);
  }
  return kExitOk;
}

}  // namespace signts::tools
