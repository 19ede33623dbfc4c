// SPDX-License-Identifier: MIT
#include "signts/render/stream_renderer.hpp"

#include <algorithm>
#include <optional>

namespace signts::render {
namespace {

using core::Error;
using core::ErrorCode;

/// The last valid values of each group: a receiver's held BoneSet.
class HeldPose {
 public:
  explicit HeldPose(const codec::Skeleton& s) : bones_(s.rest) {}
  core::Result<void> update(const codec::Frame& frame) {
    if (frame.bones.size() != bones_.size())
      return Error(ErrorCode::InvalidArgument, "frame has " + std::to_string(frame.bones.size()) +
                                                   " bones, expected " + std::to_string(bones_.size()));
    for (std::size_t g = 0; g < codec::kGroupCount; ++g) {
      const auto group = static_cast<codec::Group>(g);
      if (!frame.group_valid(group)) continue;
      const codec::GroupRange r = codec::group_range(group);
      std::copy_n(frame.bones.begin() + static_cast<std::ptrdiff_t>(r.first), r.count,
                  bones_.begin() + static_cast<std::ptrdiff_t>(r.first));
    }
    return {};
  }
  const std::vector<codec::Bone>& bones() const { return bones_; }

 private:
  std::vector<codec::Bone> bones_;
};

// A view's caption, top left, about 1/24 of the height (20 px at 480 lines).
void label(Image& image, int x0, const std::string& text) {
  if (text.empty()) return;
  const double size = std::max(10.0, image.height / 24.0);
  draw_caption(image, x0 + static_cast<int>(size * 0.6), static_cast<int>(size * 0.4), text,
               CaptionStyle{.size_px = size});
}

}  // namespace

struct StreamRenderer::Impl {
  StreamRenderOptions options;
  FrameSink* sink;
  Renderer renderer;
  HeldPose left, right;
  Image left_image, right_image, pair_image;
  std::uint64_t frames = 0;

  Impl(const StreamRenderOptions& o, FrameSink& s, Renderer r)
      : options(o), sink(&s), renderer(std::move(r)), left(o.skeleton), right(o.skeleton) {}
  core::Result<void> draw(HeldPose& pose, const codec::Frame& frame, Image& out) {
    SIGNTS_RETURN_IF_ERROR(pose.update(frame));
    return renderer.render(codec::BoneSet(options.skeleton, pose.bones()), options.scene, out);
  }
};

core::Result<StreamRenderer> StreamRenderer::create(const StreamRenderOptions& options, FrameSink& sink) {
  SIGNTS_RETURN_IF_ERROR(options.scene.validate());
  if (options.skeleton.size() != codec::kBoneCount)
    return Error(ErrorCode::InvalidArgument, "the renderer needs the 78 bones of the standard skeleton");
  SIGNTS_ASSIGN_OR_RETURN(Renderer renderer, Renderer::create(options.view));
  return StreamRenderer(std::make_unique<Impl>(options, sink, std::move(renderer)));
}

StreamRenderer::StreamRenderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
StreamRenderer::StreamRenderer(StreamRenderer&&) noexcept = default;
StreamRenderer::~StreamRenderer() = default;

std::uint64_t StreamRenderer::frames() const { return impl_->frames; }

core::Result<void> StreamRenderer::push(const codec::Frame& frame, double pts_s) {
  SIGNTS_RETURN_IF_ERROR(impl_->draw(impl_->left, frame, impl_->left_image));
  SIGNTS_RETURN_IF_ERROR(impl_->sink->write(impl_->left_image, pts_s));
  ++impl_->frames;
  return {};
}

core::Result<void> StreamRenderer::push(const codec::BoneSet& pose, double pts_s) {
  SIGNTS_RETURN_IF_ERROR(impl_->renderer.render(pose, impl_->options.scene, impl_->left_image));
  SIGNTS_RETURN_IF_ERROR(impl_->sink->write(impl_->left_image, pts_s));
  ++impl_->frames;
  return {};
}

core::Result<void> StreamRenderer::push_pair(const codec::Frame& left, const codec::Frame& right,
                                             double pts_s) {
  Impl& m = *impl_;
  SIGNTS_RETURN_IF_ERROR(m.draw(m.left, left, m.left_image));
  SIGNTS_RETURN_IF_ERROR(m.draw(m.right, right, m.right_image));
  m.pair_image = side_by_side(m.left_image, m.right_image);
  label(m.pair_image, 0, m.options.left_label);
  label(m.pair_image, m.left_image.width, m.options.right_label);
  SIGNTS_RETURN_IF_ERROR(m.sink->write(m.pair_image, pts_s));
  ++m.frames;
  return {};
}

core::Result<void> StreamRenderer::finish() { return impl_->sink->finish(); }

core::Result<RenderSummary> render_clip_to(const codec::Clip& clip, const codec::Clip* compare,
                                           FrameRange range, const StreamRenderOptions& options,
                                           FrameSink& sink, const ProgressFn& progress) {
  if (!clip.rate.valid()) return Error(ErrorCode::InvalidArgument, "clip frame rate must be positive");
  std::size_t available = clip.frames.size();
  if (compare != nullptr) available = std::min(available, compare->frames.size());
  const std::size_t end = std::min(range.end, available);
  if (range.first >= end) {
    const std::string b = range.end == SIZE_MAX ? "" : std::to_string(range.end);
    return Error(ErrorCode::InvalidArgument, "no frames in range " + std::to_string(range.first) + ":" + b +
                                                 " (the clip has " + std::to_string(available) + " frames)");
  }
  SIGNTS_ASSIGN_OR_RETURN(StreamRenderer r, StreamRenderer::create(options, sink));
  const std::uint64_t total = end - range.first;
  for (std::size_t i = range.first; i < end; ++i) {
    const double pts = static_cast<double>(i) / clip.rate.fps();
    if (compare != nullptr) {
      SIGNTS_RETURN_IF_ERROR(r.push_pair(clip.frames[i], compare->frames[i], pts));
    } else {
      SIGNTS_RETURN_IF_ERROR(r.push(clip.frames[i], pts));
    }
    if (progress) progress(i - range.first + 1, total);
  }
  SIGNTS_RETURN_IF_ERROR(r.finish());
  const int views = compare != nullptr ? 2 : 1;
  return RenderSummary{total, options.view.width * views, options.view.height,
                       static_cast<double>(total) / clip.rate.fps(), sink.retimed_frames()};
}

}  // namespace signts::render
