// The names of the generator's choices (oss/glsl.h): targets, light types and
// precisions, as the command line, the Python module and the files spell them.
#include <stdexcept>
#include <string>

#include "oss/glsl.h"

namespace oss::glsl {

std::string_view target_name(Target t) noexcept {
  switch (t) {
    case Target::gles100:
      return "gles100";
    case Target::gles300:
      return "gles300";
    case Target::glsl330:
      return "glsl330";
    case Target::vk450:
      return "vk450";
  }
  return "gles300";
}

Target target_from_name(std::string_view name) {
  for (Target t : {Target::gles100, Target::gles300, Target::glsl330, Target::vk450})
    if (target_name(t) == name) return t;
  throw std::invalid_argument("unknown target '" + std::string(name) +
                              "': expected one of: gles100, gles300, glsl330, vk450");
}

std::string_view light_name(LightType l) noexcept { return l == LightType::point ? "point" : "directional"; }

LightType light_from_name(std::string_view name) {
  if (name == "point") return LightType::point;
  if (name == "directional") return LightType::directional;
  throw std::invalid_argument("unknown light type '" + std::string(name) + "': expected point or directional");
}

std::string_view precision_name(Precision p) noexcept { return p == Precision::highp ? "highp" : "mediump"; }

Precision precision_from_name(std::string_view name) {
  if (name == "highp") return Precision::highp;
  if (name == "mediump") return Precision::mediump;
  throw std::invalid_argument("unknown precision '" + std::string(name) + "': expected highp or mediump");
}

}  // namespace oss::glsl
