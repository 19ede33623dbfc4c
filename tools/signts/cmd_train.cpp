// SPDX-License-Identifier: MIT
// signts train: v2/v3 statistics from training clips, written as a tables
// file (docs/format/v2.md §5) for `signts encode --tables FILE`.
#include <cstdio>
#include <string>

#include "cli.hpp"
#include "commands.hpp"
#include "json_out.hpp"
#include "signts/codec/baf.hpp"
#include "signts/codec/v2_tables.hpp"
#include "signts/core/file.hpp"

namespace signts::tools {
namespace {

Json report_json(const codec::V2Statistics& s, const codec::V2ComponentTable& t, float threshold,
                 std::size_t clips) {
  Json j = json_report("train");
  j["clips"] = clips;
  j["frames"] = s.frames;
  j["defaults"] = codec::default_source_name(s.defaults);
  j["threshold"] = round_to(threshold, 6);
  Json groups = Json::object();
  for (std::size_t g = 0; g < codec::kGroupCount; ++g) {
    const auto group = static_cast<codec::Group>(g);
    groups[std::string(codec::group_name(group))] = {{"transmitted", t.transmitted_count(group)},
                                                     {"components", 4 * codec::group_range(group).count}};
  }
  j["groups"] = groups;
  return j;
}

void print_report(const codec::V2Statistics& s, const codec::V2ComponentTable& t, float threshold,
                  std::size_t clips) {
  std::printf("trained on %zu clip(s), %u frames; defaults from the %s\n", clips, s.frames,
              s.defaults == codec::DefaultSource::Mean ? "mean" : "rest pose");
  std::printf("at threshold %g, transmitted components:", static_cast<double>(threshold));
  for (std::size_t g = 0; g < codec::kGroupCount; ++g) {
    const auto group = static_cast<codec::Group>(g);
    std::printf("%s %s %zu/%zu", g ? "," : "", std::string(codec::group_name(group)).c_str(),
                t.transmitted_count(group), 4 * codec::group_range(group).count);
  }
  std::printf(" (total %zu/%zu)\n", t.transmitted_count(), 4 * codec::kBoneCount);
}

}  // namespace

int cmd_train(int argc, char** argv) {
  ArgParser args("train", "[options] CLIP.baf... -o TABLES",
                 "Measure v2/v3 component statistics on training clips and write a tables file.");
  args.option("output", 'o', "FILE", "tables file to write")
      .option("defaults", 0, "SOURCE",
              "default values of untransmitted components: mean (default) or rest_pose (the seed document)")
      .option("threshold", 0, "SD",
              "threshold used for the report only; encode applies its own (default 0.02)")
      .flag("json", 0, "print the report as JSON")
      .epilog(
          "The file holds standard deviations, so `signts encode --codec v2 --tables FILE --threshold SD`\n"
          "may use any threshold.\nExample:\n  signts train a.baf b.baf -o signer.tables");
  if (!args.parse(argc, argv)) return args.help_requested() ? kExitOk : usage_error(args);
  if (args.positionals().empty()) return fail("train", "give at least one training clip", kExitUsage);
  const auto out = args.get("output");
  if (!out) return fail("train", "no output file: give -o TABLES", kExitUsage);
  for (const auto& path : args.positionals())
    if (auto r = core::check_output_is_not_input(*out, path); !r) return fail("train", r.error(), kExitUsage);
  auto defaults = codec::parse_default_source(args.get_or("defaults", "mean"));
  if (!defaults) return fail("train", defaults.error(), kExitUsage);
  const auto threshold = parse_double(args.get_or("threshold", "0.02"));
  if (!threshold || *threshold < 0 || *threshold > 1)
    return fail("train", "--threshold must be a number in [0, 1]", kExitUsage);

  std::vector<codec::Clip> clips;
  for (const auto& path : args.positionals()) {
    auto clip = codec::read_baf(path);
    if (!clip) return fail("train", clip.error().in_file(path), kExitBadInput);
    if (clip->skeleton.bones.size() != codec::kBoneCount || clip->skeleton.rest.size() != codec::kBoneCount)
      return fail("train", path + ": the codecs need the 78-bone skeleton", kExitBadInput);
    clips.push_back(std::move(*clip));
  }
  const codec::V2Statistics stats = codec::train_statistics(clips, *defaults);
  if (auto w = codec::write_tables_file(*out, {codec::make_table(stats)}); !w)
    return fail("train", w.error(), kExitOutput);

  const auto sd = static_cast<float>(*threshold);
  const codec::V2ComponentTable table = codec::derive_components(stats, sd);
  if (args.has("json"))
    print_json(report_json(stats, table, sd, clips.size()));
  else if (!args.has("quiet"))
    print_report(stats, table, sd, clips.size());
  return kExitOk;
}

}  // namespace signts::tools
