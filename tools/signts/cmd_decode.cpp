// SPDX-License-Identifier: MIT
// signts decode: motion stream (.sgn) -> BAF clip.
#include <string>
#include <vector>

#include "cli.hpp"
#include "commands.hpp"
#include "json_out.hpp"
#include "signts/codec/baf.hpp"
#include "signts/codec/codec.hpp"
#include "signts/core/file.hpp"
#include "signts/import/importer.hpp"
#include "signts/ts/packet_reader.hpp"

namespace signts::tools {

int cmd_decode(int argc, char** argv) {
  ArgParser args("decode", "[options] STREAM.sgn -o OUT.baf", "Decompress a signts stream into a BAF clip.");
  args.option("output", 'o', "FILE", "output BAF file ('-' for stdout)")
      .flag("json", 0, "print a JSON report on stdout")
      .epilog("Example:\n  signts decode clip.sgn -o out.baf");
  if (!args.parse(argc, argv)) return args.help_requested() ? kExitOk : usage_error(args);
  if (args.positionals().size() != 1) return fail("decode", "give exactly one input stream", kExitUsage);
  auto out = args.get("output");
  if (!out) return fail("decode", "no output file: give -o OUT.baf", kExitUsage);
  if (args.has("json") && *out == "-")
    return fail("decode", "--json and -o - would both write standard output", kExitUsage);
  const std::string& in = args.positionals()[0];
  if (auto r = core::check_output_is_not_input(*out, in); !r) return fail("decode", r.error(), kExitUsage);
  auto bytes = core::read_file(in);
  if (!bytes) return fail("decode", bytes.error(), kExitBadInput);
  auto decoded = codec::decode_stream(*bytes);
  if (!decoded) {
    // A motion file given for a stream: say what it is rather than "unknown unit_type".
    const auto format = import::detect_format_of(*bytes, in);
    if (format == import::MotionFormat::Baf)
      return fail("decode", in + ": this is a BAF motion clip, not a signts stream (.sgn): encode it first",
                  kExitBadInput);
    // A signts stream cut short is not a TS, though its header's 'G' 188 bytes
    // before the cut can pass for one packet behind a 4-byte prefix.
    if (format == import::MotionFormat::Unknown && !codec::looks_like_stream(*bytes) &&
        ts::detect_packet_format(*bytes))
      return fail("decode",
                  in + ": this is an MPEG-2 transport stream, not a signts stream (.sgn): signts demux " +
                      in + " --es OUT.sgn takes its motion out (or -o OUT.baf decodes it)",
                  kExitBadInput);
    if (format != import::MotionFormat::Unknown)
      return fail("decode",
                  in + ": this is a " + std::string(import::format_name(format)) +
                      " motion file, not a signts stream (.sgn): encode it first (signts encode)",
                  kExitBadInput);
    return fail("decode", decoded.error().in_file(in), kExitBadInput);
  }
  const codec::Clip clip = codec::clip_from_stream(*decoded);
  if (auto r = codec::write_baf(*out, clip); !r) return fail("decode", r.error(), kExitOutput);
  std::vector<std::string> warnings;
  if (decoded->skipped_before_header > 0)
    warnings.push_back(std::to_string(decoded->skipped_before_header) +
                       " access units before the first stream header were skipped");
  if (decoded->held_units > 0)
    warnings.push_back(
        std::to_string(decoded->held_units) + " access unit" + (decoded->held_units == 1 ? "" : "s") +
        " in " + std::to_string(decoded->gaps) + " gap" + (decoded->gaps == 1 ? "" : "s") +
        " (the first at access unit " + std::to_string(decoded->first_held) +
        ") depend on a unit missing from the stream: their frames hold the last pose until the "
        "next key frame (docs/format/v4.md §7)");
  if (args.verbosity() >= 0)
    for (const std::string& w : warnings) warn("decode", in + ": " + w);
  if (args.has("json")) {
    Json j = json_report("decode");
    j["input"] = in;
    j["output"] = *out;
    j["codec"] = codec::codec_name(decoded->header.codec);
    j["frames"] = clip.frames.size();
    j["access_units"] = decoded->access_units;
    j["stream_headers"] = decoded->headers;
    j["skipped_before_header"] = decoded->skipped_before_header;
    j["held_units"] = decoded->held_units;
    j["warnings"] = warnings;
    j["output"] = *out;
    print_json(j);
  }
  return kExitOk;
}

}  // namespace signts::tools
