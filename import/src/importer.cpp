// SPDX-License-Identifier: MIT
// Format detection, the import pipeline and `signts info` support
// (docs/format/import.md).
#include "signts/import/importer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "keypoint_fit.hpp"
#include "retarget.hpp"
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

MotionFormat detect_bytes(const std::vector<std::uint8_t>& head, const std::string& ext) {
  std::size_t i = 0;
  if (head.size() >= 3 && head[0] == 0xEF && head[1] == 0xBB && head[2] == 0xBF) i = 3;  // UTF-8 BOM
  while (i < head.size() && std::isspace(head[i])) ++i;
  const std::string_view text(reinterpret_cast<const char*>(head.data()) + i, head.size() - i);
  if (text.starts_with("HIERARCHY")) return MotionFormat::Bvh;
  if (text.starts_with("[")) return MotionFormat::MmposeJson;
  if (text.starts_with("{")) return MotionFormat::OpenPoseJson;
  if (head.size() >= 4) {
    float v = 0;
    std::memcpy(&v, head.data(), 4);  // little-endian host (x86-64, arm64)
    const long milli = std::isfinite(v) ? std::lround(static_cast<double>(v) * 1000.0) : -1;
    if (milli == 0 || milli == 100 || milli == 200) return MotionFormat::Pose;
  }
  if (ext == ".bvh") return MotionFormat::Bvh;
  if (ext == ".pose") return MotionFormat::Pose;
  return MotionFormat::Unknown;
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
  KeypointData data;
  for (const auto& f : files) {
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
  auto m = builtin_rig_map(names, base_name(path));
  if (!m) return m.error().in_file(path);
  return std::move(m).value();
}

core::Result<codec::Clip> import_bvh(const std::string& path, const ImportOptions& o) {
  SIGNTS_ASSIGN_OR_RETURN(const BvhData bvh, read_bvh(path));
  SIGNTS_ASSIGN_OR_RETURN(const RigMap map, rig_for(bvh, path, o));
  auto clip = detail::retarget_bvh(bvh, map);
  if (!clip) return clip.error().in_file(path);
  clip->rate = rate_from_fps(1.0 / bvh.frame_time_s);
  clip->set_meta("source", base_name(path) + " (bvh, rig " + map.name + ")");
  return clip;
}

core::Result<codec::Clip> import_keypoints(const std::string& path, MotionFormat format,
                                           const ImportOptions& o) {
  SIGNTS_ASSIGN_OR_RETURN(const KeypointData data, read_keypoints(path, format));
  double fps = data.fps > 0 ? data.fps : (o.source_fps > 0 ? o.source_fps : 25.0);
  std::string layout;
  auto clip = detail::fit_keypoints(data, fps, o.gaps, layout);
  if (!clip) return clip.error().in_file(path);
  const std::string fmt = format == MotionFormat::Pose ? data.format : std::string(format_name(format));
  clip->set_meta("source", base_name(path) + " (" + fmt + ", " + layout + ")");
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
  if (bytes->size() > 64) bytes->resize(64);
  return detect_bytes(*bytes, lower_ext(path));
}

core::Result<codec::Clip> import_file(const std::string& path, const ImportOptions& o) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return core::Error(ErrorCode::Io, "no such file or directory").in_file(path);
  const MotionFormat format = detect_format(path);
  if (format == MotionFormat::Unknown)
    return core::Error(ErrorCode::BadMagic, "not a BVH, .pose, OpenPose or MMPose JSON file").in_file(path);
  if (o.fps < 0 || o.fps > 1000)
    return core::Error(ErrorCode::InvalidArgument, "target frame rate must be in (0, 1000]");
  auto clip = format == MotionFormat::Bvh ? import_bvh(path, o) : import_keypoints(path, format, o);
  if (!clip) return clip;
  const std::size_t limited = limit_rotation_steps(*clip);
  clip->set_meta("continuity", std::to_string(limited) +
                                   " frames with a rotation step over 80 deg limited and flagged invalid");
  smooth_one_euro(*clip, o.smoothing);
  clip->set_meta("smoothing", o.smoothing.describe());
  char buf[64];
  std::snprintf(buf, sizeof buf, "none (source rate %g fps)", clip->rate.fps());
  clip->set_meta("resample", o.fps > 0 ? resample(*clip, o.fps) : std::string(buf));
  return clip;
}

core::Result<MotionFileInfo> probe_motion_file(const std::string& path) {
  MotionFileInfo info;
  info.format = detect_format(path);
  if (info.format == MotionFormat::Unknown)
    return core::Error(ErrorCode::BadMagic, "not a BVH, .pose, OpenPose or MMPose JSON file").in_file(path);
  if (info.format == MotionFormat::Bvh) {
    SIGNTS_ASSIGN_OR_RETURN(const BvhData bvh, read_bvh(path));
    info.frames = bvh.frame_count;
    info.fps = 1.0 / bvh.frame_time_s;
    info.joints = bvh.joints.size();
    info.channels = bvh.channel_count;
    info.components.push_back("root " + bvh.joints[0].name);
    std::vector<std::string> names;
    for (const auto& j : bvh.joints) names.push_back(j.name);
    if (auto m = builtin_rig_map(names, base_name(path))) info.rig = m->name;
    return info;
  }
  SIGNTS_ASSIGN_OR_RETURN(const KeypointData data, read_keypoints(path, info.format));
  if (info.format == MotionFormat::Pose) info.version = data.format.substr(6);
  info.frames = data.frame_count();
  info.fps = data.fps;
  info.joints = data.point_count;
  for (const auto& c : data.components)
    info.components.push_back(c.name + " " + std::to_string(c.points.size()) + "x" + c.format);
  return info;
}

std::string describe_motion_file(const MotionFileInfo& info) {
  std::ostringstream s;
  s << "format: " << format_name(info.format) << (info.version.empty() ? "" : " v" + info.version) << "\n";
  s << "frames: " << info.frames << "\n";
  s << "fps: " << (info.fps > 0 ? std::to_string(info.fps).substr(0, 6) : std::string("unknown")) << "\n";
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
