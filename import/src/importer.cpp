// SPDX-License-Identifier: MIT
// Format detection, the import pipeline and `signts info` support
// (docs/format/import.md).
#include "signts/import/importer.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string_view>

#include "keypoint_fit.hpp"
#include "keypoint_layout.hpp"
#include "person_choice.hpp"
#include "retarget.hpp"
#include "signts/codec/baf.hpp"
#include "signts/core/file.hpp"
#include "signts/import/bvh.hpp"
#include "signts/import/keypoints.hpp"

namespace signts::import {
namespace {

namespace fs = std::filesystem;
using core::ErrorCode;

std::string base_name(const std::string& path) {
  const fs::path p(path);
  return p.filename().empty() ? p.parent_path().filename().string() : p.filename().string();
}

std::string lower_ext(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

std::size_t skip_bom_and_blanks(std::span<const std::uint8_t> b) {
  std::size_t i = 0;
  if (b.size() >= 3 && b[0] == 0xEF && b[1] == 0xBB && b[2] == 0xBF) i = 3;  // UTF-8 BOM
  while (i < b.size() && (b[i] == ' ' || b[i] == '\t' || b[i] == '\r' || b[i] == '\n')) ++i;
  return i;
}

// A JSON object or list: '{' then '"' or '}', '[' then '{' or ']' (blanks between), or the head ends.
bool looks_like_json(std::span<const std::uint8_t> b, std::size_t i, char open) {
  if (i >= b.size() || b[i] != open) return false;
  const std::size_t k = i + 1 + skip_bom_and_blanks(b.subspan(i + 1));
  if (k >= b.size()) return true;
  return open == '{' ? (b[k] == '"' || b[k] == '}') : (b[k] == '{' || b[k] == ']');
}

std::uint16_t le16(std::span<const std::uint8_t> b, std::size_t at) {
  return static_cast<std::uint16_t>(b[at] | (b[at + 1] << 8));
}

// Version float (0.0, 0.1, 0.2) then width, height, depth, 1..64 components and a first
// component name of 1..255 bytes (docs/format/import.md §5). `milli` is the version × 1000.
bool looks_like_pose(std::span<const std::uint8_t> b, long& milli) {
  milli = -1;
  if (b.size() < 4) return false;
  float v = 0;
  std::memcpy(&v, b.data(), 4);  // little-endian host (x86-64, arm64)
  if (!std::isfinite(v) || v < 0 || v > 100) return false;
  milli = std::lround(static_cast<double>(v) * 1000.0);
  if (b.size() < 14) return false;
  const std::uint16_t components = le16(b, 10), name_length = le16(b, 12);
  return (milli == 0 || milli == 100 || milli == 200) && components >= 1 && components <= 64 &&
         name_length >= 1 && name_length < 256;
}

std::string unknown_format_detail(std::span<const std::uint8_t> head, const std::string& ext) {
  std::string why;
  if (head.empty())
    why = "the file is empty";
  else if (ext == ".baf")
    why = "named .baf, but it does not start with 'BAF '";
  else if (ext == ".bvh")
    why = "named .bvh, but it does not start with HIERARCHY";
  else if (ext == ".pose")
    why = "named .pose, but it has no .pose header (version 0.0, 0.1 or 0.2, 1..64 components)";
  else if (ext == ".json")
    why = "named .json, but it does not start with a JSON object or list";
  else
    why = "its content matches none of them";
  return "not a BAF, .pose, BVH or JSON file (" + why + ")";
}

core::Result<std::vector<std::string>> json_files_in(const std::string& dir) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file() && lower_ext(e.path().string()) == ".json") files.push_back(e.path().string());
  if (ec) return core::Error(ErrorCode::Io, "cannot list directory: " + ec.message()).in_file(dir);
  if (files.empty()) return core::Error(ErrorCode::NotFound, "directory holds no .json files").in_file(dir);
  std::sort(files.begin(), files.end());
  return files;
}

core::Result<KeypointData> read_keypoints(const std::string& path, MotionFormat format) {
  if (format == MotionFormat::Pose) {
    SIGNTS_ASSIGN_OR_RETURN(const auto bytes, core::read_file(path));
    auto r = parse_pose(bytes);
    if (!r) return r.error().in_file(path);
    return std::move(r).value();
  }
  if (format == MotionFormat::MmposeJson) {
    SIGNTS_ASSIGN_OR_RETURN(const auto text, core::read_text_file(path));
    auto r = parse_mmpose_json(text);
    if (!r) return r.error().in_file(path);
    return std::move(r).value();
  }
  std::vector<std::string> files{path};
  if (fs::is_directory(path)) {
    SIGNTS_ASSIGN_OR_RETURN(files, json_files_in(path));
  }
  // Frames by the numbers in the names (OpenPose: NAME_000000000012_keypoints.json),
  // so that names without leading zeros keep their order and a missing file is a
  // missing frame (import.md §6); else in name order.
  std::vector<std::string> stems;
  for (const auto& f : files) stems.push_back(fs::path(f).stem().string());
  const auto frame = detail::frames_by_number(stems);
  std::vector<std::size_t> order(files.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  if (frame)
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return (*frame)[a] < (*frame)[b]; });
  KeypointData data;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::string& f = files[order[k]];
    if (frame && k > 0)  // the frames of missing files: nobody seen
      for (std::size_t gap = (*frame)[order[k - 1]] + 1; gap < (*frame)[order[k]]; ++gap)
        if (auto r = parse_openpose_frame("{\"people\":[]}", data); !r) return r.error().in_file(f);
    SIGNTS_ASSIGN_OR_RETURN(const auto text, core::read_text_file(f));
    if (auto r = parse_openpose_frame(text, data); !r) return r.error().in_file(f);
  }
  return data;
}

core::Result<BvhData> read_bvh(const std::string& path) {
  SIGNTS_ASSIGN_OR_RETURN(const auto text, core::read_text_file(path));
  auto r = parse_bvh(text);
  if (!r) return r.error().in_file(path);
  return std::move(r).value();
}

core::Result<RigMap> rig_for(const BvhData& bvh, const std::string& path, const ImportOptions& o) {
  if (!o.map_file.empty()) {
    SIGNTS_ASSIGN_OR_RETURN(const auto text, core::read_text_file(o.map_file));
    auto m = parse_rig_map(text);
    if (!m) return m.error().in_file(o.map_file);
    return std::move(m).value();
  }
  std::vector<std::string> names;
  for (const auto& j : bvh.joints) names.push_back(j.name);
  if (auto builtin = builtin_rig_map(names, base_name(path))) return std::move(builtin).value();
  auto m = guess_rig_map(bvh, base_name(path));
  if (!m) return m.error().in_file(path);
  return std::move(m).value();
}

// A BVH's rate (import.md §2): a frame time within its written rounding of a
// common rate's (0.016667 for 1/60, 0.033367 for 1001/30000) is that rate, when
// the rounding is fine enough to tell (under 2 % of the frame time: "0.03" may
// well mean 33.3 fps); else the rate as written (rate_from_fps).
codec::FrameRate bvh_rate(const BvhData& bvh) {
  constexpr std::uint32_t kCommon[] = {24, 25, 30, 48, 50, 60, 72, 90, 100, 120, 144, 240};
  const double dt = bvh.frame_time_s, tolerance = bvh.frame_time_rounding_s * (1 + 1e-9);
  codec::FrameRate best = rate_from_fps(1.0 / dt);
  if (!(tolerance < 0.02 * dt)) return best;
  double nearest = tolerance;
  for (const std::uint32_t r : kCommon)
    for (const codec::FrameRate c : {codec::FrameRate{r, 1}, codec::FrameRate{r * 1000, 1001}})
      if (const double d = std::fabs(1.0 / c.fps() - dt); d <= nearest) nearest = d, best = c;
  return best;
}

// Joints that share a name (import.md §2): a map names joints, so every one after
// the first of its name is out of its reach. Said, one warning per name.
void warn_duplicate_names(const BvhData& bvh, const std::string& path, ImportDetails& details) {
  std::map<std::string_view, std::size_t> first;
  std::set<std::string_view> said;
  for (std::size_t j = 0; j < bvh.joints.size(); ++j) {
    const auto [at, fresh] = first.emplace(bvh.joints[j].name, j);
    if (fresh || !said.insert(bvh.joints[j].name).second) continue;
    details.warnings.push_back(base_name(path) + ":" + std::to_string(bvh.joints[j].line) + ": joint '" +
                               bvh.joints[j].name + "' has the name of the joint at line " +
                               std::to_string(bvh.joints[at->second].line) +
                               ": a bone map reaches only the first (rename one to map it)");
  }
}

// Joints whose OFFSET is zero but that carry all three position channels
// (import.md §2): some exporters put every bone vector in the channels only,
// so the rest pose built from the offsets is a point, and the rig guess and
// the retarget see no bones. Their frame-0 positions become their offsets.
void offsets_from_positions(BvhData& bvh, const std::string& path, ImportDetails& details) {
  if (bvh.frame_count == 0) return;
  std::size_t filled = 0;
  const auto frame0 = bvh.frame(0);
  for (std::size_t j = 0; j < bvh.joints.size(); ++j) {
    BvhJoint& joint = bvh.joints[j];
    if (joint.parent < 0 || glm::length(joint.offset) > 0) continue;
    int have = 0;
    for (const BvhChannel c : joint.channels) have += static_cast<int>(c) < 3;
    if (have < 3) continue;
    const glm::dvec3 t = bvh_local_translation(bvh, j, frame0);
    if (glm::length(t) == 0) continue;
    joint.offset = t;
    ++filled;
  }
  if (filled > 0)
    details.warnings.push_back(base_name(path) + ": " + std::to_string(filled) +
                               " joints have OFFSET 0 and position channels: their positions in frame 0 are "
                               "taken as their offsets (the rest pose)");
}

void say_source_rate_overridden(const std::string& path, double stated, double given,
                                ImportDetails& details) {
  if (!(given > 0 && stated > 0) || std::fabs(given - stated) <= 1e-6 * stated) return;
  char line[160];
  std::snprintf(line, sizeof line, ": the file gives %.6g fps; --source-fps %.6g is used instead", stated,
                given);
  details.warnings.push_back(base_name(path) + line);
}

core::Result<codec::Clip> import_bvh(const std::string& path, const ImportOptions& o,
                                     ImportDetails& details) {
  SIGNTS_ASSIGN_OR_RETURN(BvhData bvh, read_bvh(path));
  offsets_from_positions(bvh, path, details);
  warn_duplicate_names(bvh, path, details);
  SIGNTS_ASSIGN_OR_RETURN(RigMap map, rig_for(bvh, path, o));
  // What the map leaves out (import.md §3.2): said, not only with -v (a rig
  // named in another script lost a whole arm silently).
  for (const std::string& n : map.notes)
    details.warnings.push_back(base_name(path) + ": rig " + map.name + ": not mapped: " + n +
                               " (those bones stay at rest)");
  // A one-hand rig (ManipNet's) does not say which hand it is: its file name does
  // ("..._rightHand.bvh"). A name that says neither (standard input) is a guess.
  std::string lower = base_name(path);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (o.map_file.empty() && map.name.starts_with("manipnet-") && lower.find("left") == std::string::npos &&
      lower.find("right") == std::string::npos)
    details.warnings.push_back(
        base_name(path) +
        ": a one-hand rig, and the file name says neither left nor right: taken as the "
        "left hand (name the file ..._rightHand.bvh, or give --map)");
  if (o.fixed_root) map.root_motion = false;
  details.has_rig = true;
  details.rig = map;
  std::string up, twist;
  auto clip = detail::retarget_bvh(bvh, map, &up, &twist);
  if (!clip) return clip.error().in_file(path);
  clip->rate = bvh_rate(bvh);
  if (o.source_fps > 0) {  // the rate it was captured at, over its Frame Time (as for keypoints)
    say_source_rate_overridden(path, clip->rate.fps(), o.source_fps, details);
    clip->rate = rate_from_fps(o.source_fps);
  }
  clip->set_meta("source", base_name(path) + " (bvh, rig " + map.name + ")");
  if (!up.empty()) clip->set_meta("up_axis", up);
  if (!twist.empty()) {
    clip->set_meta("torso_twist", twist + " deg (the mean over the clip, turned back: the rig's zero pose)");
    details.warnings.push_back(base_name(path) +
                               ": the rig's torso bones are twisted against each other by " + twist +
                               " deg on average over the clip: taken as its zero pose's convention and "
                               "turned back (docs/format/import.md §3)");
  }
  return clip;
}

// 16:9, 4:3 ... for the common ones, else the ratio (1.23).
std::string aspect_text(double a) {
  for (const auto& [w, h] : {std::pair{16, 9}, {4, 3}, {1, 1}, {3, 4}, {9, 16}, {21, 9}, {3, 2}, {2, 3}})
    if (std::fabs(a - double(w) / h) < 1e-6) return std::to_string(w) + ":" + std::to_string(h);
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", a);
  return b;
}

// "(half of them within 1.4 of 0, 90 % within 3.1)": what picture_units() saw
std::string units_seen(const detail::PictureUnitsGuess& g) {
  char b[128];
  std::snprintf(b, sizeof b, "(half of them within %.3g of 0, 90 %% within %.3g)", g.median, g.p90);
  return b;
}

const char* head_direction(int quarter) {
  static const char* const kWays[4] = {"up", "to the picture's right", "down", "to the picture's left"};
  return kWays[quarter & 3];
}

// Normalised to the picture without its size (import.md §7.2): x and y get
// one scale by the picture's aspect, given or estimated from the body. Returns
// meta "aspect" ("" when the points are taken as pixels).
std::string apply_aspect(KeypointData& data, const std::string& path, const ImportOptions& o,
                         ImportDetails& details) {
  std::string aspect_meta;
  const detail::PictureUnitsGuess units = detail::picture_units(data);
  const bool doubtful = units.units == detail::PictureUnits::Doubtful;
  if (units.units == detail::PictureUnits::Normalised || (doubtful && o.aspect > 0)) {
    std::string how;
    const std::optional<double> estimated = o.aspect > 0 ? std::nullopt : detail::estimate_aspect(data, &how);
    const double aspect = o.aspect > 0 ? o.aspect : estimated.value_or(16.0 / 9);
    for (Keypoint& k : data.points) k.x *= static_cast<float>(aspect);
    details.aspect = aspect;
    const std::string text = aspect_text(aspect);
    aspect_meta = text + (o.aspect > 0 ? " (given)" : estimated ? " (estimated " + how + ")" : " (assumed)");
    if (o.aspect <= 0)
      details.warnings.push_back(
          base_name(path) +
          ": the keypoints are normalised to the picture (0..1 or -1..1: OpenPose --keypoint_scale 3 "
          "or 4) and the file has no picture size: its aspect is taken as " +
          text +
          (estimated ? " (estimated " + how + ")" : " (no shoulders with hips or eyes to estimate it from)") +
          "; --aspect W:H gives it");
    else if (doubtful)
      details.warnings.push_back(base_name(path) + ": the keypoints " + units_seen(units) +
                                 " look neither clearly normalised to the picture nor in pixels: taken as "
                                 "normalised, as --aspect asks");
  } else if (doubtful) {
    details.warnings.push_back(base_name(path) + ": the keypoints " + units_seen(units) +
                               " look neither clearly normalised to the picture nor in pixels: taken as "
                               "pixels (--aspect W:H takes them as normalised)");
  } else if (o.aspect > 0) {
    details.warnings.push_back(base_name(path) +
                               ": --aspect is for keypoints normalised to the picture; these are in pixels "
                               "(or the file gives the picture's size): ignored");
  }
  return aspect_meta;
}

// Keypoints none of whose frames fits anything (import.md §9): with no point
// seen at all (no person in any frame, every confidence 0) the file holds no
// motion and is refused; with points seen but never a group (a body without
// its arms) the clip imports at rest, with a warning. Either used to pass for
// a clip, silently.
core::Result<void> check_anyone_seen(const KeypointData& data, const codec::Clip& clip,
                                     const std::string& path, ImportDetails& details) {
  if (clip.frames.empty()) return {};
  for (const codec::Frame& f : clip.frames)
    if (f.valid != 0) return {};
  std::size_t seen = 0;
  for (std::size_t f = 0; f < data.frame_count(); ++f)
    for (std::size_t k = 0; k < data.point_count; ++k)
      if (data.at(f, k).confidence > 0) {
        ++seen;
        break;
      }
  const std::string n = std::to_string(clip.frames.size());
  if (seen == 0)
    return core::Error(core::ErrorCode::NotFound, "no person in any of " + n +
                                                      " frames (no point with a confidence above 0): "
                                                      "nothing to import")
        .in_file(path);
  details.warnings.push_back(base_name(path) + ": nothing fitted in any of " + n + " frames (points in " +
                             std::to_string(seen) +
                             " of them, but never a whole torso with an arm, a head, a hand or a face): "
                             "the clip is at rest, flagged invalid throughout");
  return {};
}

core::Result<codec::Clip> import_keypoints(const std::string& path, MotionFormat format,
                                           const ImportOptions& o, ImportDetails& details) {
  SIGNTS_ASSIGN_OR_RETURN(KeypointData data, read_keypoints(path, format));
  // --source-fps is the rate the capture was made at: it wins over a rate the
  // file states (a .pose header written wrong), and says so.
  const double fps = o.source_fps > 0 ? o.source_fps : data.fps > 0 ? data.fps : 25.0;
  say_source_rate_overridden(path, data.fps, o.source_fps, details);
  if (format == MotionFormat::Pose && data.fps <= 0 && o.source_fps <= 0)
    details.warnings.push_back(
        base_name(path) +
        ": the file's header gives the frame rate as 0: taken as 25 fps (give --source-fps)");
  if (data.non_finite_numbers > 0)
    details.warnings.push_back(
        base_name(path) + ": " + std::to_string(data.non_finite_numbers) +
        " NaN or Infinity values (not JSON; Python's json.dump writes them) are read as "
        "out of range: a point holding one is missing");
  if (data.frames_3d_only > 0)
    details.warnings.push_back(base_name(path) + ": " + std::to_string(data.frames_3d_only) +
                               " frames hold 3-D keypoints (*_keypoints_3d) where the 2-D array is empty: "
                               "only the 2-D ones are read, so "
                               "those points are missing");
  const std::string aspect_meta = apply_aspect(data, path, o, details);
  std::string layout;
  detail::UprightTurn turn;
  auto clip = detail::fit_keypoints(data, fps, o.gaps, layout, o.rotate_cw, &turn);
  if (!clip) return clip.error().in_file(path);
  SIGNTS_RETURN_IF_ERROR(check_anyone_seen(data, *clip, path, details));
  const std::string fmt =
      format == MotionFormat::Pose || !data.format.empty() ? data.format : std::string(format_name(format));
  clip->set_meta("source", base_name(path) + " (" + fmt + ", " + layout + ")");
  if (!aspect_meta.empty()) clip->set_meta("aspect", aspect_meta);
  // A picture turned upright (import.md §7.1): in the clip's meta, and said.
  details.rotated_cw = turn.degrees_cw;
  if (turn.degrees_cw != 0 || !turn.automatic) {
    const std::string seen = "the head pointed " + std::string(head_direction(turn.head_quarter)) + " in " +
                             std::to_string(turn.votes) + " of " + std::to_string(turn.cues) +
                             " frames with a head";
    const std::string how = turn.automatic ? "auto: " + seen : "asked for; " + seen;
    clip->set_meta("upright", std::to_string(turn.degrees_cw) + " degrees clockwise (" + how + ")");
    if (turn.automatic)
      details.warnings.push_back(
          base_name(path) + ": the signer lies " +
          (turn.head_quarter == 2 ? std::string("upside down") : std::string("on the picture's side")) +
          " (" + seen + "; a video stored without its rotation?): turned " + std::to_string(turn.degrees_cw) +
          " degrees clockwise to stand upright (--rotate 0 keeps the picture as it is)");
  }
  return clip;
}

core::Error unknown_format(const std::string& path) {
  auto bytes = core::read_file(path);
  if (!bytes) return bytes.error().in_file(path);
  if (bytes->size() > 64) bytes->resize(64);
  return core::Error(ErrorCode::BadMagic, unknown_format_detail(*bytes, lower_ext(path))).in_file(path);
}

// Resampling that would make more than kMaxResampleGrowth frames per source
// frame: the source's rate is wrong, and the output would not fit in memory.
core::Result<void> check_resample(const codec::Clip& clip, double fps, const std::string& path) {
  if (!(fps > 0)) return {};
  const std::size_t n = clip.frames.size(), out = resampled_frames(clip, fps);
  if (out <= kMaxResampleGrowth * n + kMaxResampleGrowth) return {};
  char buf[256];
  std::snprintf(
      buf, sizeof buf,
      "resampling %zu frames at %g fps to %g fps would make %s frames (over %zu for each): the source's "
      "frame rate looks wrong",
      n, clip.rate.fps(), fps, out == SIZE_MAX ? "too many" : std::to_string(out).c_str(),
      kMaxResampleGrowth);
  return core::Error(ErrorCode::BadValue, buf).in_file(path);
}

// A BAF clip passes through; only the asked-for smoothing and resampling apply.
core::Result<codec::Clip> import_baf(const std::string& path, const ImportOptions& o) {
  SIGNTS_ASSIGN_OR_RETURN(const auto text, core::read_text_file(path));
  auto clip = codec::parse_baf(text);
  if (!clip) return clip.error().in_file(path);
  if (o.smoothing.enabled) {
    smooth_one_euro(*clip, o.smoothing);
    clip->set_meta("smoothing", o.smoothing.describe());
  }
  SIGNTS_RETURN_IF_ERROR(check_resample(*clip, o.fps, path));
  if (o.fps > 0) clip->set_meta("resample", resample(*clip, o.fps));
  return clip;
}

}  // namespace

std::string_view format_name(MotionFormat f) {
  switch (f) {
    case MotionFormat::Bvh:
      return "bvh";
    case MotionFormat::Pose:
      return "pose";
    case MotionFormat::OpenPoseJson:
      return "openpose-json";
    case MotionFormat::MmposeJson:
      return "mmpose-json";
    case MotionFormat::Baf:
      return "baf";
    case MotionFormat::Unknown:
      break;
  }
  return "unknown";
}

MotionFormat detect_format(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return MotionFormat::OpenPoseJson;
  auto bytes = core::read_file(path);
  if (!bytes) return MotionFormat::Unknown;
  return detect_format_of(*bytes, path);
}

MotionFormat detect_format_of(std::span<const std::uint8_t> bytes, const std::string& path) {
  return detect_format_bytes(bytes.first(std::min<std::size_t>(bytes.size(), 64)), lower_ext(path));
}

MotionFormat detect_format_bytes(std::span<const std::uint8_t> head, std::string_view ext) {
  const std::string_view raw(reinterpret_cast<const char*>(head.data()), head.size());
  if (codec::looks_like_baf(raw)) return MotionFormat::Baf;
  const std::size_t i = skip_bom_and_blanks(head);
  if (raw.substr(i).starts_with("HIERARCHY")) return MotionFormat::Bvh;
  if (looks_like_json(head, i, '[')) return MotionFormat::MmposeJson;
  if (looks_like_json(head, i, '{')) {
    // MMPose 1.x demos (--save-predictions): {"meta_info": ..., "instance_info": [...]}.
    const std::size_t k = i + 1 + skip_bom_and_blanks(head.subspan(i + 1));
    const std::string_view key = raw.substr(std::min(k, raw.size()));
    if (key.starts_with("\"meta_info\"") || key.starts_with("\"instance_info\""))
      return MotionFormat::MmposeJson;
    return MotionFormat::OpenPoseJson;
  }
  long milli = -1;
  if (looks_like_pose(head, milli)) return MotionFormat::Pose;
  // Then the extension: a .pose file whose version is some other small number
  // goes to the .pose reader, which names the version it does not know.
  if (ext == ".pose" && milli > 0 && head.size() >= 14) return MotionFormat::Pose;
  return MotionFormat::Unknown;
}

core::Result<codec::Clip> import_file(const std::string& path, const ImportOptions& o,
                                      ImportDetails* details) {
  ImportDetails local;
  ImportDetails& d = details ? *details : local;
  d = ImportDetails{};
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    core::Error e(ErrorCode::Io, "no such file or directory");
    e.os_errno = ENOENT;
    return e.in_file(path);
  }
  const MotionFormat format = detect_format(path);
  if (format == MotionFormat::Unknown) return unknown_format(path);
  if (!(o.fps == 0 || (o.fps >= 0.01 && o.fps <= 1000)))
    return core::Error(ErrorCode::InvalidArgument, "target frame rate must be 0.01 to 1000 frames/s");
  if (o.rotate_cw != -1 && o.rotate_cw != 0 && o.rotate_cw != 90 && o.rotate_cw != 180 && o.rotate_cw != 270)
    return core::Error(ErrorCode::InvalidArgument, "the picture's turn must be 0, 90, 180 or 270 degrees");
  d.format = format;
  const bool keypoints = format != MotionFormat::Baf && format != MotionFormat::Bvh;
  if (!keypoints && o.rotate_cw > 0)
    d.warnings.push_back(base_name(path) +
                         ": a turn of the picture applies to keypoints (.pose, JSON), not to " +
                         std::string(format_name(format)) + ": ignored");
  if (format == MotionFormat::Baf && o.source_fps > 0)
    d.warnings.push_back(base_name(path) +
                         ": --source-fps applies to motion capture (BVH, .pose, JSON), not "
                         "to a BAF clip, whose frames carry their times: ignored");
  if (!(o.source_fps == 0 || (o.source_fps >= 0.01 && o.source_fps <= 1000)))
    return core::Error(ErrorCode::InvalidArgument, "source frame rate must be 0.01 to 1000 frames/s");
  if (!keypoints && o.aspect > 0)
    d.warnings.push_back(base_name(path) + ": --aspect applies to keypoints (.pose, JSON), not to " +
                         std::string(format_name(format)) + ": ignored");
  if (format != MotionFormat::Bvh && !o.map_file.empty())
    d.warnings.push_back(base_name(path) + ": --map applies to BVH, not to " +
                         std::string(format_name(format)) + ": ignored");
  if (format != MotionFormat::Bvh && o.fixed_root)
    d.warnings.push_back(
        base_name(path) + ": --fixed-root applies to BVH (keypoint bodies are placed from the " +
        "hips, which do not travel), not to " + std::string(format_name(format)) + ": ignored");
  if (format == MotionFormat::Baf) return import_baf(path, o);
  auto clip = format == MotionFormat::Bvh ? import_bvh(path, o, d) : import_keypoints(path, format, o, d);
  if (!clip) return clip;
  // A capture of no frames ("Frames: 0", a .pose of 0 frames) holds no motion:
  // it used to import as an empty clip that every later command refused.
  if (clip->frames.empty())
    return core::Error(ErrorCode::BadCount, "the file holds no frames: nothing to import").in_file(path);
  const ContinuityCounts limited = limit_rotation_steps(*clip);
  clip->set_meta("continuity", std::to_string(limited.flagged) +
                                   " frames with a rotation step over 80 deg limited and flagged invalid, " +
                                   std::to_string(limited.fingers) +
                                   " with a finger segment's step over 80 deg mended (the hand kept)");
  smooth_one_euro(*clip, o.smoothing);
  clip->set_meta("smoothing", o.smoothing.describe());
  char buf[64];
  std::snprintf(buf, sizeof buf, "none (source rate %g fps)", clip->rate.fps());
  SIGNTS_RETURN_IF_ERROR(check_resample(*clip, o.fps, path));
  clip->set_meta("resample", o.fps > 0 ? resample(*clip, o.fps) : std::string(buf));
  return clip;
}

core::Result<MotionFileInfo> probe_motion_file(const std::string& path) {
  MotionFileInfo info;
  info.format = detect_format(path);
  if (info.format == MotionFormat::Unknown) return unknown_format(path);
  if (info.format == MotionFormat::Bvh) {
    SIGNTS_ASSIGN_OR_RETURN(const BvhData bvh, read_bvh(path));
    info.frames = bvh.frame_count;
    info.fps = bvh_rate(bvh).fps();  // the rate import gives it (0.016667: 60, import.md §2)
    info.joints = bvh.joints.size();
    info.channels = bvh.channel_count;
    info.components.push_back("root " + bvh.joints[0].name);
    std::vector<std::string> names;
    for (const auto& j : bvh.joints) names.push_back(j.name);
    if (auto m = builtin_rig_map(names, base_name(path)))
      info.rig = m->name;
    else if (auto g = guess_rig_map(bvh, base_name(path)))
      info.rig = g->name;
    return info;
  }
  if (info.format == MotionFormat::Baf) {
    SIGNTS_ASSIGN_OR_RETURN(const auto text, core::read_text_file(path));
    auto clip = codec::parse_baf(text);
    if (!clip) return clip.error().in_file(path);
    info.frames = clip->frames.size();
    info.fps = clip->rate.fps();
    info.joints = clip->skeleton.size();
    return info;
  }
  SIGNTS_ASSIGN_OR_RETURN(const KeypointData data, read_keypoints(path, info.format));
  if (info.format == MotionFormat::Pose) info.version = data.format.substr(6);
  if (info.format != MotionFormat::Pose && data.format != format_name(info.format)) info.layout = data.format;
  info.frames = data.frame_count();
  info.fps = data.fps;
  info.joints = data.point_count;
  for (const auto& c : data.components)
    info.components.push_back(c.name + " " + std::to_string(c.points.size()) + "x" + c.format);
  return info;
}

std::string describe_motion_file(const MotionFileInfo& info) {
  std::ostringstream s;
  s << "format: " << (info.layout.empty() ? std::string(format_name(info.format)) : info.layout)
    << (info.version.empty() ? "" : " v" + info.version) << "\n";
  s << "frames: " << info.frames << "\n";
  char fps[32];
  std::snprintf(fps, sizeof fps, "%.6g",
                info.fps);  // rounded, as the headline (substr cut 59.9988 to 59.998)
  s << "fps: " << (info.fps > 0 ? std::string(fps) : std::string("unknown")) << "\n";
  if (info.format == MotionFormat::Bvh) {
    s << "joints: " << info.joints << "\nchannels: " << info.channels << "\n";
    s << "rig: " << (info.rig.empty() ? "unknown (needs --map)" : info.rig) << "\n";
  } else {
    s << "points: " << info.joints << "\n";
  }
  for (const auto& c : info.components) s << "component: " << c << "\n";
  return s.str();
}

}  // namespace signts::import
