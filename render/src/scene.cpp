// SPDX-License-Identifier: MIT
#include "signts/render/scene.hpp"

#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

namespace signts::render {
namespace {

using core::Error;
using core::ErrorCode;

Error bad(const std::string& what) { return Error(ErrorCode::InvalidArgument, what); }

bool finite(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

bool colour_ok(const Colour& c) {
  for (float v : {c.r, c.g, c.b, c.a})
    if (!std::isfinite(v) || v < 0 || v > 1) return false;
  return true;
}

Light make_light(std::string name, LightType type, glm::vec3 direction, Colour diffuse, Colour specular) {
  Light l;
  l.name = std::move(name);
  l.type = type;
  l.direction = glm::normalize(direction);
  l.diffuse = diffuse;
  l.specular = specular;
  return l;
}

core::Result<void> validate_camera(const Camera& c) {
  if (!finite(c.location)) return bad("camera location must be finite");
  if (!finite(c.direction) || glm::length(c.direction) < 1e-6f)
    return bad("camera direction must be non-zero");
  if (!finite(c.up) || glm::length(glm::cross(c.direction, c.up)) < 1e-6f * glm::length(c.up) ||
      glm::length(c.up) < 1e-6f)
    return bad("camera up must be non-zero and not parallel to the direction");
  if (!(c.fov_deg > 0.1f && c.fov_deg < 179.0f)) return bad("camera fov must be in (0.1, 179) degrees");
  if (!(c.aspect == 0 || (c.aspect > 0.01f && c.aspect < 100)))
    return bad("camera aspect must be 0 or in (0.01, 100)");
  if (!(c.near_z > 0 && std::isfinite(c.far_z) && c.far_z > c.near_z))
    return bad("camera needs 0 < near < far");
  return {};
}

core::Result<void> validate_light(const Light& l) {
  const std::string n = "light " + l.name + ": ";
  const int t = static_cast<int>(l.type);
  if (t < 0 || t > 3) return bad(n + "type must be 0..3");
  if (!colour_ok(l.ambient) || !colour_ok(l.diffuse) || !colour_ok(l.specular))
    return bad(n + "colours must be in [0, 1]");
  if (!(l.cutoff_deg == 180 || (l.cutoff_deg >= 0 && l.cutoff_deg <= 90)))
    return bad(n + "cutoff must be in [0, 90] or 180");
  if (!(l.exponent >= 0 && l.exponent <= 128)) return bad(n + "exponent must be in [0, 128]");
  if (!(l.constant_attenuation >= 0 && l.linear_attenuation >= 0 && l.quadratic_attenuation >= 0) ||
      !std::isfinite(l.constant_attenuation + l.linear_attenuation + l.quadratic_attenuation))
    return bad(n + "attenuations must be finite and >= 0");
  if (!finite(glm::vec3(l.position)) || !std::isfinite(l.position.w))
    return bad(n + "position must be finite");
  const bool needs_direction = l.type == LightType::Directional || l.type == LightType::Spot;
  if (needs_direction && (!finite(l.direction) || glm::length(l.direction) < 1e-6f))
    return bad(n + "direction must be non-zero");
  return {};
}

}  // namespace

std::string_view to_string(LightType type) {
  switch (type) {
    case LightType::Directional:
      return "directional";
    case LightType::Positional:
      return "positional";
    case LightType::Spot:
      return "spot";
    case LightType::Global:
      return "global";
  }
  return "?";
}

Scene Scene::standard() {
  Scene s;
  // Key from the viewer's upper left, a soft fill from the right, and a rim
  // light from behind and above that separates the head and shoulders from
  // the background, as in a studio signer window.
  s.lights.push_back(make_light("key", LightType::Directional, {0.45f, -0.55f, -1.0f},
                                {0.78f, 0.76f, 0.72f, 1}, {0.25f, 0.25f, 0.25f, 1}));
  s.lights.push_back(make_light("fill", LightType::Directional, {-0.7f, -0.1f, -0.8f},
                                {0.30f, 0.32f, 0.36f, 1}, {0, 0, 0, 1}));
  s.lights.push_back(
      make_light("rim", LightType::Directional, {0.1f, -0.6f, 1.0f}, {0.35f, 0.35f, 0.38f, 1}, {0, 0, 0, 1}));
  return s;
}

Light* Scene::find_light(std::string_view name) {
  for (auto& l : lights)
    if (l.name == name) return &l;
  return nullptr;
}

const Light* Scene::find_light(std::string_view name) const {
  for (const auto& l : lights)
    if (l.name == name) return &l;
  return nullptr;
}

Light& Scene::create_light(std::string_view name) {
  if (Light* l = find_light(name)) return *l;
  Light l;
  l.name = std::string(name);
  lights.push_back(std::move(l));
  return lights.back();
}

bool Scene::delete_light(std::string_view name) {
  for (auto it = lights.begin(); it != lights.end(); ++it)
    if (it->name == name) {
      lights.erase(it);
      return true;
    }
  return false;
}

core::Result<void> Scene::validate() const {
  SIGNTS_RETURN_IF_ERROR(validate_camera(camera));
  std::size_t gl_lights = 0;
  for (const auto& l : lights) {
    SIGNTS_RETURN_IF_ERROR(validate_light(l));
    gl_lights += l.type != LightType::Global;
  }
  if (gl_lights > kMaxLights) return bad("at most 8 lights that are not global");
  if (!colour_ok(global_light)) return bad("global_light must be in [0, 1]");
  if (!colour_ok(background)) return bad("background must be in [0, 1]");
  return {};
}

glm::mat4 view_matrix(const Camera& camera) {
  return glm::lookAt(camera.location, camera.location + glm::normalize(camera.direction), camera.up);
}

glm::mat4 projection_matrix(const Camera& camera, int width, int height) {
  const float aspect =
      camera.aspect > 0 ? camera.aspect : static_cast<float>(width) / static_cast<float>(std::max(1, height));
  return glm::perspective(glm::radians(camera.fov_deg), aspect, camera.near_z, camera.far_z);
}

std::optional<glm::vec2> project_point(const Camera& camera, int width, int height, glm::vec3 p) {
  const glm::vec4 clip = projection_matrix(camera, width, height) * view_matrix(camera) * glm::vec4(p, 1);
  if (clip.w <= 0) return std::nullopt;
  const glm::vec3 ndc = glm::vec3(clip) / clip.w;
  if (ndc.z < -1 || ndc.z > 1) return std::nullopt;
  return glm::vec2((ndc.x + 1) * 0.5f * static_cast<float>(width),
                   (1 - ndc.y) * 0.5f * static_cast<float>(height));
}

}  // namespace signts::render
