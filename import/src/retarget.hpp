// SPDX-License-Identifier: MIT
#pragma once
#include <string>

#include "signts/codec/clip.hpp"
#include "signts/import/bvh.hpp"
#include "signts/import/rig_map.hpp"

namespace signts::import::detail {

/// BVH motion onto the 78 bones through `map` (docs/format/import.md §Retargeting).
/// Errors: NotFound when the map names a joint the BVH lacks. A body rig whose
/// motion stands along another axis than +Y is turned to +Y first; `up_note`
/// then says so ("+Z (...): turned to +Y").
core::Result<codec::Clip> retarget_bvh(const BvhData& bvh, const RigMap& map, std::string* up_note = nullptr,
                                       std::string* twist_note = nullptr);

}  // namespace signts::import::detail
