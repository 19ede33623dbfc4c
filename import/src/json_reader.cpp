// SPDX-License-Identifier: MIT
// OpenPose (--write_json, one file per frame), MMPose predictions and AlphaPose results JSON
// (docs/format/import.md §JSON). Syntax errors carry line:column; structural
// errors name the JSON path ("/people/0/pose_keypoints_2d/7").
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "person_choice.hpp"
#include "signts/import/keypoints.hpp"

namespace signts::import {
namespace {
using detail::BodyPoints;
using detail::choose_person;
using detail::last_center;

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

// Python's json.dump writes NaN, Infinity and -Infinity for floats that are not
// finite (MMPose's and many research tools' JSON with a lost point): not JSON.
// They are read as a number out of every range, which the readers take as a
// missing point (|v| >= 1e30). `grown` gets, for each replacement that made
// the text longer, its end in the new text (to give errors the file's place).
// A value the readers take: finite and under 1e30 (a NaN or Infinity token is read as 1e300).
bool in_range(double v) { return std::isfinite(v) && std::fabs(v) < 1e30; }

bool is_word_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.'; }

std::string replace_non_finite(std::string_view text, std::size_t& count, std::vector<std::size_t>& grown) {
  std::string out;
  out.reserve(text.size() + 16);
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      out += c;
      if (c == '\\' && i + 1 < text.size())
        out += text[++i];
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '"') {
      in_string = true;
      out += c;
      continue;
    }
    const bool starts = i == 0 || !is_word_char(text[i - 1]);
    const auto token = [&](std::string_view t) {
      return starts && text.substr(i, t.size()) == t &&
             (i + t.size() == text.size() || !is_word_char(text[i + t.size()]));
    };
    if (token("NaN")) {
      out += "1e300";  // 2 bytes longer
      grown.push_back(out.size());
      i += 2;
      ++count;
    } else if (token("Infinity")) {
      out += "1e300   ";
      i += 7;
      ++count;
    } else if (token("-Infinity")) {
      out += "-1e300   ";
      i += 8;
      ++count;
    } else {
      out += c;
    }
  }
  return out;
}

core::Result<json> parse_json(std::string_view text, std::size_t* non_finite = nullptr) {
  std::string replaced;
  std::vector<std::size_t> grown;
  const std::string_view original = text;
  if (non_finite &&
      (text.find("NaN") != std::string_view::npos || text.find("Infinity") != std::string_view::npos)) {
    std::size_t count = 0;
    replaced = replace_non_finite(text, count, grown);
    if (count > 0) {
      *non_finite += count;
      text = replaced;
    }
  }
  // A byte of the parsed text as a byte of the file.
  const auto file_byte = [&](std::size_t byte) {
    return byte -
           2 * static_cast<std::size_t>(std::upper_bound(grown.begin(), grown.end(), byte) - grown.begin());
  };
  try {
    return json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    std::string what = e.what();
    const auto cut = what.find("parse error");
    if (cut != std::string::npos) what = what.substr(cut);
    // The place is in the location already (file:line:column): not twice.
    if (const auto at = what.find(" at line "); at != std::string::npos)
      if (const auto colon = what.find(':', at); colon != std::string::npos) what.erase(at, colon - at);
    const std::size_t byte = e.byte > 0 ? e.byte - 1 : 0;
    const auto code = byte + 1 >= text.size() ? ErrorCode::Truncated : ErrorCode::Syntax;
    return core::Error(code, "JSON " + what, line_col(original, file_byte(byte)));
  } catch (const json::out_of_range& e) {  // a number too large for a double (error 406)
    std::string what = e.what();
    const auto quote = what.find('\'');
    const auto token =
        quote == std::string::npos ? std::string() : what.substr(quote + 1, what.size() - quote - 2);
    const auto at = token.empty() ? std::string_view::npos : text.find(token);
    return core::Error(ErrorCode::Syntax, "JSON number out of range",
                       line_col(original, at == std::string_view::npos ? 0 : file_byte(at)));
  }
}

core::Error shape_error(const std::string& path, const std::string& what) {
  return core::Error(ErrorCode::BadValue, "JSON " + path + ": " + what);
}

const char* const kBody25[25] = {
    "Nose", "Neck",    "RShoulder", "RElbow", "RWrist",  "LShoulder", "LElbow", "LWrist", "MidHip",
    "RHip", "RKnee",   "RAnkle",    "LHip",   "LKnee",   "LAnkle",    "REye",   "LEye",   "REar",
    "LEar", "LBigToe", "LSmallToe", "LHeel",  "RBigToe", "RSmallToe", "RHeel"};
// OpenPose's COCO model (18 points) and the MS COCO order (17 points, as
// tools that write OpenPose's layout with a COCO body model give it).
const char* const kCoco18[18] = {"Nose",   "Neck",   "RShoulder", "RElbow", "RWrist", "LShoulder",
                                 "LElbow", "LWrist", "RHip",      "RKnee",  "RAnkle", "LHip",
                                 "LKnee",  "LAnkle", "REye",      "LEye",   "REar",   "LEar"};
const char* const kCoco17[17] = {"nose",          "left_eye",       "right_eye",  "left_ear",    "right_ear",
                                 "left_shoulder", "right_shoulder", "left_elbow", "right_elbow", "left_wrist",
                                 "right_wrist",   "left_hip",       "right_hip",  "left_knee",   "right_knee",
                                 "left_ankle",    "right_ankle"};
const char* const kOpenPoseArrays[4] = {"pose_keypoints_2d", "face_keypoints_2d", "hand_left_keypoints_2d",
                                        "hand_right_keypoints_2d"};
// OpenPose --3d: the same arrays in 3-D (not read; counted where the 2-D one is empty).
const char* const kOpenPoseArrays3d[4] = {"pose_keypoints_3d", "face_keypoints_3d", "hand_left_keypoints_3d",
                                          "hand_right_keypoints_3d"};

core::Result<std::vector<float>> flat_numbers(const json& a, const std::string& path) {
  if (!a.is_array()) return shape_error(path, "is not an array");
  if (a.size() % 3 != 0)
    return shape_error(path, "holds " + std::to_string(a.size()) + " numbers, not a multiple of 3 (x, y, c)");
  std::vector<float> v;
  v.reserve(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!a[i].is_number()) return shape_error(path + "/" + std::to_string(i), "is not a number");
    const double d = a[i].get<double>();
    v.push_back(in_range(d) ? static_cast<float>(d) : std::numeric_limits<float>::quiet_NaN());
    // A point with a value that is not finite or out of range (NaN, Infinity) is missing.
    if (i % 3 == 2 && std::any_of(v.end() - 3, v.end(), [](float f) { return std::isnan(f); }))
      std::fill(v.end() - 3, v.end(), 0.0f);
  }
  return v;
}

void make_openpose_components(KeypointData& out, const std::vector<std::size_t>& sizes) {
  out.format = "openpose-json";
  out.dims = 2;
  for (int c = 0; c < 4; ++c) {
    KeypointComponent comp{kOpenPoseArrays[c], "XYC", {}, out.point_count};
    for (std::size_t i = 0; i < sizes[static_cast<std::size_t>(c)]; ++i)
      comp.points.push_back(c != 0           ? std::to_string(i)
                            : sizes[0] == 25 ? std::string(kBody25[i])
                            : sizes[0] == 18 ? std::string(kCoco18[i])
                            : sizes[0] == 17 ? std::string(kCoco17[i])
                                             : std::to_string(i));
    out.point_count += comp.points.size();
    out.components.push_back(std::move(comp));
  }
}

}  // namespace

core::Result<void> parse_openpose_frame(std::string_view text, KeypointData& out) {
  SIGNTS_ASSIGN_OR_RETURN(const json doc, parse_json(text, &out.non_finite_numbers));
  if (!doc.is_object() || !doc.contains("people") || !doc["people"].is_array())
    return shape_error("/", "is not an OpenPose frame (no \"people\" array)");
  std::vector<std::vector<float>> arrays(4);
  const json& people = doc["people"];
  // Every person's arrays, then the signer's (choose_person).
  std::vector<std::vector<std::vector<float>>> all(people.size(), std::vector<std::vector<float>>(4));
  std::vector<BodyPoints> bodies(people.size());
  bool only_3d = false;
  for (std::size_t p = 0; p < people.size(); ++p) {
    const std::string at = "/people/" + std::to_string(p);
    if (!people[p].is_object()) return shape_error(at, "is not an object");
    for (int c = 0; c < 4; ++c) {
      const auto three = people[p].find(kOpenPoseArrays3d[c]);
      const bool has_3d = three != people[p].end() && three->is_array() && !three->empty();
      if (!people[p].contains(kOpenPoseArrays[c])) {
        only_3d = only_3d || has_3d;
        continue;
      }
      SIGNTS_ASSIGN_OR_RETURN(all[p][static_cast<std::size_t>(c)],
                              flat_numbers(people[p][kOpenPoseArrays[c]], at + "/" + kOpenPoseArrays[c]));
      only_3d = only_3d || (has_3d && all[p][static_cast<std::size_t>(c)].empty());
    }
    const auto& body = all[p][0];
    for (std::size_t i = 0; i + 2 < body.size(); i += 3)
      bodies[p].p.push_back({body[i], body[i + 1], body[i + 2]});
  }
  if (only_3d) ++out.frames_3d_only;
  std::size_t chosen = 0;
  if (people.size() > 1) {
    const std::size_t frames = out.frame_count();
    chosen = choose_person(
        bodies, out.components.empty() ? std::nullopt : last_center(out, frames, out.components[0]));
  }
  if (!people.empty()) arrays = std::move(all[chosen]);
  const std::string chosen_at = "/people/" + std::to_string(chosen) + "/";
  // The layout: the first frame with arrays fixes it (frames before it saw
  // nobody and are laid out again, all missing).
  bool resized = false;
  for (std::size_t c = 0; c < 4 && !out.components.empty(); ++c)
    resized |= !arrays[c].empty() && arrays[c].size() != out.components[c].points.size() * 3;
  if (out.components.empty() ||
      (resized && std::all_of(out.points.begin(), out.points.end(),
                              [](const Keypoint& k) { return k.confidence <= 0; }))) {
    const std::size_t frames = out.frame_count();
    std::vector<std::size_t> sizes = {25, 70, 21, 21};
    for (std::size_t c = 0; c < 4; ++c)
      if (!arrays[c].empty())
        sizes[c] = arrays[c].size() / 3;
      else if (!out.components.empty())
        sizes[c] = out.components[c].points.size();
    out.components.clear();
    out.point_count = 0;
    make_openpose_components(out, sizes);
    out.points.assign(frames * out.point_count, Keypoint{});
  }
  const std::size_t base = out.points.size();
  out.points.resize(base + out.point_count);
  for (std::size_t c = 0; c < 4; ++c) {
    const auto& comp = out.components[c];
    if (arrays[c].empty()) continue;  // absent or empty: all missing
    if (arrays[c].size() != comp.points.size() * 3)
      return shape_error(chosen_at + kOpenPoseArrays[c], "holds " + std::to_string(arrays[c].size() / 3) +
                                                             " points, earlier frames " +
                                                             std::to_string(comp.points.size()));
    for (std::size_t i = 0; i < comp.points.size(); ++i) {
      Keypoint& k = out.points[base + comp.first + i];
      k = {arrays[c][3 * i], arrays[c][3 * i + 1], 0.0f, std::max(0.0f, arrays[c][3 * i + 2])};
    }
  }
  return {};
}

namespace {

// The keypoint sets of an instance, by its number of points: COCO-WholeBody
// (133: body 23, face 68, hands 21 + 21), Halpe (136: body 26, face 68, hands;
// 26: the body alone), COCO (17: the body alone). The body's first 17 points are
// COCO's in every one of them. Empty for another count.
std::vector<std::pair<const char*, std::size_t>> keypoint_sets(std::size_t n) {
  switch (n) {
    case 133:
      return {{"BODY", 23}, {"FACE", 68}, {"LEFT_HAND", 21}, {"RIGHT_HAND", 21}};
    case 136:
      return {{"BODY", 26}, {"FACE", 68}, {"LEFT_HAND", 21}, {"RIGHT_HAND", 21}};
    case 26:
      return {{"BODY", 26}};
    case 17:
      return {{"BODY", 17}};
    default:
      return {};
  }
}
constexpr const char* kKeypointCounts =
    "133 (COCO-WholeBody), 136 (Halpe), 26 (Halpe body) or 17 (COCO body)";

void make_wholebody_components(KeypointData& out, std::size_t n, const char* format) {
  out.format = format;
  out.dims = 2;
  out.components.clear();
  out.point_count = 0;
  for (const auto& [name, count] : keypoint_sets(n)) {
    KeypointComponent c{name, "XYC", {}, out.point_count};
    for (std::size_t i = 0; i < count; ++i)
      c.points.push_back(std::string(name) == "BODY" && i < 17 ? std::string(kCoco17[i])
                                                               : std::string(name) + "_" + std::to_string(i));
    out.point_count += count;
    out.components.push_back(std::move(c));
  }
}

void put_point(double x, double y, double s, Keypoint& k) {
  if (!in_range(x) || !in_range(y) || !in_range(s)) return;  // stays missing
  k = {static_cast<float>(x), static_cast<float>(y), 0.0f, static_cast<float>(std::clamp(s, 0.0, 1e6))};
}

core::Result<void> read_instance(const json& inst, const std::string& path, std::size_t n, Keypoint* dst) {
  if (!inst.is_object()) return shape_error(path, "is not an object");
  if (!inst.contains("keypoints")) return shape_error(path, "has no \"keypoints\"");
  if (!inst.contains("keypoint_scores")) return shape_error(path, "has no \"keypoint_scores\"");
  const json& kp = inst["keypoints"];
  const json& sc = inst["keypoint_scores"];
  if (!kp.is_array() || !sc.is_array() || kp.size() != n || sc.size() != n)
    return shape_error(path, "keypoints/keypoint_scores are not " + std::to_string(n) +
                                 " entries, as in the first instance");
  for (std::size_t i = 0; i < n; ++i) {
    const std::string p = path + "/keypoints/" + std::to_string(i);
    if (!kp[i].is_array() || kp[i].size() < 2 || !kp[i][0].is_number() || !kp[i][1].is_number() ||
        !sc[i].is_number())
      return shape_error(p, "is not [x, y] with a numeric score");
    put_point(kp[i][0].get<double>(), kp[i][1].get<double>(), sc[i].get<double>(), dst[i]);
  }
  return {};
}

// AlphaPose results (--format default): one entry per detected person,
// {"image_id", "keypoints": [x, y, score, ...], "score"}. Frames are the
// images, placed by the numbers in their names (detail::frames_by_number: an
// image without a person stays a missing frame), else in order of first
// appearance; in each, the signer (choose_person; in the first image with
// people, the highest "score").
core::Result<KeypointData> parse_alphapose(const json& doc) {
  KeypointData out;
  std::size_t n = 0;
  std::vector<std::string> ids;                // in order of first appearance
  std::vector<std::vector<std::size_t>> seen;  // per image: its entries
  std::vector<double> score(doc.size(), 0.0);  // per entry: AlphaPose's score
  for (std::size_t e = 0; e < doc.size(); ++e) {
    const json& d = doc[e];
    const std::string path = "/" + std::to_string(e);
    if (!d.is_object() || !d.contains("image_id") || !d.contains("keypoints") || !d["keypoints"].is_array())
      return shape_error(path, "has no \"image_id\" and \"keypoints\" (AlphaPose results)");
    const json& kp = d["keypoints"];
    if (n == 0) {
      if (kp.size() % 3 != 0 || keypoint_sets(kp.size() / 3).empty())
        return shape_error(path + "/keypoints",
                           "holds " + std::to_string(kp.size()) + " numbers, not 3 x " + kKeypointCounts);
      n = kp.size() / 3;
    } else if (kp.size() != 3 * n) {
      return shape_error(path + "/keypoints", "holds " + std::to_string(kp.size()) +
                                                  " numbers, earlier entries " + std::to_string(3 * n));
    }
    const std::string id =
        d["image_id"].is_string() ? d["image_id"].get<std::string>() : d["image_id"].dump();
    if (d.contains("score") && d["score"].is_number()) {
      const double v = d["score"].get<double>();
      score[e] = in_range(v) ? v : 0.0;  // NaN (1e300 here) wins nothing
    }
    const auto it = std::find(ids.begin(), ids.end(), id);
    if (it == ids.end()) {
      ids.push_back(id);
      seen.push_back({e});
    } else {
      seen[static_cast<std::size_t>(it - ids.begin())].push_back(e);
    }
  }
  make_wholebody_components(out, n == 0 ? 17 : n, "alphapose-json");
  std::vector<std::size_t> frame(ids.size());
  for (std::size_t i = 0; i < frame.size(); ++i) frame[i] = i;
  if (const auto by_number = detail::frames_by_number(ids)) frame = *by_number;
  const std::size_t frames = ids.empty() ? 0 : *std::max_element(frame.begin(), frame.end()) + 1;
  out.points.assign(frames * out.point_count, Keypoint{});
  const std::size_t body_points = out.components[0].points.size();
  auto body_of = [&](std::size_t entry) {
    BodyPoints b;
    const json& kp = doc[entry]["keypoints"];
    // As put_point() takes them: a point with a value out of range (a NaN or
    // Infinity token, read as 1e300) is unseen, and does not move the centre.
    const auto value = [&](std::size_t j) { return kp[j].is_number() ? kp[j].get<double>() : 0.0; };
    for (std::size_t k = 0; k < body_points; ++k) {
      const double x = value(3 * k), y = value(3 * k + 1), c = value(3 * k + 2);
      const bool ok = in_range(x) && in_range(y) && in_range(c);
      b.p.push_back({ok ? x : 0.0, ok ? y : 0.0, ok ? c : 0.0});
    }
    return b;
  };
  // Images in frame order, so that each choice sees the frames before it.
  std::vector<std::size_t> order(ids.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return frame[a] < frame[b]; });
  for (const std::size_t i : order) {
    const auto& entries = seen[i];
    std::size_t chosen = entries.front();
    if (entries.size() > 1) {
      if (const auto before = last_center(out, frame[i], out.components[0])) {
        std::vector<BodyPoints> bodies;
        for (const std::size_t e : entries) bodies.push_back(body_of(e));
        chosen = entries[choose_person(bodies, before)];
      } else {
        chosen = *std::max_element(entries.begin(), entries.end(),
                                   [&](std::size_t a, std::size_t b) { return score[a] < score[b]; });
      }
    }
    const json& kp = doc[chosen]["keypoints"];
    for (std::size_t k = 0; k < n; ++k) {
      if (!kp[3 * k].is_number() || !kp[3 * k + 1].is_number() || !kp[3 * k + 2].is_number())
        return shape_error("/" + std::to_string(chosen) + "/keypoints/" + std::to_string(3 * k),
                           "is not a number triple (x, y, score)");
      put_point(kp[3 * k].get<double>(), kp[3 * k + 1].get<double>(), kp[3 * k + 2].get<double>(),
                out.points[frame[i] * out.point_count + k]);
    }
  }
  return out;
}

}  // namespace

core::Result<KeypointData> parse_mmpose_json(std::string_view text) {
  std::size_t non_finite = 0;
  SIGNTS_ASSIGN_OR_RETURN(json doc, parse_json(text, &non_finite));
  // MMPose 1.x demos write {"meta_info": {...}, "instance_info": LIST}: for a
  // video the list of {"frame_id", "instances"}, for an image the instances.
  if (doc.is_object() && doc.contains("instance_info")) {
    json info = std::move(doc["instance_info"]);
    if (!info.is_array()) return shape_error("/instance_info", "is not a list");
    if (!info.empty() && info[0].is_object() && !info[0].contains("instances") &&
        info[0].contains("keypoints"))
      info = json::array({json{{"frame_id", 0}, {"instances", std::move(info)}}});
    doc = std::move(info);
  } else if (doc.is_object()) {
    return shape_error("/", "is neither an MMPose predictions list nor an object with \"instance_info\"");
  }
  if (!doc.is_array()) return shape_error("/", "is not a list of frames");
  if (!doc.empty() && doc[0].is_object() && doc[0].contains("image_id")) {
    auto r = parse_alphapose(doc);
    if (r) r->non_finite_numbers = non_finite;
    return r;
  }
  // The instances' size: the first instance's keypoint count.
  std::size_t n = 133;
  for (std::size_t f = 0; f < doc.size(); ++f)
    if (doc[f].is_object() && doc[f].contains("instances") && doc[f]["instances"].is_array() &&
        !doc[f]["instances"].empty()) {
      const json& i0 = doc[f]["instances"][0];
      if (i0.is_object() && i0.contains("keypoints") && i0["keypoints"].is_array()) {
        n = i0["keypoints"].size();
        if (keypoint_sets(n).empty())
          return shape_error("/" + std::to_string(f) + "/instances/0/keypoints",
                             "holds " + std::to_string(n) + " points, not " + kKeypointCounts);
      }
      break;
    }
  KeypointData out;
  make_wholebody_components(out, n, "mmpose-json");
  out.points.resize(doc.size() * out.point_count);
  for (std::size_t f = 0; f < doc.size(); ++f) {
    const std::string path = "/" + std::to_string(f);
    if (!doc[f].is_object() || !doc[f].contains("instances") || !doc[f]["instances"].is_array())
      return shape_error(path, "has no \"instances\" list");
    const json& inst = doc[f]["instances"];
    if (inst.empty()) continue;
    Keypoint* dst = &out.points[f * out.point_count];
    if (inst.size() == 1) {
      SIGNTS_RETURN_IF_ERROR(read_instance(inst[0], path + "/instances/0", n, dst));
      continue;
    }
    // Several people: each read once, then the signer's copied in (choose_person).
    std::vector<std::vector<Keypoint>> read(inst.size(), std::vector<Keypoint>(out.point_count));
    std::vector<BodyPoints> bodies;
    for (std::size_t i = 0; i < inst.size(); ++i) {
      SIGNTS_RETURN_IF_ERROR(
          read_instance(inst[i], path + "/instances/" + std::to_string(i), n, read[i].data()));
      bodies.push_back(BodyPoints::of(read[i].data(), out.components[0].points.size()));
    }
    const auto& signer = read[choose_person(bodies, last_center(out, f, out.components[0]))];
    std::copy(signer.begin(), signer.end(), dst);
  }
  out.non_finite_numbers = non_finite;
  return out;
}

}  // namespace signts::import
