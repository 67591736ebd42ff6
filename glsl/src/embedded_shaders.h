// The shader library (glsl/shaders/: the shared files and one folder per
// model), embedded at build time under each file's base name.
#pragma once

#include <string_view>
#include <vector>

namespace oss::glsl {

struct EmbeddedShader {
  std::string_view file;    // "ward.glsl"
  std::string_view source;  // its text
};

const std::vector<EmbeddedShader>& embedded_shaders();

}  // namespace oss::glsl
