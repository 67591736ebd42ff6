// The scene-lit mode's light interface (see oss/glsl.h, README "Exporting GLSL
// for an engine"): the defines and the light arrays the engine fills.
#pragma once

#include <string>

#include "oss/glsl.h"

namespace oss::glsl {

// The prelude's scene-lit defines: OSS_MAX_LIGHTS and the distance clamp.
std::string scene_light_defines(const Options& o);

// The light arrays: plain uniforms (gles100, gles300, glsl330), or the std140
// block OssLights (vk450, set 0, binding 2), guarded so that several snippets
// can share one declaration.
std::string scene_light_uniforms(const Options& o);

}  // namespace oss::glsl
