// SPDX-License-Identifier: MIT
// TVR_LightType -> GL (seed document, Light object):
//   Directional: GL_POSITION = (-direction, 0); no cone, no attenuation.
//   Positional:  GL_POSITION = position (x, y, z, w); cutoff 180; attenuations.
//   Spot:        GL_POSITION = position, GL_SPOT_DIRECTION = direction,
//                GL_SPOT_CUTOFF = cutOff, GL_SPOT_EXPONENT = exponent; attenuations.
//   Global:      no GL light; its ambient adds to GL_LIGHT_MODEL_AMBIENT.
#include "gl_lights.hpp"

#include <GL/gl.h>

#include <algorithm>
#include <glm/geometric.hpp>

namespace signts::render {
namespace {

void set_colour(GLenum light, GLenum what, const Colour& c) {
  const GLfloat v[4] = {c.r, c.g, c.b, c.a};
  glLightfv(light, what, v);
}

void set_light(GLenum id, const Light& l) {
  set_colour(id, GL_AMBIENT, l.ambient);
  set_colour(id, GL_DIFFUSE, l.diffuse);
  set_colour(id, GL_SPECULAR, l.specular);
  const glm::vec3 d = glm::normalize(l.direction);
  if (l.type == LightType::Directional) {
    const GLfloat pos[4] = {-d.x, -d.y, -d.z, 0};
    glLightfv(id, GL_POSITION, pos);
    glLightf(id, GL_SPOT_CUTOFF, 180);
    glLightf(id, GL_CONSTANT_ATTENUATION, 1);
    glLightf(id, GL_LINEAR_ATTENUATION, 0);
    glLightf(id, GL_QUADRATIC_ATTENUATION, 0);
    return;
  }
  const GLfloat pos[4] = {l.position.x, l.position.y, l.position.z, l.position.w};
  glLightfv(id, GL_POSITION, pos);
  const bool spot = l.type == LightType::Spot;
  const GLfloat dir[3] = {d.x, d.y, d.z};
  glLightfv(id, GL_SPOT_DIRECTION, dir);
  glLightf(id, GL_SPOT_CUTOFF, spot ? l.cutoff_deg : 180);
  glLightf(id, GL_SPOT_EXPONENT, spot ? l.exponent : 0);
  glLightf(id, GL_CONSTANT_ATTENUATION, l.constant_attenuation);
  glLightf(id, GL_LINEAR_ATTENUATION, l.linear_attenuation);
  glLightf(id, GL_QUADRATIC_ATTENUATION, l.quadratic_attenuation);
}

}  // namespace

void apply_lights(const Scene& scene) {
  Colour ambient = scene.global_light;
  std::size_t used = 0;
  for (const Light& l : scene.lights) {
    if (l.type == LightType::Global) {
      ambient.r += l.ambient.r;
      ambient.g += l.ambient.g;
      ambient.b += l.ambient.b;
      continue;
    }
    if (used == kMaxLights) break;  // Scene::validate() rejects more
    const auto id = static_cast<GLenum>(GL_LIGHT0 + used++);
    glEnable(id);
    set_light(id, l);
  }
  for (std::size_t i = used; i < kMaxLights; ++i) glDisable(static_cast<GLenum>(GL_LIGHT0 + i));
  const GLfloat model[4] = {std::min(ambient.r, 1.0f), std::min(ambient.g, 1.0f), std::min(ambient.b, 1.0f),
                            1};
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, model);
}

}  // namespace signts::render
