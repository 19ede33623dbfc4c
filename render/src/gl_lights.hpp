// SPDX-License-Identifier: MIT
#pragma once
// The seed's Lights collection on OpenGL fixed-function lights. Call with a
// current context and the view matrix loaded as GL_MODELVIEW, so positions
// and directions given in object space are transformed as GL expects.
#include "signts/render/scene.hpp"

namespace signts::render {

/// Enables one GL light per non-global light (in order, GL_LIGHT0..7) and
/// disables the rest; sets the light model ambient to GlobalLight plus the
/// ambient of every Global light (clamped to 1).
void apply_lights(const Scene& scene);

}  // namespace signts::render
