// SPDX-License-Identifier: MIT
#pragma once
// The v4 parts of the eval and info reports, written once for both: the
// stream's parameters and where its bits go (docs/tools/eval.md).
#include <cstdio>
#include <string>

#include "json_out.hpp"
#include "signts/codec/codec.hpp"
#include "signts/codec/v4_params.hpp"

namespace signts::tools {

/// The "v4" object: tolerance, mode, rate target, key interval, revision, steps.
inline Json v4_parameters_json(const codec::V4Parameters& p) {
  Json v4;
  v4["max_error_mm"] = round_to(p.max_error_mm(), 4);
  v4["target_kbps"] = p.target_kbps_x10 ? Json(p.target_kbps()) : Json(nullptr);
  v4["mode"] = p.target_kbps_x10 ? "rate" : "error";
  v4["key_interval"] = p.key_interval;
  v4["revision"] = p.revision;
  v4["step_scales"] = {p.body_scale, p.face_scale, p.hand_scale, p.face_position_scale};
  v4["root_position_scale"] = p.root_position_scale;
  return v4;
}

/// "es_kbps_split": each group's bits, the rest of the units and the headers
/// (`header_bits`), as kbit/s over `seconds` (> 0).
inline Json bit_split_json(const codec::BitAccount& a, double seconds, double header_bits) {
  const double kbit = seconds * 1000;
  Json split;
  for (std::size_t g = 0; g < codec::kGroupCount; ++g)
    split[std::string(codec::group_name(static_cast<codec::Group>(g)))] = round_to(a.group_bits[g] / kbit, 3);
  split["unit_flags"] = round_to(a.frame_bits / kbit, 3);
  split["headers"] = round_to(header_bits / kbit, 3);
  return split;
}

/// The text form of a bit split: "where the bits go, kbit/s: body 2.913 ...".
inline std::string bit_split_line(const Json& split) {
  std::string line = "where the bits go, kbit/s:";
  for (const auto& [name, v] : split.items()) {
    char num[32];
    std::snprintf(num, sizeof num, " %.3f", v.get<double>());
    line += " " + name + num;
  }
  return line;
}

}  // namespace signts::tools
