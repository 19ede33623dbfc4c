// SPDX-License-Identifier: MIT
// signts export: a clip of our 78-bone skeleton as BVH (docs/format/import.md
// §4) or as a .pose file in the MediaPipe Holistic layout (§4.1).
#include "cli.hpp"
#include "codec_options.hpp"
#include "commands.hpp"
#include "json_out.hpp"
#include "signts/core/file.hpp"
#include "signts/import/bvh.hpp"
#include "signts/import/pose_export.hpp"

namespace signts::tools {

int cmd_export(int argc, char** argv) {
  ArgParser args("export", "[options] CLIP -o OUT.bvh|OUT.pose",
                 "Write a motion clip as BVH of the 78-bone skeleton (offsets in mm, ZXY rotations) or as a "
                 ".pose file (pose-format v0.2, MediaPipe Holistic keypoints).");
  args.option("output", 'o', "FILE", "output file ('-' for stdout)")
      .option("format", 'f', "NAME", "bvh or pose (default: from the output's name, .pose; else bvh)")
      .flag("json", 0, "print a JSON report on stdout")
      .epilog(
          "CLIP is any motion file: BAF, .sgn, BVH, .pose or keypoint JSON.\n"
          "Zero rotations in the BVH are the avatar's rest pose; 'signts import' reads either file back.\n"
          "Examples:\n  signts export clip.baf -o clip.bvh\n  signts export clip.baf -o clip.pose");
  if (!args.parse(argc, argv)) return args.help_requested() ? kExitOk : usage_error(args);
  if (args.positionals().size() != 1) return fail("export", "give exactly one input CLIP", kExitUsage);
  auto out = args.get("output");
  if (!out) return fail("export", "no output file: give -o OUT.bvh or -o OUT.pose", kExitUsage);
  if (args.has("json") && *out == "-")
    return fail("export", "--json and -o - would both write standard output", kExitUsage);
  std::string format = args.get("format").value_or(names_pose_file(*out) ? "pose" : "bvh");
  if (format != "bvh" && format != "pose")
    return fail("export", "--format is bvh or pose, not '" + format + "'", kExitUsage);
  const std::string& in = args.positionals()[0];
  if (auto r = core::check_output_is_not_input(*out, in); !r) return fail("export", r.error(), kExitUsage);
  auto clip = load_clip(in, "export", args.verbosity() < 0);
  if (!clip) return fail("export", clip.error(), kExitBadInput);
  if (clip->skeleton.size() != codec::kBoneCount)
    return fail("export", in + ": clip does not use the 78-bone skeleton", kExitBadInput);
  const auto r = format == "pose" ? import::export_pose(*clip, *out) : import::export_bvh(*clip, *out);
  if (!r) return fail("export", r.error(), exit_code_for(r.error()));
  if (args.has("json")) {
    Json j = json_report("export");
    j["input"] = in;
    j["output"] = *out;
    j["format"] = format;
    j["frames"] = clip->frames.size();
    j["fps"] = round_to(clip->rate.fps(), 6);
    print_json(j);
  }
  return kExitOk;
}

}  // namespace signts::tools
