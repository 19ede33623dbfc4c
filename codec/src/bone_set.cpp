// SPDX-License-Identifier: MIT
#include "signts/codec/bone_set.hpp"

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

namespace signts::codec {
namespace {
glm::mat3 axes(const Bone& b) { return glm::mat3(b.x_axis, b.y_axis, b.z_axis); }
void set_axes(Bone& b, const glm::mat3& m) {
  b.x_axis = m[0];
  b.y_axis = m[1];
  b.z_axis = m[2];
}
}  // namespace

Bone compose(const Bone& parent_global, const Bone& child_local) {
  const glm::mat3 p = axes(parent_global);
  Bone out = child_local;
  set_axes(out, p * axes(child_local));
  out.position = parent_global.position + p * child_local.position;
  return out;
}

Bone relative_to(const Bone& parent_global, const Bone& child_global) {
  // The parent's axes are orthonormal, so the transpose is the inverse.
  const glm::mat3 pinv = glm::transpose(axes(parent_global));
  Bone out = child_global;
  set_axes(out, pinv * axes(child_global));
  out.position = pinv * (child_global.position - parent_global.position);
  return out;
}

BoneSet::BoneSet(const Skeleton& skeleton) : BoneSet(skeleton, skeleton.rest) {}

BoneSet::BoneSet(const Skeleton& skeleton, std::vector<Bone> local_bones) : bones_(std::move(local_bones)) {
  SIGNTS_ASSERT(bones_.size() == skeleton.bones.size(), "one value per skeleton bone");
  for (const auto& b : skeleton.bones) parents_.push_back(b.parent);
  compute_order();
}

const Bone& BoneSet::bone(std::size_t index) const {
  SIGNTS_ASSERT(index < bones_.size(), "bone index out of range");
  return bones_[index];
}

void BoneSet::set_bone(std::size_t index, const Bone& value) {
  SIGNTS_ASSERT(index < bones_.size(), "bone index out of range");
  bones_[index] = value;
}

void BoneSet::set_bones(std::size_t first, std::span<const Bone> values) {
  SIGNTS_ASSERT(first + values.size() <= bones_.size(), "bone range out of range");
  for (std::size_t i = 0; i < values.size(); ++i) bones_[first + i] = values[i];
}

core::Result<void> BoneSet::set_hierarchy(std::vector<int> parents) {
  using core::Error;
  using core::ErrorCode;
  if (parents.size() != bones_.size())
    return Error(ErrorCode::InvalidArgument, "hierarchy has " + std::to_string(parents.size()) +
                                                 " entries, expected " + std::to_string(bones_.size()));
  const int n = static_cast<int>(parents.size());
  for (int i = 0; i < n; ++i) {
    const int p = parents[static_cast<std::size_t>(i)];
    if (p != kNoParent && (p < 0 || p >= n || p == i))
      return Error(ErrorCode::InvalidArgument,
                   "bone " + std::to_string(i) + ": parent " + std::to_string(p) + " is out of range");
  }
  for (int i = 0; i < n; ++i) {  // walk up; a chain longer than n is a cycle
    int p = i, steps = 0;
    while (p != kNoParent && steps <= n) {
      p = parents[static_cast<std::size_t>(p)];
      ++steps;
    }
    if (steps > n)
      return Error(ErrorCode::InvalidArgument, "hierarchy has a cycle through bone " + std::to_string(i));
  }
  parents_ = std::move(parents);
  compute_order();
  return {};
}

void BoneSet::compute_order() {
  // Depth-first from the roots; children in index order. O(n^2) for n = 78 is fine.
  order_.clear();
  std::vector<std::size_t> stack;
  for (std::size_t i = parents_.size(); i-- > 0;)
    if (parents_[i] == kNoParent) stack.push_back(i);
  while (!stack.empty()) {
    const std::size_t b = stack.back();
    stack.pop_back();
    order_.push_back(b);
    for (std::size_t c = parents_.size(); c-- > 0;)
      if (parents_[c] == static_cast<int>(b)) stack.push_back(c);
  }
}

void BoneSet::to_global() {
  if (space_ == Space::Global) return;
  for (std::size_t b : order_)  // parents are already global when a child is visited
    if (parents_[b] != kNoParent)
      bones_[b] = compose(bones_[static_cast<std::size_t>(parents_[b])], bones_[b]);
  space_ = Space::Global;
}

void BoneSet::to_local() {
  if (space_ == Space::Local) return;
  for (std::size_t k = order_.size(); k-- > 0;) {  // children first, while parents are still global
    const std::size_t b = order_[k];
    if (parents_[b] != kNoParent)
      bones_[b] = relative_to(bones_[static_cast<std::size_t>(parents_[b])], bones_[b]);
  }
  space_ = Space::Local;
}

}  // namespace signts::codec
