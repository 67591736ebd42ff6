// The names of the generator's choices (oss/glsl.h): targets, light types and
// precisions, as the command line, the Python module and the files spell them.
#include <stdexcept>
#include <string>

#include "oss/enum_names.h"
#include "oss/glsl.h"

namespace oss::glsl {

namespace {

constexpr EnumName<Target> kTargets[] = {
    {Target::gles100, "gles100"}, {Target::gles300, "gles300"}, {Target::glsl330, "glsl330"}, {Target::vk450, "vk450"}};
constexpr EnumName<LightType> kLights[] = {{LightType::point, "point"}, {LightType::directional, "directional"}};
constexpr EnumName<Precision> kPrecisions[] = {{Precision::highp, "highp"}, {Precision::mediump, "mediump"}};

}  // namespace

std::string_view target_name(Target t) noexcept { return name_in(kTargets, t); }

Target target_from_name(std::string_view name) {
  if (const auto t = value_in(kTargets, name)) return *t;
  throw std::invalid_argument("unknown target '" + std::string(name) + "': expected one of: " + names_in(kTargets));
}

std::string_view light_name(LightType l) noexcept { return name_in(kLights, l); }

LightType light_from_name(std::string_view name) {
  if (const auto l = value_in(kLights, name)) return *l;
  throw std::invalid_argument("unknown light type '" + std::string(name) + "': expected " + names_in(kLights, " or "));
}

std::string_view precision_name(Precision p) noexcept { return name_in(kPrecisions, p); }

Precision precision_from_name(std::string_view name) {
  if (const auto p = value_in(kPrecisions, name)) return *p;
  throw std::invalid_argument("unknown precision '" + std::string(name) + "': expected " +
                              names_in(kPrecisions, " or "));
}

}  // namespace oss::glsl
