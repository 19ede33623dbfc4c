// SPDX-License-Identifier: MIT
#pragma once
// Renders motion frames one at a time into a FrameSink: the path a clip, a
// decoded motion stream or a demultiplexed TS all take to a video.
//
//   auto sink = open_frame_sink("out.mp4", {.rate = clip.rate});
//   auto r = StreamRenderer::create(options, **sink);
//   for (each decoded frame) r->push(frame, pts_90khz / 90000.0);
//   r->finish();
//
// A group whose validity flag is clear (data missing at capture or lost in
// transmission) is drawn with the last valid values of that group (the rest
// pose until one arrives), as a receiver holds its last BoneSet.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "signts/codec/bone_set.hpp"
#include "signts/codec/clip.hpp"
#include "signts/codec/skeleton.hpp"
#include "signts/core/result.hpp"
#include "signts/render/frame_sink.hpp"
#include "signts/render/renderer.hpp"
#include "signts/render/scene.hpp"

namespace signts::render {

struct StreamRenderOptions {
  RendererOptions view;  ///< size of one view (compare output is twice as wide)
  Scene scene = Scene::standard();
  codec::Skeleton skeleton = codec::Skeleton::standard();
  std::string left_label = "ORIGINAL";  ///< push_pair() view labels; empty for none
  std::string right_label = "DECODED";
};

class StreamRenderer {
 public:
  /// `sink` must outlive the StreamRenderer. Errors: the scene's or the
  /// renderer's (InvalidArgument, Unsupported).
  static core::Result<StreamRenderer> create(const StreamRenderOptions& options, FrameSink& sink);
  StreamRenderer(StreamRenderer&&) noexcept;
  StreamRenderer& operator=(StreamRenderer&&) = delete;
  ~StreamRenderer();

  /// Renders one frame (local bone values of the options' skeleton) at `pts_s`.
  /// InvalidArgument if the frame's bone count does not match the skeleton.
  core::Result<void> push(const codec::Frame& frame, double pts_s);
  /// Renders a BoneSet (local or global space, standard hierarchy) at `pts_s`;
  /// no validity flags, so nothing is held.
  core::Result<void> push(const codec::BoneSet& pose, double pts_s);
  /// Compare mode: `left` and `right` side by side at `pts_s`.
  core::Result<void> push_pair(const codec::Frame& left, const codec::Frame& right, double pts_s);
  /// Finishes the sink.
  core::Result<void> finish();
  std::uint64_t frames() const;

 private:
  struct Impl;
  explicit StreamRenderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Which frames of a clip to render: [first, end), end clamped to the clip.
struct FrameRange {
  std::size_t first = 0;
  std::size_t end = SIZE_MAX;
};

struct RenderSummary {
  std::uint64_t frames = 0;  ///< frames rendered
  int width = 0;             ///< output image size
  int height = 0;
  double seconds = 0;  ///< duration of the output at the clip's rate
  std::uint64_t retimed_frames = 0;
};

/// Called after each frame with (frames done, frames total); may be empty.
using ProgressFn = std::function<void(std::uint64_t, std::uint64_t)>;

/// Renders `clip` frames in `range` (pts = index / rate) into `sink` and
/// finishes it. With `compare` non-null, frame i of
/// `clip` is drawn beside frame i of `compare`; the shorter clip ends the range.
/// InvalidArgument for an empty range.
core::Result<RenderSummary> render_clip_to(const codec::Clip& clip, const codec::Clip* compare,
                                           FrameRange range, const StreamRenderOptions& options,
                                           FrameSink& sink, const ProgressFn& progress = {});

}  // namespace signts::render
