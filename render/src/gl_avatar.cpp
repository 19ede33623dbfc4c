// SPDX-License-Identifier: MIT
// The avatar's GL 1.x drawing (fixed-function lights and camera, one
// glDrawElements). Used by renderer.cpp (OSMesa) and by signts-view (GLFW).
#include "signts/render/gl_avatar.hpp"

#include <GL/gl.h>

#include <glm/gtc/type_ptr.hpp>

#include "avatar.hpp"
#include "gl_lights.hpp"
#include "mesh.hpp"

namespace signts::render {

struct GlAvatar::Impl {
  Mesh mesh;
  std::size_t triangles = 0;
};

GlAvatar::GlAvatar() : impl_(std::make_unique<Impl>()) {}
GlAvatar::~GlAvatar() = default;
GlAvatar::GlAvatar(GlAvatar&&) noexcept = default;
GlAvatar& GlAvatar::operator=(GlAvatar&&) noexcept = default;
std::size_t GlAvatar::last_triangle_count() const { return impl_->triangles; }

void GlAvatar::init_context() {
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

core::Result<void> GlAvatar::draw(const codec::BoneSet& pose, const Scene& scene, int viewport_w,
                                  int viewport_h, int image_w, int image_h) {
  SIGNTS_RETURN_IF_ERROR(scene.validate());
  if (pose.bone_count() != codec::kBoneCount)
    return core::Error(core::ErrorCode::InvalidArgument,
                       "the renderer needs the 78 bones of the standard skeleton");
  codec::BoneSet global = pose;
  global.to_global();
  Mesh& mesh = impl_->mesh;
  mesh.clear();
  build_avatar(global.bones(), mesh);
  impl_->triangles = mesh.triangle_count();

  glViewport(0, 0, viewport_w, viewport_h);
  const Colour& bg = scene.background;
  glClearColor(bg.r, bg.g, bg.b, 1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glMatrixMode(GL_PROJECTION);
  glLoadMatrixf(glm::value_ptr(projection_matrix(scene.camera, image_w, image_h)));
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
  return {};
}

}  // namespace signts::render
