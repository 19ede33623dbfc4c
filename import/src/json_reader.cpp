// SPDX-License-Identifier: MIT
// OpenPose (--write_json, one file per frame) and MMPose predictions JSON
// (docs/format/import.md §JSON). Syntax errors carry line:column; structural
// errors name the JSON path ("/people/0/pose_keypoints_2d/7").
#include <cmath>
#include <nlohmann/json.hpp>

#include "signts/import/keypoints.hpp"

namespace signts::import {
namespace {

using core::ErrorCode;
using nlohmann::json;

core::Location line_col(std::string_view text, std::size_t byte) {
  std::uint32_t line = 1, col = 1;
  for (std::size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return core::Location::at_line(line, col);
}

core::Result<json> parse_json(std::string_view text) {
  try {
    return json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    std::string what = e.what();
    const auto cut = what.find("parse error");
    if (cut != std::string::npos) what = what.substr(cut);
    const std::size_t byte = e.byte > 0 ? e.byte - 1 : 0;
    const auto code = byte + 1 >= text.size() ? ErrorCode::Truncated : ErrorCode::Syntax;
    return core::Error(code, "JSON " + what, line_col(text, byte));
  } catch (const json::out_of_range& e) {  // a number too large for a double (error 406)
    std::string what = e.what();
    const auto quote = what.find('\'');
    const auto token =
        quote == std::string::npos ? std::string() : what.substr(quote + 1, what.size() - quote - 2);
    const auto at = token.empty() ? std::string_view::npos : text.find(token);
    return core::Error(ErrorCode::Syntax, "JSON number out of range",
                       line_col(text, at == std::string_view::npos ? 0 : at));
  }
}

core::Error shape_error(const std::string& path, const std::string& what) {
  return core::Error(ErrorCode::BadValue, "JSON " + path + ": " + what);
}

const char* const kBody25[25] = {
    "Nose", "Neck",    "RShoulder", "RElbow", "RWrist",  "LShoulder", "LElbow", "LWrist", "MidHip",
    "RHip", "RKnee",   "RAnkle",    "LHip",   "LKnee",   "LAnkle",    "REye",   "LEye",   "REar",
    "LEar", "LBigToe", "LSmallToe", "LHeel",  "RBigToe", "RSmallToe", "RHeel"};
const char* const kOpenPoseArrays[4] = {"pose_keypoints_2d", "face_keypoints_2d", "hand_left_keypoints_2d",
                                        "hand_right_keypoints_2d"};

core::Result<std::vector<float>> flat_numbers(const json& a, const std::string& path) {
  if (!a.is_array()) return shape_error(path, "is not an array");
  if (a.size() % 3 != 0)
    return shape_error(path, "holds " + std::to_string(a.size()) + " numbers, not a multiple of 3 (x, y, c)");
  std::vector<float> v;
  v.reserve(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!a[i].is_number()) return shape_error(path + "/" + std::to_string(i), "is not a number");
    const double d = a[i].get<double>();
    v.push_back(std::isfinite(d) && std::fabs(d) < 1e30 ? static_cast<float>(d) : 0.0f);
  }
  return v;
}

void make_openpose_components(KeypointData& out, const std::vector<std::size_t>& sizes) {
  out.format = "openpose-json";
  out.dims = 2;
  for (int c = 0; c < 4; ++c) {
    KeypointComponent comp{kOpenPoseArrays[c], "XYC", {}, out.point_count};
    for (std::size_t i = 0; i < sizes[static_cast<std::size_t>(c)]; ++i)
      comp.points.push_back(c == 0 && sizes[0] == 25 ? kBody25[i] : std::to_string(i));
    out.point_count += comp.points.size();
    out.components.push_back(std::move(comp));
  }
}

}  // namespace

core::Result<void> parse_openpose_frame(std::string_view text, KeypointData& out) {
  SIGNTS_ASSIGN_OR_RETURN(const json doc, parse_json(text));
  if (!doc.is_object() || !doc.contains("people") || !doc["people"].is_array())
    return shape_error("/", "is not an OpenPose frame (no \"people\" array)");
  std::vector<std::vector<float>> arrays(4);
  const json& people = doc["people"];
  if (!people.empty()) {
    if (!people[0].is_object()) return shape_error("/people/0", "is not an object");
    for (int c = 0; c < 4; ++c) {
      const std::string path = std::string("/people/0/") + kOpenPoseArrays[c];
      if (!people[0].contains(kOpenPoseArrays[c])) continue;
      SIGNTS_ASSIGN_OR_RETURN(arrays[static_cast<std::size_t>(c)],
                              flat_numbers(people[0][kOpenPoseArrays[c]], path));
    }
  }
  if (out.components.empty()) {
    std::vector<std::size_t> sizes = {25, 70, 21, 21};
    for (std::size_t c = 0; c < 4; ++c)
      if (!arrays[c].empty()) sizes[c] = arrays[c].size() / 3;
    make_openpose_components(out, sizes);
  }
  const std::size_t base = out.points.size();
  out.points.resize(base + out.point_count);
  for (std::size_t c = 0; c < 4; ++c) {
    const auto& comp = out.components[c];
    if (arrays[c].empty()) continue;  // absent or empty: all missing
    if (arrays[c].size() != comp.points.size() * 3)
      return shape_error(std::string("/people/0/") + kOpenPoseArrays[c],
                         "holds " + std::to_string(arrays[c].size() / 3) + " points, earlier frames " +
                             std::to_string(comp.points.size()));
    for (std::size_t i = 0; i < comp.points.size(); ++i) {
      Keypoint& k = out.points[base + comp.first + i];
      k = {arrays[c][3 * i], arrays[c][3 * i + 1], 0.0f, std::max(0.0f, arrays[c][3 * i + 2])};
    }
  }
  return {};
}

namespace {

void make_wholebody_components(KeypointData& out) {
  static const char* const kBody[23] = {
      "nose",           "left_eye",   "right_eye",     "left_ear",        "right_ear",   "left_shoulder",
      "right_shoulder", "left_elbow", "right_elbow",   "left_wrist",      "right_wrist", "left_hip",
      "right_hip",      "left_knee",  "right_knee",    "left_ankle",      "right_ankle", "left_big_toe",
      "left_small_toe", "left_heel",  "right_big_toe", "right_small_toe", "right_heel"};
  const std::pair<const char*, std::size_t> kParts[4] = {
      {"BODY", 23}, {"FACE", 68}, {"LEFT_HAND", 21}, {"RIGHT_HAND", 21}};
  out.format = "mmpose-json";
  out.dims = 2;
  for (const auto& [name, n] : kParts) {
    KeypointComponent c{name, "XYC", {}, out.point_count};
    for (std::size_t i = 0; i < n; ++i)
      c.points.push_back(n == 23 ? kBody[i] : std::string(name) + "_" + std::to_string(i));
    out.point_count += n;
    out.components.push_back(std::move(c));
  }
}

core::Result<void> read_instance(const json& inst, const std::string& path, Keypoint* dst) {
  if (!inst.is_object() || !inst.contains("keypoints") || !inst.contains("keypoint_scores"))
    return shape_error(path, "has no \"keypoints\" and \"keypoint_scores\"");
  const json& kp = inst["keypoints"];
  const json& sc = inst["keypoint_scores"];
  if (!kp.is_array() || !sc.is_array() || kp.size() != 133 || sc.size() != 133)
    return shape_error(path, "keypoints/keypoint_scores are not 133 entries (COCO-WholeBody)");
  for (std::size_t i = 0; i < 133; ++i) {
    const std::string p = path + "/keypoints/" + std::to_string(i);
    if (!kp[i].is_array() || kp[i].size() < 2 || !kp[i][0].is_number() || !kp[i][1].is_number() ||
        !sc[i].is_number())
      return shape_error(p, "is not [x, y] with a numeric score");
    const double x = kp[i][0].get<double>(), y = kp[i][1].get<double>(), s = sc[i].get<double>();
    if (!std::isfinite(x + y + s) || std::fabs(x) > 1e30 || std::fabs(y) > 1e30) continue;  // stays missing
    dst[i] = {static_cast<float>(x), static_cast<float>(y), 0.0f,
              static_cast<float>(std::clamp(s, 0.0, 1e6))};
  }
  return {};
}

}  // namespace

core::Result<KeypointData> parse_mmpose_json(std::string_view text) {
  SIGNTS_ASSIGN_OR_RETURN(const json doc, parse_json(text));
  if (!doc.is_array()) return shape_error("/", "is not a list of frames");
  KeypointData out;
  make_wholebody_components(out);
  out.points.resize(doc.size() * out.point_count);
  for (std::size_t f = 0; f < doc.size(); ++f) {
    const std::string path = "/" + std::to_string(f);
    if (!doc[f].is_object() || !doc[f].contains("instances") || !doc[f]["instances"].is_array())
      return shape_error(path, "has no \"instances\" list");
    const json& inst = doc[f]["instances"];
    if (inst.empty()) continue;
    SIGNTS_RETURN_IF_ERROR(read_instance(inst[0], path + "/instances/0", &out.points[f * out.point_count]));
  }
  return out;
}

}  // namespace signts::import
