// SPDX-License-Identifier: MIT
// signts export: BAF -> BVH of our 78-bone skeleton (docs/format/import.md §BVH export).
#include "cli.hpp"
#include "commands.hpp"
#include "signts/codec/baf.hpp"
#include "signts/import/bvh.hpp"

namespace signts::tools {

int cmd_export(int argc, char** argv) {
  ArgParser args("export", "[options] CLIP.baf -o OUT.bvh",
                 "Write a BAF clip as BVH (offsets in mm, ZXY rotations).");
  args.option("output", 'o', "FILE", "output BVH file ('-' for stdout)")
      .epilog(
          "Zero rotations in the BVH are the avatar's rest pose; 'signts import' reads the file back.\n"
          "Example:\n  signts export clip.baf -o clip.bvh");
  if (!args.parse(argc, argv)) return args.help_requested() ? kExitOk : usage_error(args);
  if (args.positionals().size() != 1) return fail("export", "give exactly one input CLIP.baf", kExitUsage);
  auto out = args.get("output");
  if (!out) return fail("export", "no output file: give -o OUT.bvh", kExitUsage);
  auto clip = codec::read_baf(args.positionals()[0]);
  if (!clip) return fail("export", clip.error(), kExitBadInput);
  if (clip->skeleton.size() != codec::kBoneCount)
    return fail("export", args.positionals()[0] + ": clip does not use the 78-bone skeleton", kExitBadInput);
  if (auto r = import::export_bvh(*clip, *out); !r) return fail("export", r.error(), kExitOutput);
  return kExitOk;
}

}  // namespace signts::tools
