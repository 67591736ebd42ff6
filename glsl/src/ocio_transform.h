// The OpenColorIO display/view transform as GLSL (OCIO's GPU shader API).
#pragma once

#include <string>
#include <vector>

#include "oss/glsl.h"

namespace oss::glsl {

struct OcioShader {
  std::string text;      // the GLSL declarations and function, as OCIO writes them
  std::string function;  // its name: vec4 function(vec4 color)
  std::vector<OcioTexture> textures;
};

// Throws std::runtime_error naming the config file, display or view.
OcioShader ocio_shader(const OcioOptions& options, Target target);

}  // namespace oss::glsl
