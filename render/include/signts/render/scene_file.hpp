// SPDX-License-Identifier: MIT
#pragma once
// The scene file (docs/tools/render.md): a line-oriented text format that
// edits a Scene, one statement per line, '#' starts a comment.
//
//   background  COLOUR
//   global_light COLOUR
//   camera PROPERTY VALUES [PROPERTY VALUES ...]
//   light NAME PROPERTY VALUES [PROPERTY VALUES ...]   (creates NAME if absent)
//   light NAME delete
//   lights clear
//
// COLOUR is "#rrggbb" or three or four numbers in [0, 1]. Camera properties:
// location, direction (or face), target, up, fov, aspect, near (nearZ),
// far (farZ). Light properties: type (directional|positional|spot|global or
// 0..3), ambient, diffuse, specular, position (x y z [w]), direction,
// cutoff, exponent, attenuation (c l q), constant, linear, quadratic.
#include <string>
#include <string_view>

#include "signts/core/result.hpp"
#include "signts/render/scene.hpp"

namespace signts::render {

/// Applies the statements of `text` to `scene` (usually Scene::standard()).
/// Errors are Syntax or InvalidArgument with Location::at_line; the result
/// is validated. `scene` is left unchanged on error.
core::Result<void> apply_scene_text(std::string_view text, Scene& scene);
/// Reads a scene file and applies it; errors name the file.
core::Result<void> apply_scene_file(const std::string& path, Scene& scene);
/// Applies one statement, e.g. "camera fov 20" (what --light and friends use).
core::Result<void> apply_scene_statement(std::string_view statement, Scene& scene);
/// The scene as a complete scene file (applying it to any scene after
/// "lights clear" gives the same scene back).
std::string format_scene(const Scene& scene);

/// "#rrggbb", "r,g,b", "r,g,b,a" or "r g b" (floats in [0, 1]).
core::Result<Colour> parse_colour(std::string_view text);
/// "x,y,z" or "x y z".
core::Result<glm::vec3> parse_vec3(std::string_view text);

}  // namespace signts::render
