// SPDX-License-Identifier: MIT
// signts import: BVH, .pose or OpenPose/MMPose JSON -> BAF of the 78-bone avatar.
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "cli.hpp"
#include "codec_options.hpp"
#include "commands.hpp"
#include "json_out.hpp"
#include "signts/codec/baf.hpp"
#include "signts/core/file.hpp"
#include "signts/import/importer.hpp"

namespace signts::tools {
namespace {

bool parse_options(const ArgParser& args, import::ImportOptions& opt, std::string& error) {
  opt.map_file = args.get_or("map", "");
  opt.fixed_root = args.has("fixed-root");
  if (auto fps = args.get("fps")) {
    const auto r = parse_frame_rate(*fps);
    if (!r) {
      error = "--fps must be a rate of 0.01 to 1000 frames/s like 25, 12.5 or 30000/1001";
      return false;
    }
    opt.fps = r->fps();
  }
  if (auto fps = args.get("source-fps")) {
    const auto r = parse_frame_rate(*fps);
    if (!r) {
      error = "--source-fps must be a rate of 0.01 to 1000 frames/s like 25, 12.5 or 30000/1001";
      return false;
    }
    opt.source_fps = r->fps();
  }
  auto smoothing = import::parse_smoothing(args.get_or("smooth", "none"));
  if (!smoothing) {
    error = "--smooth: " + smoothing.error().detail;
    return false;
  }
  opt.smoothing = *smoothing;
  if (auto r = args.get("rotate")) {
    if (*r == "auto") {
      opt.rotate_cw = -1;
    } else {
      auto v = parse_int(*r);
      if (!v || (*v != 0 && *v != 90 && *v != 180 && *v != 270)) {
        error = "--rotate must be auto, 0, 90, 180 or 270 (degrees clockwise)";
        return false;
      }
      opt.rotate_cw = static_cast<int>(*v);
    }
  }
  if (auto r = args.get("aspect")) {
    // W:H (16:9), WxH (1920x1080) or a ratio (1.778).
    const std::size_t cut = r->find_first_of(":x");
    auto w = parse_double(cut == std::string::npos ? *r : r->substr(0, cut));
    auto h = cut == std::string::npos ? std::optional<double>(1.0) : parse_double(r->substr(cut + 1));
    if (!w || !h || !(*w > 0) || !(*h > 0) || !(*w / *h >= 0.05 && *w / *h <= 20)) {
      error = "--aspect must be W:H (16:9), WxH (1920x1080) or a ratio (1.778) between 0.05 and 20";
      return false;
    }
    opt.aspect = *w / *h;
  }
  return true;
}

// An InvalidArgument from the importer comes from an option (--map, --smooth): usage.
int import_exit_code(const core::Error& e) {
  using core::ErrorCode;
  if (e.code == ErrorCode::InvalidArgument) return kExitUsage;
  return kExitBadInput;
}

std::vector<std::string> map_comment(const std::string& input, const import::RigMap& map) {
  std::vector<std::string> c{"bone map for " + input +
                             " (signts import; edit and pass back with --map FILE)"};
  for (const auto& n : map.notes) c.push_back("not mapped: " + n);
  return c;
}

// -v: the clip, and for BVH the map chosen (in the --map format) and what it lacks.
void report_verbose(const codec::Clip& clip, const import::ImportDetails& details) {
  char fps[32];
  std::snprintf(fps, sizeof fps, "%g", clip.rate.fps());
  note("import",
       std::to_string(clip.frames.size()) + " frames at " + fps + " fps from " + clip.meta_value("source"));
  if (const std::string up = clip.meta_value("up_axis"); !up.empty()) note("import", "source up axis " + up);
  if (const std::string t = clip.meta_value("upright"); !t.empty()) note("import", "picture turned " + t);
  if (!details.has_rig) return;
  std::fprintf(stderr, "signts import: bone map (rig %s):\n%s", details.rig.name.c_str(),
               import::format_rig_map(details.rig).c_str());
}

}  // namespace

int cmd_import(int argc, char** argv) {
  ArgParser args(
      "import", "[options] FILE -o OUT.baf",
      "Import BVH, .pose (v0.0-0.2) or OpenPose/MMPose/AlphaPose JSON motion onto the 78-bone avatar.");
  args.option("output", 'o', "FILE", "output BAF file ('-' for stdout)")
      .option("fps", 0, "RATE",
              "resample to RATE frames per second (slerp per bone); default: keep the source rate")
      .option("map", 0, "FILE",
              "BVH bone mapping file, instead of the built-in or guessed map (docs/format/import.md)")
      .option("smooth", 0, "SPEC", "none (default), one-euro or one-euro:MINCUTOFF,BETA")
      .option("source-fps", 0, "RATE",
              "the rate the source was captured at: for sources that store none (OpenPose/MMPose JSON; "
              "default 25), and over a rate a BVH or .pose states (with a warning)")
      .flag("fixed-root", 0, "BVH: keep the pelvis in place (ignore the root translation)")
      .option("rotate", 0, "DEG",
              "keypoints: turn the picture DEG degrees clockwise first (0, 90, 180, 270), as a player "
              "turns a rotated video; auto (default) turns it when the signer's head points sideways or "
              "down")
      .option("aspect", 0, "W:H",
              "keypoints normalised to the picture (OpenPose --keypoint_scale 3 or 4) in a file without "
              "its size: the picture's aspect (16:9, 1920x1080 or 1.778; default: estimated from the body)")
      .option("print-map", 0, "FILE",
              "BVH: write the bone map used (built-in, --map or guessed) in the --map format")
      .flag("json", 0,
            "print a JSON report on stdout: the clip (frames, rate, source), its groups' valid share, the "
            "warnings")
      .epilog(
          "FILE may be a directory of OpenPose *_keypoints.json frames. A BVH rig without a\n"
          "built-in map is mapped from its joint names; -v prints the map, --print-map saves it.\n"
          "Examples:\n  signts import take.bvh -o take.baf --fps 25\n"
          "  signts import signer.pose -o signer.baf --smooth one-euro");
  if (!args.parse(argc, argv)) return args.help_requested() ? kExitOk : usage_error(args);
  if (args.positionals().size() != 1) return fail("import", "give exactly one input FILE", kExitUsage);
  auto out = args.get("output");
  const auto map_out = args.get("print-map");
  if (!out && !map_out)
    return fail("import", "no output file: give -o OUT.baf (or --print-map FILE)", kExitUsage);
  import::ImportOptions opt;
  std::string error;
  if (!parse_options(args, opt, error)) return fail("import", error, kExitUsage);
  if (args.has("json") && out && *out == "-")
    return fail("import", "--json and -o - would both write standard output", kExitUsage);

  const std::string& input = args.positionals()[0];
  for (const auto& o : {out, map_out})
    if (o)
      if (auto r = core::check_output_is_not_input(*o, input); !r)
        return fail("import", r.error(), kExitUsage);
  import::ImportDetails details;
  // Standard input: copied to a temporary file first (the readers take a path).
  std::optional<StdinSpool> spool;
  if (input == "-") {
    auto bytes = core::read_file("-");
    if (!bytes) return fail("import", bytes.error(), kExitBadInput);
    auto s = StdinSpool::from_bytes(*bytes);
    if (!s) return fail("import", s.error(), kExitOutput);
    spool.emplace(std::move(s).value());
  }
  auto clip = import::import_file(spool ? spool->path() : input, opt, &details);
  if (!clip)
    return fail("import", spool ? spool->named(clip.error()) : clip.error(), import_exit_code(clip.error()));
  if (args.verbosity() >= 0)
    for (const auto& w : details.warnings) warn("import", w);
  if (map_out && !details.has_rig)
    return fail("import", "--print-map: " + input + " is not a BVH file (only BVH rigs have a bone map)",
                kExitUsage);
  if (args.verbosity() > 0) report_verbose(*clip, details);
  if (map_out) {
    const std::string text = import::format_rig_map(details.rig, map_comment(input, details.rig));
    if (auto r = core::write_text_atomic(*map_out, text); !r) return fail("import", r.error(), kExitOutput);
  }
  if (out)
    if (auto r = codec::write_baf(*out, *clip); !r) return fail("import", r.error(), kExitOutput);
  if (args.has("json")) {
    Json j = json_report("import");
    j["input"] = input;
    j["output"] = out ? Json(*out) : Json(nullptr);
    j["source"] = clip->meta_value("source");
    j["frames"] = clip->frames.size();
    j["fps"] = round_to(clip->rate.fps(), 6);
    j["frame_rate"] = std::to_string(clip->rate.num) + "/" + std::to_string(clip->rate.den);
    j["duration_s"] = round_to(static_cast<double>(clip->frames.size()) / clip->rate.fps(), 6);
    Json groups = Json::object();
    for (std::size_t g = 0; g < codec::kGroupCount; ++g) {
      std::size_t valid = 0;
      for (const auto& f : clip->frames) valid += f.group_valid(static_cast<codec::Group>(g));
      groups[std::string(codec::group_name(static_cast<codec::Group>(g)))] = round_to(
          clip->frames.empty() ? 0.0 : static_cast<double>(valid) / static_cast<double>(clip->frames.size()),
          4);
    }
    j["groups_valid"] = groups;
    j["rig"] = details.has_rig ? Json(details.rig.name) : Json(nullptr);
    j["warnings"] = Json(details.warnings);
    print_json(j);
  }
  return kExitOk;
}

}  // namespace signts::tools
