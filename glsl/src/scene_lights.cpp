// The scene-lit mode's light interface (see scene_lights.h).
#include "scene_lights.h"

#include <sstream>
#include <utility>
#include <vector>

namespace oss::glsl {
namespace {

struct LightArray {
  const char* type;
  const char* name;
  bool highp;  // highp even in a mediump shader: positions (as the key light's), and
               // the spot cone's direction and cosine (its edge is a difference near 1)
  const char* doc;
};

// The per-light arrays, in block order. In std140 every element of an array
// of scalars, vec2 or vec3 takes 16 bytes (the array stride rounds up to vec4).
const std::vector<LightArray>& light_arrays() {
  static const std::vector<LightArray> kArrays = {
      {"int", "oss_light_type", false, "0 point, 1 spot, 2 sun"},
      {"vec3", "oss_light_position", true, "world space, scene units (point, spot)"},
      {"vec3", "oss_light_direction", true, "the way the light shines (spot, sun)"},
      {"vec3", "oss_light_color", false, "linear RGB, >= 0"},
      {"float", "oss_light_power", false, "W (point, spot); sun: strength, W m^-2"},
      {"vec2", "oss_light_spot", true, "cos(spot_size / 2), spot_blend"},
      {"float", "oss_light_shadow", false, "the engine's shadow factor: 1 lit, 0 in shadow"},
  };
  return kArrays;
}

}  // namespace

std::string scene_light_defines(const Options& o) {
  std::ostringstream s;
  s << "#define OSS_MAX_LIGHTS " << o.lights << "  // the light arrays' size\n";
  // The point and spot lights' distance clamp (core sample_light): 1e-4 scene
  // units, and 1e-2 where highp is missing (1e-4^2 underflows fp16).
  if (o.target == Target::gles100 || o.target == Target::gles300)
    s << "#ifdef GL_FRAGMENT_PRECISION_HIGH\n#define OSS_HIGHP_MIN_DIST 1e-4\n#else\n"
      << "#define OSS_HIGHP_MIN_DIST 1e-2\n#endif\n";
  else
    s << "#define OSS_HIGHP_MIN_DIST 1e-4\n";
  if (o.precision == Precision::mediump)
    s << "#define OSS_LIGHT_E_MAX 16384.0  // mediump: irradiance below fp16's 65504\n";
  return s.str();
}

std::string scene_light_uniforms(const Options& o) {
  std::ostringstream s;
  s << "// The scene lights (the engine's light list; oss_light_count <= OSS_MAX_LIGHTS):\n"
    << "#ifndef OSS_LIGHT_UNIFORMS\n#define OSS_LIGHT_UNIFORMS\n";
  if (o.target == Target::vk450) {
    // std140: oss_light_count at offset 0, array k (in this order) at byte
    // 16 + 16 * OSS_MAX_LIGHTS * k, element j at + 16 j.
    s << "// std140: count at byte 0; the k-th array below at 16 + 16 * OSS_MAX_LIGHTS * k,\n"
      << "// element j at + 16 j (every element, float or vec3, takes 16 bytes).\n"
      << "layout(std140, set = 0, binding = 2) uniform OssLights {\n"
      << "  int oss_light_count;\n";
    for (const auto& a : light_arrays())
      s << "  " << a.type << " " << a.name << "[OSS_MAX_LIGHTS];  // " << a.doc << "\n";
    s << "};\n";
  } else {
    s << "uniform int oss_light_count;\n";
    for (const auto& a : light_arrays())
      s << "uniform " << (a.highp ? "OSS_HIGHP " : "") << a.type << " " << a.name << "[OSS_MAX_LIGHTS];  // " << a.doc
        << "\n";
  }
  s << "#endif\n";
  return s.str();
}

}  // namespace oss::glsl
