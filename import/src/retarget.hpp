// SPDX-License-Identifier: MIT
#pragma once
#include "signts/codec/clip.hpp"
#include "signts/import/bvh.hpp"
#include "signts/import/rig_map.hpp"

namespace signts::import::detail {

/// BVH motion onto the 78 bones through `map` (docs/format/import.md §Retargeting).
/// Errors: NotFound when the map names a joint the BVH lacks.
core::Result<codec::Clip> retarget_bvh(const BvhData& bvh, const RigMap& map);

}  // namespace signts::import::detail
