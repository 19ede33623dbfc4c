// SPDX-License-Identifier: MIT
#pragma once
// BoneSet: what the seed document's BoneSet COM object offers, in C++.
// It holds the values of every bone (Bone: length, X'/Y'/Z' axes, position),
// the hierarchy, and which space the values are in: Local (each bone in its
// parent's frame, the BAF convention) or Global (every bone in object space).
#include <cstddef>
#include <span>
#include <vector>

#include "signts/codec/skeleton.hpp"
#include "signts/core/result.hpp"

namespace signts::codec {

enum class Space : std::uint8_t { Local, Global };

class BoneSet {
 public:
  /// The rest pose of `skeleton`, in local space.
  explicit BoneSet(const Skeleton& skeleton = Skeleton::standard());
  /// Given bone values (local space) with the hierarchy of `skeleton`.
  BoneSet(const Skeleton& skeleton, std::vector<Bone> local_bones);

  std::size_t bone_count() const { return bones_.size(); }
  Space space() const { return space_; }

  const Bone& bone(std::size_t index) const;
  void set_bone(std::size_t index, const Bone& value);
  std::span<const Bone> bones() const { return bones_; }
  /// Sets bones [first, first + values.size()). Asserts the range is in bounds.
  void set_bones(std::size_t first, std::span<const Bone> values);

  /// Parent index of every bone (kNoParent for roots).
  const std::vector<int>& hierarchy() const { return parents_; }
  int parent(std::size_t index) const { return parents_[index]; }
  /// Redefines the hierarchy. The bone values keep their current space and
  /// meaning: call to_global() first to keep the pose while re-parenting.
  /// Fails (InvalidArgument) on a wrong size, an index out of range or a cycle.
  core::Result<void> set_hierarchy(std::vector<int> parents);

  /// Converts every bone to object space (no-op if already global).
  void to_global();
  /// Converts every bone to its parent's frame (no-op if already local).
  void to_local();

 private:
  void compute_order();
  std::vector<Bone> bones_;
  std::vector<int> parents_;
  std::vector<std::size_t> order_;  // parents before children
  Space space_ = Space::Local;
};

/// Composes a child's local values with its parent's global values.
Bone compose(const Bone& parent_global, const Bone& child_local);
/// Expresses a global bone in the frame of its parent's global values.
Bone relative_to(const Bone& parent_global, const Bone& child_global);

}  // namespace signts::codec
