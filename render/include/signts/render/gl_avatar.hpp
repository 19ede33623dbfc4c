// SPDX-License-Identifier: MIT
#pragma once
// The avatar's OpenGL drawing, shared by the headless renderer (OSMesa) and
// the viewer window (signts-view, GLFW): one code path, so a window shows
// what `signts render` writes. It draws into whatever context is current and
// links no GL library itself (the executable brings OSMesa or libGL).
#include <memory>

#include "signts/codec/bone_set.hpp"
#include "signts/core/result.hpp"
#include "signts/render/scene.hpp"

namespace signts::render {

class GlAvatar {
 public:
  GlAvatar();
  ~GlAvatar();
  GlAvatar(GlAvatar&&) noexcept;
  GlAvatar& operator=(GlAvatar&&) noexcept;

  /// Sets the fixed-function state (depth, culling, lighting, material,
  /// client arrays). Call once with the context current.
  static void init_context();
  /// Builds the avatar of `pose` (78 bones, local or global space) and draws
  /// it with `scene` into a `viewport_w` x `viewport_h` viewport; the
  /// projection's aspect comes from `image_w` x `image_h` (the camera's
  /// aspect when set). Ends with glFinish(). InvalidArgument for a scene that
  /// does not validate or a pose that is not 78 bones.
  core::Result<void> draw(const codec::BoneSet& pose, const Scene& scene, int viewport_w, int viewport_h,
                          int image_w, int image_h);
  std::size_t last_triangle_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace signts::render
