// SPDX-License-Identifier: MIT
// signts: one binary, git-style subcommands. Parse -> dispatch -> exit code.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "cli.hpp"
#include "commands.hpp"
#include "sibling.hpp"
#include "signts/codec/version.hpp"

namespace {

struct Command {
  const char* name;
  int (*run)(int, char**);
  const char* summary;
};

constexpr Command kCommands[] = {
    {"generate", signts::tools::cmd_generate, "make a deterministic signing-like motion clip (BAF)"},
    {"encode", signts::tools::cmd_encode, "compress a BAF clip into a motion stream (.sgn)"},
    {"decode", signts::tools::cmd_decode, "decompress a motion stream (.sgn) into a BAF clip"},
    {"eval", signts::tools::cmd_eval, "encode and decode a clip, report bitrate and error"},
    {"info", signts::tools::cmd_info, "say what a file is and what it holds"},
    // more commands are listed below by their owners (keep one line each)
    {"mux", signts::tools::cmd_mux, "put a motion stream into a transport stream as a new PID"},
    {"demux", signts::tools::cmd_demux, "get the motion stream back out of a transport stream"},
    {"bitrate", signts::tools::cmd_bitrate, "per-PID bitrates, budget checks, motion stream TS cost"},
    {"render", nullptr, "draw the signing avatar (BAF, .sgn or TS) into an H.264 video or PNG frames"},
    {"export", signts::tools::cmd_export,
     "write a clip as BVH of the 78-bone skeleton, or as .pose keypoints"},
    {"import", signts::tools::cmd_import, "import BVH, .pose or OpenPose/MMPose JSON motion as a BAF clip"},
    {"train", signts::tools::cmd_train,
     "measure v2/v3 component statistics on clips and write a tables file"},
    {"send", signts::tools::cmd_send, "send motion clips live over UDP (512-byte datagrams)"},
    {"receive", signts::tools::cmd_receive, "receive a live UDP motion stream into BAF, .sgn or video"},
    {"relay", signts::tools::cmd_relay,
     "copy a TS between files, pipes and UDP; --realtime paces it by its PCR"},
    {"view", nullptr, "play the avatar in a window (clip, .sgn, TS or udp://:PORT)"},
};

void print_help() {
  std::printf(
      "Usage: signts COMMAND [options] [files]\n"
      "Motion data for closed sign-language interpretation on television: codecs,\n"
      "MPEG-2 TS carriage, bitrate checks and rendering.\n\nCommands:\n");
  for (const auto& c : kCommands) std::printf("  %-10s %s\n", c.name, c.summary);
  std::printf(
      "\nRun 'signts COMMAND --help' for the options of one command.\n"
      "Exit codes: 0 ok, 1 check failed, 2 usage, 3 bad input, 4 output error, 70 internal error.\n");
}

}  // namespace

int main(int argc, char** argv) {
  signts::tools::ignore_sigpipe();
  if (argc < 2) {
    print_help();
    return signts::tools::kExitUsage;
  }
  const std::string cmd = argv[1];
  if (cmd == "--help" || cmd == "-h" || cmd == "help") {
    print_help();
    return 0;
  }
  if (cmd == "--version" || cmd == "-V") {
    std::printf("signts %s (stream format %u, BAF format %u)\n", signts::codec::version_string(),
                signts::codec::kStreamFormatVersion, signts::codec::kBafFormatVersion);
    return 0;
  }
  for (const auto& c : kCommands) {
    if (cmd == c.name) {
      if (c.run == nullptr)  // lives in signts-render or signts-view (decision 0007)
        return signts::tools::exec_sibling(cmd == "view" ? "signts-view" : "signts-render",
                                           std::vector<std::string>(argv + 2, argv + argc));
      try {
        return signts::tools::finish_stdout(c.name, c.run(argc - 1, argv + 1));
      } catch (const std::exception& e) {
        std::fprintf(stderr, "signts %s: internal error: %s\n", c.name, e.what());
        return signts::tools::kExitInternal;
      }
    }
  }
  std::fprintf(stderr, "signts: error: unknown command '%s'\nTry 'signts --help'.\n", cmd.c_str());
  return signts::tools::kExitUsage;
}
