// SPDX-License-Identifier: MIT
// Built-in rig maps and the mapping-file parser (docs/format/import.md §Mapping file).
#include "signts/import/rig_map.hpp"

#include <algorithm>
#include <set>

#include "signts/codec/skeleton.hpp"
#include "text_tokens.hpp"

namespace signts::import {
namespace {

using core::ErrorCode;
using detail::error_at;
using detail::quoted;
using detail::Token;

bool has(const std::vector<std::string>& names, std::string_view n) {
  return std::find(names.begin(), names.end(), n) != names.end();
}

void add_fingers(RigMap& m, const std::string& ours, const char* const (&src)[5][4]) {
  static const char* kFingers[5] = {"thumb", "index", "middle", "ring", "little"};
  for (int f = 0; f < 5; ++f)
    for (int s = 0; s < 4; ++s)
      if (src[f][s] != nullptr)
        m.entries.push_back({ours + kFingers[f] + std::to_string(s + 1), src[f][s], {}});
}

// ManipNet hand rig: WRIST root, thumb CMC_FE/CMC_AA/MCP_FE/IP_FE, fingers MCP/PIP/DIP.
// Our finger bone 1 (metacarpal) stays rigid with the wrist.
RigMap manipnet_map(bool left) {
  static const char* const kSrc[5][4] = {{"THUMB_CMC_FE", "THUMB_CMC_AA", "THUMB_MCP_FE", "THUMB_IP_FE"},
                                         {nullptr, "INDEX_MCP", "INDEX_PIP_FE", "INDEX_DIP_FE"},
                                         {nullptr, "MIDDLE_MCP", "MIDDLE_PIP_FE", "MIDDLE_DIP_FE"},
                                         {nullptr, "RING_MCP", "RING_PIP_FE", "RING_DIP_FE"},
                                         {nullptr, "PINKY_MCP", "PINKY_PIP_FE", "PINKY_DIP_FE"}};
  RigMap m;
  m.name = left ? "manipnet-left" : "manipnet-right";
  m.pin_root = true;
  const std::string p = left ? "l_" : "r_";
  m.entries.push_back({p + "wrist", "WRIST", {}});
  add_fingers(m, p, kSrc);
  return m;
}

// iClone Character Creator (CC_Base) rig as in the CMU conversions: twist and
// share bones are not mapped (they follow their parents).
RigMap cc_base_map() {
  RigMap m;
  m.name = "cc-base";
  const std::pair<const char*, const char*> kBody[] = {
      {"pelvis", "CC_Base_Hip"},    {"spine_lower", "CC_Base_Waist"}, {"spine_upper", "CC_Base_Spine01"},
      {"chest", "CC_Base_Spine02"}, {"neck", "CC_Base_NeckTwist01"},  {"head", "CC_Base_Head"}};
  for (const auto& [ours, src] : kBody) m.entries.push_back({ours, src, {}});
  for (int side = 0; side < 2; ++side) {
    const std::string p = side == 0 ? "l_" : "r_";
    const std::string s = std::string("CC_Base_") + (side == 0 ? "L_" : "R_");
    const std::pair<const char*, const char*> kLimb[] = {{"clavicle", "Clavicle"}, {"upper_arm", "Upperarm"},
                                                         {"forearm", "Forearm"},   {"wrist", "Hand"},
                                                         {"thigh", "Thigh"},       {"shin", "Calf"}};
    for (const auto& [ours, src] : kLimb) m.entries.push_back({p + ours, s + src, {}});
    static const char* const kFingers[5] = {"Thumb", "Index", "Mid", "Ring", "Pinky"};
    static const char* const kOurs[5] = {"thumb", "index", "middle", "ring", "little"};
    for (int f = 0; f < 5; ++f)
      for (int k = 1; k <= 3; ++k)
        m.entries.push_back({p + kOurs[f] + std::to_string(k + 1), s + kFingers[f] + std::to_string(k), {}});
  }
  return m;
}

// Our own export (format_bvh): joint names are our bone names.
RigMap signts_map() {
  RigMap m;
  m.name = "signts-78";
  m.positions = true;
  m.signts_rest = true;
  for (const auto& b : codec::Skeleton::standard().bones) m.entries.push_back({b.name, b.name, {}});
  return m;
}

bool contains_ci(std::string_view text, std::string_view word) {
  auto lower = [](char c) { return static_cast<char>(c >= 'A' && c <= 'Z' ? c + 32 : c); };
  for (std::size_t i = 0; i + word.size() <= text.size(); ++i) {
    bool same = true;
    for (std::size_t k = 0; k < word.size() && same; ++k) same = lower(text[i + k]) == word[k];
    if (same) return true;
  }
  return false;
}

core::Result<void> parse_map_line(detail::Tokenizer& tok, const Token& key, RigMap& m,
                                  std::set<std::string>& seen) {
  const Token a = tok.next_on_line();
  if (a.at_end()) return error_at(ErrorCode::Syntax, a, "'" + std::string(key.text) + "' needs a value");
  if (key.text == "rig") {
    m.name = std::string(a.text);
  } else if (key.text == "option") {
    if (a.text == "pin_root")
      m.pin_root = true;
    else if (a.text == "positions")
      m.positions = true;
    else if (a.text == "signts_rest")
      m.signts_rest = true;
    else if (a.text == "fixed_root")
      m.root_motion = false;
    else
      return error_at(ErrorCode::BadValue, a,
                      "unknown option " + quoted(a) + " (pin_root, positions, signts_rest, fixed_root)");
  } else if (key.text == "bone") {
    if (codec::Skeleton::standard().find(a.text) < 0)
      return error_at(ErrorCode::BadValue, a, "no bone named " + quoted(a) + " in the 78-bone skeleton");
    if (!seen.insert(std::string(a.text)).second)
      return error_at(ErrorCode::BadValue, a, "bone " + quoted(a) + " mapped twice");
    bool closed = true;
    const Token j = tok.next_quoted_on_line(closed);
    if (!closed) return error_at(ErrorCode::Syntax, j, "joint name has no closing '\"'");
    if (j.at_end()) return error_at(ErrorCode::Syntax, j, "bone " + quoted(a) + " needs a source joint name");
    const Token tip = tok.next_quoted_on_line(closed);
    if (!closed) return error_at(ErrorCode::Syntax, tip, "tip joint name has no closing '\"'");
    m.entries.push_back({std::string(a.text), std::string(j.text), std::string(tip.text)});
  } else {
    return error_at(ErrorCode::Syntax, key, "unknown keyword " + quoted(key) + " (rig, bone, option)");
  }
  const Token extra = tok.next_on_line();
  if (!extra.at_end() && !extra.text.starts_with("#"))
    return error_at(ErrorCode::Syntax, extra, "unexpected " + quoted(extra));
  return {};
}

}  // namespace

core::Result<RigMap> parse_rig_map(std::string_view text) {
  RigMap m;
  m.name = "user-map";
  std::set<std::string> seen;
  detail::Tokenizer tok(text);
  for (;;) {
    const Token key = tok.next();
    if (key.at_end()) break;
    if (key.text.starts_with("#")) {
      tok.skip_line();
      continue;
    }
    SIGNTS_RETURN_IF_ERROR(parse_map_line(tok, key, m, seen));
    tok.skip_line();
  }
  if (m.entries.empty())
    return core::Error(ErrorCode::BadCount, "mapping file maps no bone", core::Location::at_line(1));
  return m;
}

core::Result<RigMap> builtin_rig_map(const std::vector<std::string>& names, std::string_view hint) {
  if (has(names, "pelvis") && has(names, "l_wrist") && has(names, "face_chin")) return signts_map();
  if (has(names, "CC_Base_Hip") && has(names, "CC_Base_L_Upperarm")) return cc_base_map();
  if (has(names, "WRIST") && has(names, "INDEX_MCP") && has(names, "THUMB_CMC_FE"))
    return manipnet_map(!contains_ci(hint, "right"));
  return core::Error(ErrorCode::NotFound, "no built-in bone map fits this rig (root '" +
                                              (names.empty() ? std::string() : names[0]) +
                                              "'); give one with --map FILE (docs/format/import.md)");
}

namespace {

std::string map_name_field(const std::string& name) {
  const bool plain = !name.empty() && name.find_first_of(" \t#\"") == std::string::npos;
  return plain ? name : "\"" + name + "\"";
}

}  // namespace

std::string format_rig_map(const RigMap& map, const std::vector<std::string>& comment) {
  std::string out;
  for (const auto& c : comment) out += "# " + c + "\n";
  out += "rig " + map.name + "\n";
  std::size_t width = 0;
  for (const auto& e : map.entries) width = std::max(width, e.bone.size());
  for (const auto& e : map.entries) {
    out += "bone " + e.bone + std::string(width - e.bone.size() + 2, ' ') + map_name_field(e.joint);
    if (!e.tip.empty()) out += " " + map_name_field(e.tip);
    out += "\n";
  }
  if (map.pin_root) out += "option pin_root\n";
  if (map.positions) out += "option positions\n";
  if (map.signts_rest) out += "option signts_rest\n";
  if (!map.root_motion) out += "option fixed_root\n";
  return out;
}

}  // namespace signts::import
