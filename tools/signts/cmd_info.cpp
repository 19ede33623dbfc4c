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
  args.flag("json", 0,
            "print one JSON object per file, naming it (\"input\"); for several files an array in their "
            "order, a file that failed as {\"input\", \"error\"}")
      .epilog(
          "Knows BAF clips (.baf), signts streams (.sgn) and the other formats signts reads.\n"
          "Example:\n  signts info clip.sgn");
  if (!args.parse(argc, argv)) return args.help_requested() ? kExitOk : usage_error(args);
  if (args.positionals().empty()) return fail("info", "give at least one file", kExitUsage);
  // --json: an object per file, each naming its input, with schema_version and
  // command first; for several files an array in their order, a file that
  // failed as {"input", "error"}.
  Json all = Json::array();
  int status = kExitOk;
  const auto failed = [&](const std::string& path, const core::Error& e) {
    status = fail("info", e, kExitBadInput);
    Json j = json_report("info");
    j["input"] = path;
    j["error"] = e.message();
    all.push_back(j);
  };
  for (const auto& path : args.positionals()) {
    // A directory of OpenPose frames is a motion file, as import takes it (import.md §1).
    std::error_code ec;
    auto bytes = std::filesystem::is_directory(path, ec)
                     ? core::Result<std::vector<std::uint8_t>>(std::vector<std::uint8_t>{})
                     : core::read_file(path);
    if (!bytes) {
      failed(path, bytes.error());
      continue;
    }
    auto d = describe_file(path, *bytes);
    if (!d) {
      failed(path, d.error().in_file(path));
      continue;
    }
    if (args.has("json")) {
      Json j = json_report("info");
      j["input"] = path;
      j.update(d->json);
      all.push_back(j);
    } else {
      std::printf("%s: %s\n", path.c_str(), d->summary.c_str());
      for (const auto& line : d->details) std::printf("  %s\n", line.c_str());
    }
  }
  if (args.has("json")) {
    if (args.positionals().size() > 1)
      print_json(all);
    else if (!all.empty() && !all[0].contains("error"))
      print_json(all[0]);
  }
  return status;
}

}  // namespace signts::tools
