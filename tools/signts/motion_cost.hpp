// SPDX-License-Identifier: MIT
#pragma once
// What a motion input costs once carried: shared by `signts mux` (which owns the
// conversion of a clip or stream into the units it carries) and `signts bitrate --stream`.
#include <string>
#include <vector>

#include "cli.hpp"
#include "signts/core/result.hpp"

namespace signts::tools {

struct MotionCostInput {
  std::vector<std::size_t> sizes;             ///< bytes of each unit, one PES each
  std::vector<std::int64_t> pts_offsets_90k;  ///< each unit's PTS offset from frame 0
  double units_per_second = 0;
  double fps = 0;
  double duration_s = 0;  ///< the time the access units cover (frames / fps)
  /// v4 packing: "split" or "whole" (docs/format/ts-carriage.md §1.1-1.2); empty: a unit a PES.
  std::string pack_mode;
};
/// Unit sizes and rate of a motion stream or BAF clip, as `signts mux` would carry them (cmd_mux.cpp).
core::Result<MotionCostInput> motion_cost_input(const std::string& path, const ArgParser& args);

}  // namespace signts::tools
