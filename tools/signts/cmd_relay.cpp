// SPDX-License-Identifier: MIT
// signts relay: copy a transport stream between a file, a pipe and UDP,
// optionally paced by its PCR (a playout; docs/tools/relay.md).
#include <cstdio>

#include "cli.hpp"
#include "commands.hpp"
#include "json_out.hpp"
#include "ts_io_options.hpp"

namespace signts::tools {

int cmd_relay(int argc, char** argv) {
  ArgParser args("relay", "IN -o OUT",
                 "Copy a TS between files, pipes (-) and udp://, paced by its PCR with --realtime.");
  add_ts_input_options(args);
  add_ts_output_options(args);
  args.option("output", 'o', "OUT", "output: a file, - (standard output) or udp://ADDRESS:PORT")
      .flag("json", 0, "print a JSON report on stdout")
      .epilog(
          "IN and OUT: a file, - or udp://[@][ADDRESS]:PORT[?localaddr=A&source=S&ttl=N&pkt_size=B]\n"
          "Examples:\n"
          "  signts relay in.ts --realtime -o udp://239.1.1.1:1234 --ttl 4   (playout)\n"
          "  signts relay udp://@239.1.1.1:1234 -o capture.ts --duration 60");
  if (!args.parse(argc, argv)) return args.help_requested() ? kExitOk : usage_error(args);
  if (args.positionals().size() != 1) return fail("relay", "give exactly one input", kExitUsage);
  const auto out_spec = args.get("output");
  if (!out_spec) return fail("relay", "give -o OUT", kExitUsage);
  if (*out_spec == "-" && args.has("json"))
    return fail("relay", "--json and -o - would both write standard output", kExitUsage);
  const std::string in_spec = args.positionals()[0];
  // A file relayed onto itself (with --duration, or a crash) would lose it.
  if (!ts::is_udp_url(in_spec) && !ts::is_udp_url(*out_spec))
    if (auto r = core::check_output_is_not_input(*out_spec, in_spec); !r)
      return fail("relay", r.error(), kExitUsage);
  const std::string full_speed = full_speed_udp_warning(in_spec, *out_spec, args);
  if (!full_speed.empty() && args.verbosity() >= 0)
    warn("relay", full_speed);  // at once: the run may be long
  auto in = open_ts_input(in_spec, args);
  if (!in) return fail("relay", in.error().in_file(in_spec), ts_io_exit_code(in.error(), kExitBadInput));
  auto reader = ts::PacketReader::open(*in->source);
  if (!reader) return fail("relay", in->explain(reader.error()), kExitBadInput);
  auto out = open_ts_output(*out_spec, args, reader->format());
  if (!out) return fail("relay", out.error(), ts_io_exit_code(out.error(), kExitOutput));
  ts::TsOutput& sink = out->sink();
  std::uint64_t packets = 0;
  for (;;) {
    auto p = reader->next();
    if (!p) return fail("relay", p.error().in_file(in_spec), kExitBadInput);
    if (*p == nullptr) break;
    if (auto w = sink.write((*p)->record); !w) return fail("relay", w.error(), kExitOutput);
    ++packets;
  }
  if (auto r = sink.finish(); !r) return fail("relay", r.error(), kExitOutput);
  in->report("relay", args.verbosity());
  out->report("relay", args.verbosity());
  // Damage the reader stepped over (junk, cut packets): said as mux says it.
  std::vector<std::string> warnings;
  for (const std::string& w : reader_notes(reader->stats(), "not in the output"))
    warnings.push_back(in_spec + ": " + w);
  if (args.verbosity() >= 0)
    for (const std::string& w : warnings) warn("relay", w);
  if (!full_speed.empty()) warnings.insert(warnings.begin(), full_speed);  // said at the start
  for (std::string& w : in->warnings()) warnings.push_back(std::move(w));
  for (std::string& w : out->warnings()) warnings.push_back(std::move(w));
  if (args.has("json")) {
    Json j = json_report("relay");
    j["input"] = in_spec;
    j["output"] = *out_spec;
    j["packet_size"] = reader->format().record_size;
    j["packets"] = packets;
    j["errors"] = Json{{"sync_losses", reader->stats().sync_losses},
                       {"bytes_skipped", reader->stats().bytes_skipped},
                       {"trailing_bytes", reader->stats().trailing_bytes}};
    add_io_json(j, *in, *out);
    j["warnings"] = warnings;
    print_json(j);
  }
  return kExitOk;
}

}  // namespace signts::tools
