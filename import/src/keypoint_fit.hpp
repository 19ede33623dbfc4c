// SPDX-License-Identifier: MIT
#pragma once
#include <string>

#include "keypoint_layout.hpp"
#include "signts/codec/clip.hpp"
#include "signts/import/clip_filters.hpp"
#include "signts/import/keypoints.hpp"

namespace signts::import::detail {

/// Fits the 78 bones to keypoints (docs/format/import.md §Keypoint fitting),
/// fills gaps per `gaps`, sets per-frame group validity. `layout` receives the
/// layout name. The clip's rate is `fps`. The picture is first turned
/// upright (`rotate_cw`: 0/90/180/270, or -1 to choose; what was done in `turn`).
core::Result<codec::Clip> fit_keypoints(const KeypointData& data, double fps, const GapPolicy& gaps,
                                        std::string& layout, int rotate_cw = -1, UprightTurn* turn = nullptr);

}  // namespace signts::import::detail
