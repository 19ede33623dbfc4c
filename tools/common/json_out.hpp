// SPDX-License-Identifier: MIT
#pragma once
// JSON reports: nlohmann::ordered_json keeps insertion order, so every
// report is byte-identical for identical inputs (no hash-map order).
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

namespace signts::tools {

using Json = nlohmann::ordered_json;
inline constexpr int kJsonSchemaVersion = 1;

/// A new report object with "schema_version" and "command" first.
inline Json json_report(const std::string& command) {
  Json j;
  j["schema_version"] = kJsonSchemaVersion;
  j["command"] = command;
  return j;
}

/// Prints `j` on stdout, two-space indented, with a trailing newline.
inline void print_json(const Json& j) {
  const std::string s = j.dump(2);
  std::fwrite(s.data(), 1, s.size(), stdout);
  std::fputc('\n', stdout);
}

/// Rounds to `digits` decimals so reports do not show float noise. A value
/// too large to round that way (over 1e15 in units of the last digit: a huge
/// error on a wild input) has no float noise to hide and is kept as it is,
/// as are NaN and infinities (the JSON writer prints them as null).
inline double round_to(double v, int digits) {
  double scale = 1;
  for (int i = 0; i < digits; ++i) scale *= 10;
  const double scaled = v * scale;
  if (!(std::fabs(scaled) < 1e15)) return v;
  return std::round(scaled) / scale;
}

}  // namespace signts::tools
