// SPDX-License-Identifier: MIT
// OSMesa context, fixed-function lights and camera, and the draw call.
// This file and gl_lights.cpp are the only ones that include GL headers.
#include "signts/render/renderer.hpp"

#include <GL/osmesa.h>
#include <malloc.h>

#include <glm/gtc/type_ptr.hpp>
#include <mutex>

#include "avatar.hpp"
#include "gl_lights.hpp"
#include "mesh.hpp"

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

void set_fixed_state() {
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_CULL_FACE);  // every primitive is closed and wound counter-clockwise outward
  glDepthFunc(GL_LEQUAL);
  glEnable(GL_NORMALIZE);  // ellipsoid normals are unit length, but be safe under any matrix
  glShadeModel(GL_SMOOTH);
  glEnable(GL_LIGHTING);
  glEnable(GL_COLOR_MATERIAL);
  glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
  const GLfloat specular[4] = {0.22f, 0.22f, 0.22f, 1};
  glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, specular);
  glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, 24);
  glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, GL_TRUE);
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_NORMAL_ARRAY);
  glEnableClientState(GL_COLOR_ARRAY);
}

}  // namespace

struct Renderer::Impl {
  RendererOptions options;
  OSMesaContext context = nullptr;
  std::vector<std::uint8_t> buffer;  // RGBA, (width * ss) x (height * ss), top row first
  Mesh mesh;
  std::size_t triangles = 0;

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
  void draw(const Scene& scene);
};

void Renderer::Impl::draw(const Scene& scene) {
  glViewport(0, 0, big_w(), big_h());
  const Colour& bg = scene.background;
  glClearColor(bg.r, bg.g, bg.b, 1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glMatrixMode(GL_PROJECTION);
  glLoadMatrixf(glm::value_ptr(projection_matrix(scene.camera, options.width, options.height)));
  glMatrixMode(GL_MODELVIEW);
  glLoadMatrixf(glm::value_ptr(view_matrix(scene.camera)));
  apply_lights(scene);  // positions are given in object space: set them under the view matrix
  const auto& v = mesh.vertices();
  const auto& idx = mesh.indices();
  glVertexPointer(3, GL_FLOAT, sizeof(Vertex), v.data()->pos);
  glNormalPointer(GL_FLOAT, sizeof(Vertex), v.data()->normal);
  glColorPointer(4, GL_UNSIGNED_BYTE, sizeof(Vertex), v.data()->rgba);
  glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(idx.size()), GL_UNSIGNED_INT, idx.data());
  glFinish();
}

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
  set_fixed_state();
  return Renderer(std::move(impl));
}

Renderer::Renderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;
Renderer::~Renderer() = default;

const RendererOptions& Renderer::options() const { return impl_->options; }
std::size_t Renderer::last_triangle_count() const { return impl_->triangles; }

core::Result<void> Renderer::render(const codec::BoneSet& pose, const Scene& scene, Image& out) {
  SIGNTS_RETURN_IF_ERROR(scene.validate());
  if (pose.bone_count() != codec::kBoneCount)
    return Error(ErrorCode::InvalidArgument, "the renderer needs the 78 bones of the standard skeleton");
  codec::BoneSet global = pose;
  global.to_global();
  impl_->mesh.clear();
  build_avatar(global.bones(), impl_->mesh);
  impl_->triangles = impl_->mesh.triangle_count();
  if (!impl_->make_current())
    return Error(ErrorCode::Unsupported, "OSMesa cannot bind the off-screen buffer");
  impl_->draw(scene);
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
