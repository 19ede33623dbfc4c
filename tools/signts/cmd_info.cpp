// SPDX-License-Identifier: MIT
// signts info: what a file is and what it holds, for every file type we read.
#include <cstdio>
#include <filesystem>
#include <string>

#include "cli.hpp"
#include "commands.hpp"
#include "info_describe.hpp"
#include "json_out.hpp"
#include "signts/core/file.hpp"

namespace signts::tools {

int cmd_info(int argc, char** argv) {
  ArgParser args("info", "[options] FILE...", "Say what each file is and what it holds.");
  args.flag("json", 0, "print one JSON object per file (a JSON array for several files)")
      .epilog(
          "Knows BAF clips (.baf), signts streams (.sgn) and the other formats signts reads.\n"
          "Example:\n  signts info clip.sgn");
  if (!args.parse(argc, argv)) return args.help_requested() ? kExitOk : usage_error(args);
  if (args.positionals().empty()) return fail("info", "give at least one file", kExitUsage);
  Json all = Json::array();
  int status = kExitOk;
  for (const auto& path : args.positionals()) {
    // A directory of OpenPose frames is a motion file, as import takes it (import.md §1).
    std::error_code ec;
    auto bytes = std::filesystem::is_directory(path, ec)
                     ? core::Result<std::vector<std::uint8_t>>(std::vector<std::uint8_t>{})
                     : core::read_file(path);
    if (!bytes) {
      status = fail("info", bytes.error(), kExitBadInput);
      continue;
    }
    auto d = describe_file(path, *bytes);
    if (!d) {
      status = fail("info", d.error().in_file(path), kExitBadInput);
      continue;
    }
    if (args.has("json")) {
      all.push_back(d->json);
    } else {
      std::printf("%s: %s\n", path.c_str(), d->summary.c_str());
      for (const auto& line : d->details) std::printf("  %s\n", line.c_str());
    }
  }
  if (args.has("json")) print_json(all.size() == 1 ? all[0] : all);
  return status;
}

}  // namespace signts::tools
