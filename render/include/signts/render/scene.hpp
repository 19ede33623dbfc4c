// SPDX-License-Identifier: MIT
#pragma once
// The receiver's scene, as the seed document's Visicast Broadcast Receiver
// exposes it: a Camera, a Lights collection, a GlobalLight colour and a
// BackColor.
//
// READ ME FIRST: every position and direction is in the avatar's object space
// (codec/include/signts/codec/skeleton.hpp): +Y up, +Z toward the viewer,
// +X the avatar's left (the viewer's right), millimetres. Angles are degrees.
#include <cstddef>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "signts/core/result.hpp"

namespace signts::render {

/// The seed's Colour object: r, g, b, a in [0, 1].
struct Colour {
  float r = 0, g = 0, b = 0, a = 1;
  bool operator==(const Colour&) const = default;
};

/// The seed's TVR_LightType; the values are the document's and never change.
enum class LightType : int { Directional = 0, Positional = 1, Spot = 2, Global = 3 };
std::string_view to_string(LightType type);  ///< "directional", "positional", "spot", "global"

/// The seed's Light object. Which fields matter depends on `type`:
/// Directional uses `direction` (the way the light travels, from the light
/// toward the scene); Positional uses `position` and the attenuations; Spot
/// uses `position`, `direction`, `cutoff_deg`, `exponent` and the
/// attenuations; Global only adds `ambient` to the global ambient light.
/// `ambient`, `diffuse` and `specular` apply to every type except Global,
/// which uses only `ambient`.
struct Light {
  std::string name;
  LightType type = LightType::Directional;
  Colour ambient{0, 0, 0, 1};
  Colour diffuse{1, 1, 1, 1};
  Colour specular{0, 0, 0, 1};
  float cutoff_deg = 180;  ///< spot half-angle, [0, 90], or 180 for no cone
  float exponent = 0;      ///< spot falloff, [0, 128]
  float constant_attenuation = 1;
  float linear_attenuation = 0;     ///< per mm
  float quadratic_attenuation = 0;  ///< per mm^2
  glm::vec4 position{0, 0, 1, 0};   ///< the seed's VertexLP (x, y, z, w); w = 0 puts it at infinity
  glm::vec3 direction{0, 0, -1};
  bool operator==(const Light&) const = default;
};

/// The seed's Camera object. `fov_deg` is the vertical field of view;
/// `aspect` is width / height, or 0 to take it from the image size.
struct Camera {
  glm::vec3 location{0, 1385, 2500};
  glm::vec3 direction{0, 0, -1};  ///< the seed's "face"
  glm::vec3 up{0, 1, 0};
  float fov_deg = 19;
  float aspect = 0;
  float near_z = 100;
  float far_z = 10000;
  bool operator==(const Camera&) const = default;
};

/// Everything besides the avatar that decides how a frame looks.
struct Scene {
  Camera camera;
  std::vector<Light> lights;                    ///< at most kMaxLights that are not Global
  Colour global_light{0.22f, 0.22f, 0.24f, 1};  ///< the seed's GlobalLight (ambient)
  Colour background{0.50f, 0.58f, 0.66f, 1};    ///< the seed's BackColor

  /// The default scene: a broadcast signer window (head to waist, hands in
  /// signing space), a key, a fill and a rim light. See docs/tools/render.md.
  static Scene standard();
  /// The light called `name`, or nullptr.
  Light* find_light(std::string_view name);
  const Light* find_light(std::string_view name) const;
  /// The seed's Lights.Create(name): the existing light, or a new default one.
  Light& create_light(std::string_view name);
  /// The seed's Lights.Delete(name); false if there was none.
  bool delete_light(std::string_view name);
  /// Checks every value (InvalidArgument, naming the field).
  core::Result<void> validate() const;
};

/// OpenGL fixed-function lighting offers eight lights.
inline constexpr std::size_t kMaxLights = 8;

/// The camera's world-to-eye matrix (a look-at along `direction`).
glm::mat4 view_matrix(const Camera& camera);
/// The camera's perspective projection for an image of `width` x `height`.
glm::mat4 projection_matrix(const Camera& camera, int width, int height);
/// Pixel coordinates (x right, y down, pixel centres at +0.5) of object-space
/// point `p` in a `width` x `height` image, or nullopt if it is behind the
/// camera or outside the near/far range. Uses the renderer's exact matrices.
std::optional<glm::vec2> project_point(const Camera& camera, int width, int height, glm::vec3 p);

}  // namespace signts::render
