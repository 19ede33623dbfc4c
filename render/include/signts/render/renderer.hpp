// SPDX-License-Identifier: MIT
#pragma once
// Headless avatar renderer: Mesa's software OpenGL (OSMesa), no GPU and no
// display. The avatar is built from capsules and ellipsoids around the
// bones of a BoneSet and lit with fixed-function lights that map 1:1 to the
// seed document's Lights (see scene.hpp).
#include <memory>

#include "signts/codec/bone_set.hpp"
#include "signts/codec/clip.hpp"
#include "signts/core/result.hpp"
#include "signts/render/image.hpp"
#include "signts/render/scene.hpp"

namespace signts::render {

struct RendererOptions {
  int width = 640;  ///< output image size in pixels, 16..4096
  int height = 480;
  int supersample = 2;  ///< render at N x N times the size and box-filter down (1..4)
  /// Sets fixed glibc malloc trim/mmap thresholds (process-wide, once):
  /// Mesa's per-frame allocations otherwise make rendering 2x slower.
  bool tune_allocator = true;
  /// Checks the ranges (InvalidArgument).
  core::Result<void> validate() const;
};

/// One off-screen GL context and its buffers. Not thread-safe: use one
/// Renderer per thread. Memory is constant after the first frame.
class Renderer {
 public:
  /// Creates the context. Fails with InvalidArgument for bad options or
  /// Unsupported when OSMesa cannot create a context.
  static core::Result<Renderer> create(const RendererOptions& options);
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;
  ~Renderer();

  /// Renders `pose` (local or global space) seen through `scene` into `out`
  /// (resized to width x height). The scene must validate(); an invalid one
  /// gives InvalidArgument and leaves `out` unchanged.
  core::Result<void> render(const codec::BoneSet& pose, const Scene& scene, Image& out);
  /// Same for a frame of local bone values with the hierarchy of `skeleton`.
  core::Result<void> render(const codec::Skeleton& skeleton, const codec::Frame& frame, const Scene& scene,
                            Image& out);

  const RendererOptions& options() const;
  /// Triangles drawn for the last frame (for the benchmark).
  std::size_t last_triangle_count() const;

 private:
  struct Impl;
  explicit Renderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace signts::render
