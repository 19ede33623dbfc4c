// SPDX-License-Identifier: MIT
// BVH reader: docs/format/import.md §BVH. Recursive descent over the
// HIERARCHY, then one data line per frame. Every error has line:column.
#include <algorithm>
#include <cmath>
#include <glm/mat3x3.hpp>

#include "signts/import/bvh.hpp"
#include "text_tokens.hpp"

namespace signts::import {
namespace {

using core::ErrorCode;
using detail::error_at;
using detail::quoted;
using detail::Token;
using detail::Tokenizer;

constexpr std::size_t kMaxJoints = 4096;
constexpr int kMaxDepth = 256;

// Half a unit of the last decimal written in a number ("0.016667": 5e-7,
// "1.5e-2": 5e-4, "25": 0.5): how far the value it stands for may lie.
double rounding_of(std::string_view number) {
  const std::size_t e = number.find_first_of("eE");
  const std::string_view mantissa = number.substr(0, e);
  const std::size_t dot = mantissa.find('.');
  const int decimals = dot == std::string_view::npos ? 0 : static_cast<int>(mantissa.size() - dot - 1);
  double exponent = 0;
  if (e != std::string_view::npos && !detail::parse_number(number.substr(e + 1), exponent)) exponent = 0;
  return 0.5 * std::pow(10.0, std::clamp(exponent, -300.0, 300.0) - decimals);
}

class BvhParser {
 public:
  explicit BvhParser(std::string_view text)
      : tok_(text), lines_(1 + static_cast<std::uint64_t>(std::count(text.begin(), text.end(), '\n'))) {}
  core::Result<BvhData> run();

 private:
  core::Result<void> expect(std::string_view word);
  core::Result<glm::dvec3> read_offset();
  core::Result<void> read_channels(BvhJoint& joint);
  core::Result<void> read_joint(int parent, int depth, const Token& keyword);
  core::Result<void> read_end_site(int joint);
  core::Result<void> read_motion_header();
  core::Result<void> read_frames();

  Tokenizer tok_;
  BvhData out_;
  std::uint64_t declared_frames_ = 0;
  std::uint64_t lines_;  // lines in the text: bounds the frames of a hierarchy without channels
};

core::Result<void> BvhParser::expect(std::string_view word) {
  const Token t = tok_.next();
  if (t.text != word) {
    const auto code = t.at_end() ? ErrorCode::Truncated : ErrorCode::Syntax;
    return error_at(code, t, "expected '" + std::string(word) + "', found " + quoted(t));
  }
  return {};
}

core::Result<glm::dvec3> BvhParser::read_offset() {
  SIGNTS_RETURN_IF_ERROR(expect("OFFSET"));
  glm::dvec3 v{0.0};
  for (int i = 0; i < 3; ++i) {
    const Token t = tok_.next();
    if (t.at_end()) return error_at(ErrorCode::Truncated, t, "file ends inside OFFSET");
    if (!detail::parse_number(t.text, v[i]))
      return error_at(ErrorCode::Syntax, t, "OFFSET value " + quoted(t) + " is not a number");
  }
  return v;
}

bool channel_from_name(std::string_view s, BvhChannel& c) {
  static constexpr std::string_view kNames[6] = {"Xposition", "Yposition", "Zposition",
                                                 "Xrotation", "Yrotation", "Zrotation"};
  for (int i = 0; i < 6; ++i) {
    // Some writers capitalise differently ("XPosition"): compare case-insensitively.
    if (s.size() != kNames[i].size()) continue;
    bool same = true;
    for (std::size_t k = 0; k < s.size(); ++k) same = same && (s[k] | 0x20) == (kNames[i][k] | 0x20);
    if (same) {
      c = static_cast<BvhChannel>(i);
      return true;
    }
  }
  return false;
}

core::Result<void> BvhParser::read_channels(BvhJoint& joint) {
  SIGNTS_RETURN_IF_ERROR(expect("CHANNELS"));
  const Token n = tok_.next();
  std::uint64_t count = 0;
  if (n.at_end()) return error_at(ErrorCode::Truncated, n, "file ends inside CHANNELS");
  if (!detail::parse_count(n.text, 6, count))
    return error_at(ErrorCode::BadCount, n, "channel count " + quoted(n) + " is not 0..6");
  for (std::uint64_t i = 0; i < count; ++i) {
    const Token t = tok_.next();
    BvhChannel c{};
    if (t.at_end()) return error_at(ErrorCode::Truncated, t, "file ends inside CHANNELS");
    if (!channel_from_name(t.text, c))
      return error_at(ErrorCode::Syntax, t,
                      "unknown channel " + quoted(t) + " (CHANNELS says " + std::to_string(count) + ")");
    // Twice the same axis (Zrotation Zrotation Yrotation) leaves one turn
    // undefined: it was read as given, a rotation without its third axis.
    if (std::find(joint.channels.begin(), joint.channels.end(), c) != joint.channels.end())
      return error_at(ErrorCode::BadValue, t,
                      "channel " + quoted(t) + " is given twice in one joint's CHANNELS");
    joint.channels.push_back(c);
  }
  joint.first_channel = out_.channel_count;
  out_.channel_count += joint.channels.size();
  return {};
}

core::Result<void> BvhParser::read_end_site(int joint) {
  SIGNTS_RETURN_IF_ERROR(expect("Site"));
  SIGNTS_RETURN_IF_ERROR(expect("{"));
  SIGNTS_ASSIGN_OR_RETURN(const glm::dvec3 off, read_offset());
  SIGNTS_RETURN_IF_ERROR(expect("}"));
  out_.joints[static_cast<std::size_t>(joint)].end_site = off;
  return {};
}

core::Result<void> BvhParser::read_joint(int parent, int depth, const Token& keyword) {
  if (depth > kMaxDepth) return error_at(ErrorCode::BadCount, keyword, "joints nested deeper than 256");
  if (out_.joints.size() >= kMaxJoints)
    return error_at(ErrorCode::BadCount, keyword, "more than 4096 joints");
  const Token name = tok_.next();
  if (name.at_end()) return error_at(ErrorCode::Truncated, name, "file ends before the joint name");
  if (name.text == "{") return error_at(ErrorCode::Syntax, name, "joint has no name");
  // Names may hold blanks ("Bip01 L Forearm"): the rest of the line up to a '{'.
  std::string_view full = name.text;
  for (Token t = tok_.peek_on_line(); !t.at_end() && t.text != "{"; t = tok_.peek_on_line()) {
    tok_.next_on_line();
    full =
        std::string_view(full.data(), static_cast<std::size_t>(t.text.data() + t.text.size() - full.data()));
  }
  BvhJoint joint;
  joint.name = std::string(full);
  joint.parent = parent;
  joint.line = keyword.line;
  SIGNTS_RETURN_IF_ERROR(expect("{"));
  SIGNTS_ASSIGN_OR_RETURN(joint.offset, read_offset());
  // A joint without CHANNELS has none, starting where the next joint's start
  // (it kept 0: found by the bvh fuzz target).
  joint.first_channel = out_.channel_count;
  if (tok_.peek().text == "CHANNELS") SIGNTS_RETURN_IF_ERROR(read_channels(joint));
  const int index = static_cast<int>(out_.joints.size());
  out_.joints.push_back(std::move(joint));
  for (;;) {
    const Token t = tok_.next();
    if (t.text == "}") return {};
    if (t.text == "JOINT") {
      SIGNTS_RETURN_IF_ERROR(read_joint(index, depth + 1, t));
    } else if (t.text == "End") {
      SIGNTS_RETURN_IF_ERROR(read_end_site(index));
    } else {
      const auto code = t.at_end() ? ErrorCode::Truncated : ErrorCode::Syntax;
      return error_at(code, t, "expected JOINT, End Site or '}', found " + quoted(t));
    }
  }
}

core::Result<void> BvhParser::read_motion_header() {
  // "Frames: N" (also "Frames:N"), then "Frame Time: dt".
  Token t = tok_.next();
  std::string_view count_text;
  if (t.text.starts_with("Frames:") && t.text.size() > 7) {
    count_text = t.text.substr(7);
  } else {
    if (t.text != "Frames:")
      return error_at(t.at_end() ? ErrorCode::Truncated : ErrorCode::Syntax, t,
                      "expected 'Frames:', found " + quoted(t));
    t = tok_.next();
    count_text = t.text;
  }
  if (!detail::parse_count(count_text, 100'000'000, declared_frames_))
    return error_at(t.at_end() ? ErrorCode::Truncated : ErrorCode::BadCount, t,
                    "frame count " + quoted(t) + " is not a number 0..100000000");
  SIGNTS_RETURN_IF_ERROR(expect("Frame"));
  // "Frame Time: dt" (also "Frame Time:dt", as "Frames:N").
  t = tok_.next();
  std::string_view time_text;
  if (t.text.starts_with("Time:") && t.text.size() > 5) {
    time_text = t.text.substr(5);
  } else {
    if (t.text != "Time:")
      return error_at(t.at_end() ? ErrorCode::Truncated : ErrorCode::Syntax, t,
                      "expected 'Time:', found " + quoted(t));
    t = tok_.next();
    time_text = t.text;
  }
  if (t.at_end()) return error_at(ErrorCode::Truncated, t, "file ends before the frame time");
  out_.frame_time_rounding_s = rounding_of(time_text);
  if (!detail::parse_number(time_text, out_.frame_time_s))
    return error_at(ErrorCode::Syntax, t, "frame time " + quoted(t) + " is not a number");
  // At most 1000 fps, as a BAF clip holds (docs/format/baf.md).
  if (!(out_.frame_time_s >= 0.001 - 1e-12 && out_.frame_time_s < 3600))
    return error_at(ErrorCode::BadValue, t,
                    "frame time " + quoted(t) + " is not in [0.001, 3600) seconds (1000 fps at most)");
  tok_.skip_line();
  return {};
}

core::Result<void> BvhParser::read_frames() {
  const std::size_t n = out_.channel_count;
  // Without channels a frame line holds nothing, but it is still one line per
  // frame: a count beyond the lines left is not trusted (importers allocate per frame).
  if (n == 0 && declared_frames_ > lines_ - std::min<std::uint64_t>(lines_, tok_.line()) + 1)
    return error_at(ErrorCode::Truncated, Token{{}, tok_.line(), tok_.column()},
                    "'Frames: " + std::to_string(declared_frames_) + "' but only " +
                        std::to_string(lines_ - std::min<std::uint64_t>(lines_, tok_.line()) + 1) +
                        " lines follow (a hierarchy without channels still has one line per frame)");
  while (!tok_.at_end()) {
    if (n > 0 && tok_.peek_on_line().at_end()) {  // a blank line between frames (Blender skips them)
      tok_.skip_line();
      continue;
    }
    Token first = tok_.peek();
    if (out_.frame_count >= declared_frames_)
      return error_at(ErrorCode::BadCount, first,
                      "more frame lines than 'Frames: " + std::to_string(declared_frames_) + "'");
    out_.frame_line.push_back(first.line);
    for (std::size_t i = 0; i < n; ++i) {
      const Token t = tok_.next_on_line();
      double v = 0;
      if (t.at_end() && tok_.at_end())  // the file is cut in the middle of a frame line
        return error_at(ErrorCode::Truncated, t,
                        "the file ends inside frame " + std::to_string(out_.frame_count) + " (" +
                            std::to_string(i) + " of its " + std::to_string(n) + " values), after " +
                            std::to_string(out_.frame_count) + " of " + std::to_string(declared_frames_) +
                            " frames");
      if (t.at_end())
        return error_at(ErrorCode::BadCount, t,
                        "frame " + std::to_string(out_.frame_count) + " has " + std::to_string(i) +
                            " values, the hierarchy has " + std::to_string(n) + " channels");
      if (!detail::parse_number(t.text, v) || std::fabs(v) > 3.0e38)
        return error_at(ErrorCode::Syntax, t, "value " + quoted(t) + " is not a number");
      out_.values.push_back(static_cast<float>(v));
    }
    const Token extra = tok_.next_on_line();
    if (!extra.at_end())
      return error_at(
          ErrorCode::BadCount, extra,
          "frame " + std::to_string(out_.frame_count) + " has more than " + std::to_string(n) + " values");
    tok_.skip_line();
    ++out_.frame_count;
    if (n == 0) break;  // a hierarchy without channels has no frame values to read
  }
  if (n == 0) out_.frame_count = static_cast<std::size_t>(declared_frames_);
  if (out_.frame_count < declared_frames_)
    return error_at(ErrorCode::Truncated, Token{{}, tok_.line(), tok_.column()},
                    "file ends after " + std::to_string(out_.frame_count) + " of " +
                        std::to_string(declared_frames_) + " frames");
  return {};
}

core::Result<BvhData> BvhParser::run() {
  SIGNTS_RETURN_IF_ERROR(expect("HIERARCHY"));
  for (;;) {
    const Token t = tok_.next();
    if (t.text == "ROOT") {
      SIGNTS_RETURN_IF_ERROR(read_joint(-1, 0, t));
    } else if (t.text == "MOTION") {
      break;
    } else {
      const auto code = t.at_end() ? ErrorCode::Truncated : ErrorCode::Syntax;
      return error_at(code, t, "expected ROOT or MOTION, found " + quoted(t));
    }
  }
  if (out_.joints.empty())
    return core::Error(ErrorCode::BadCount, "hierarchy has no joints", core::Location::at_line(tok_.line()));
  SIGNTS_RETURN_IF_ERROR(read_motion_header());
  SIGNTS_RETURN_IF_ERROR(read_frames());
  return std::move(out_);
}

}  // namespace

int BvhData::find(std::string_view joint_name) const {
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == joint_name) return static_cast<int>(i);
  return -1;
}

core::Result<BvhData> parse_bvh(std::string_view text) {
  // A UTF-8 byte order mark before HIERARCHY (import.md §1) is skipped.
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
  // Classic Mac OS line ends (CR alone): read as lines, so that a frame is a
  // line and an error names its line.
  if (text.find('\n') == std::string_view::npos && text.find('\r') != std::string_view::npos) {
    std::string lf(text);
    std::replace(lf.begin(), lf.end(), '\r', '\n');
    return BvhParser(lf).run();
  }
  return BvhParser(text).run();
}

glm::dmat3 axis_rotation(BvhChannel axis, double degrees) {
  const double a = degrees * (3.14159265358979323846 / 180.0);
  const double c = std::cos(a), s = std::sin(a);
  glm::dmat3 m(1.0);  // m[col][row]
  switch (axis) {
    case BvhChannel::XRotation:
      m[1][1] = c;
      m[2][1] = -s;
      m[1][2] = s;
      m[2][2] = c;
      break;
    case BvhChannel::YRotation:
      m[0][0] = c;
      m[2][0] = s;
      m[0][2] = -s;
      m[2][2] = c;
      break;
    case BvhChannel::ZRotation:
      m[0][0] = c;
      m[1][0] = -s;
      m[0][1] = s;
      m[1][1] = c;
      break;
    default:
      break;
  }
  return m;
}

glm::dmat3 bvh_local_rotation(const BvhData& bvh, std::size_t j, std::span<const float> frame) {
  const BvhJoint& joint = bvh.joints[j];
  glm::dmat3 r(1.0);
  for (std::size_t k = 0; k < joint.channels.size(); ++k) {
    const BvhChannel c = joint.channels[k];
    if (c >= BvhChannel::XRotation) r = r * axis_rotation(c, frame[joint.first_channel + k]);
  }
  return r;
}

glm::dvec3 bvh_local_translation(const BvhData& bvh, std::size_t j, std::span<const float> frame) {
  const BvhJoint& joint = bvh.joints[j];
  glm::dvec3 t = joint.offset;
  for (std::size_t k = 0; k < joint.channels.size(); ++k) {
    const auto c = static_cast<int>(joint.channels[k]);
    if (c < 3) t[c] = frame[joint.first_channel + k];
  }
  return t;
}

}  // namespace signts::import
