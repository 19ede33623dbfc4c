// SPDX-License-Identifier: MIT
// OSMesa context and buffers; the drawing itself is GlAvatar (gl_avatar.cpp),
// shared with the viewer window. This file, gl_avatar.cpp and gl_lights.cpp
// are the only ones that include GL headers.
#include "signts/render/renderer.hpp"

#include <GL/osmesa.h>
#include <malloc.h>

#include <mutex>

#include "signts/render/gl_avatar.hpp"

namespace signts::render {
namespace {

using core::Error;
using core::ErrorCode;

/// Averages each ss x ss block of the RGBA render buffer into one RGB pixel.
void downsample(const std::vector<std::uint8_t>& rgba, int ss, Image& out) {
  const int big_w = out.width * ss;
  const int n = ss * ss;
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      int sum[3] = {0, 0, 0};
      for (int dy = 0; dy < ss; ++dy) {
        const std::uint8_t* row = rgba.data() + 4 * (static_cast<std::size_t>(y * ss + dy) * big_w + x * ss);
        for (int dx = 0; dx < ss; ++dx)
          for (int c = 0; c < 3; ++c) sum[c] += row[4 * dx + c];
      }
      std::uint8_t* px = out.pixel(x, y);
      for (int c = 0; c < 3; ++c) px[c] = static_cast<std::uint8_t>((sum[c] + n / 2) / n);
    }
}

/// llvmpipe allocates and frees megabytes per frame; with glibc's default
/// (dynamic) thresholds the heap is trimmed and regrown every frame, and the
/// page faults cost twice the rendering itself (41 -> 78 fps at 640x480 on
/// one core). Fixed thresholds keep that memory in the process. See
/// docs/tools/render.md, "Speed".
void tune_allocator() {
  static std::once_flag once;
  std::call_once(once, [] {
    mallopt(M_TRIM_THRESHOLD, 64 << 20);
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
  });
}

}  // namespace

struct Renderer::Impl {
  RendererOptions options;
  OSMesaContext context = nullptr;
  std::vector<std::uint8_t> buffer;  // RGBA, (width * ss) x (height * ss), top row first
  GlAvatar avatar;                   // the drawing itself (shared with the viewer window)

  ~Impl() {
    if (context != nullptr) OSMesaDestroyContext(context);
  }
  int big_w() const { return options.width * options.supersample; }
  int big_h() const { return options.height * options.supersample; }
  bool make_current() {
    if (OSMesaMakeCurrent(context, buffer.data(), GL_UNSIGNED_BYTE, big_w(), big_h()) == 0) return false;
    OSMesaPixelStore(OSMESA_Y_UP, 0);
    return true;
  }
};

core::Result<void> RendererOptions::validate() const {
  if (width < 16 || width > 4096 || height < 16 || height > 4096)
    return Error(ErrorCode::InvalidArgument, "image size must be 16..4096 pixels each way");
  if (supersample < 1 || supersample > 4)
    return Error(ErrorCode::InvalidArgument, "supersample must be 1..4");
  if (width * supersample > 8192 || height * supersample > 8192)
    return Error(ErrorCode::InvalidArgument, "size x supersample must be at most 8192 pixels each way");
  return {};
}

core::Result<Renderer> Renderer::create(const RendererOptions& options) {
  SIGNTS_RETURN_IF_ERROR(options.validate());
  if (options.tune_allocator) tune_allocator();
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         24,
                         OSMESA_STENCIL_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_COMPAT_PROFILE,
                         0,
                         0};
  impl->context = OSMesaCreateContextAttribs(attribs, nullptr);
  if (impl->context == nullptr)
    return Error(ErrorCode::Unsupported, "OSMesa cannot create an OpenGL context");
  impl->buffer.assign(static_cast<std::size_t>(impl->big_w()) * static_cast<std::size_t>(impl->big_h()) * 4,
                      0);
  if (!impl->make_current()) return Error(ErrorCode::Unsupported, "OSMesa cannot bind the off-screen buffer");
  GlAvatar::init_context();
  return Renderer(std::move(impl));
}

Renderer::Renderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;
Renderer::~Renderer() = default;

const RendererOptions& Renderer::options() const { return impl_->options; }
std::size_t Renderer::last_triangle_count() const { return impl_->avatar.last_triangle_count(); }

core::Result<void> Renderer::render(const codec::BoneSet& pose, const Scene& scene, Image& out) {
  SIGNTS_RETURN_IF_ERROR(scene.validate());
  if (pose.bone_count() != codec::kBoneCount)
    return Error(ErrorCode::InvalidArgument, "the renderer needs the 78 bones of the standard skeleton");
  if (!impl_->make_current())
    return Error(ErrorCode::Unsupported, "OSMesa cannot bind the off-screen buffer");
  SIGNTS_RETURN_IF_ERROR(impl_->avatar.draw(pose, scene, impl_->big_w(), impl_->big_h(), impl_->options.width,
                                            impl_->options.height));
  if (out.width != impl_->options.width || out.height != impl_->options.height)
    out = Image(impl_->options.width, impl_->options.height);
  downsample(impl_->buffer, impl_->options.supersample, out);
  return {};
}

core::Result<void> Renderer::render(const codec::Skeleton& skeleton, const codec::Frame& frame,
                                    const Scene& scene, Image& out) {
  if (frame.bones.size() != skeleton.size())
    return Error(ErrorCode::InvalidArgument, "frame has " + std::to_string(frame.bones.size()) +
                                                 " bones, skeleton " + std::to_string(skeleton.size()));
  return render(codec::BoneSet(skeleton, frame.bones), scene, out);
}

}  // namespace signts::render
