// The three.js target's fragment shader (threejs.cpp writes the module
// around it): the generator's node functions inside three.js's own light
// loop. Private to oss::glsl (threejs.cpp, threejs_fragment.cpp).
#pragma once

#include <string>
#include <vector>

#include "oss/glsl.h"

namespace oss::glsl::threejs_detail {

// One of the shader's inputs as a uniform of the material (--uniforms).
struct Uniform {
  std::string glsl_name;  // oss_<name>
  std::string name;       // the input's name
  int components;
  Vec3 value;
  bool derived;
};

// What an export is, from its options: checked, with its shader snippet and
// the names of the entries the fragment shader calls.
struct ThreeExport {
  bool scene = false;  // scene-lit (--lights N > 0), else the exact mode
  Lighting lighting = Lighting::exact;
  bool thickness = false;                            // reads a thickness (attribute or map)
  bool directional = false;                          // exact mode: a DirectionalLight as the key light
  Shader shader;                                     // the generator's snippet
  std::string id;                                    // the material's identifier ("" without a name)
  std::string node;                                  // the exact mode's node function
  std::string point_node, light_node, ambient_node;  // scene-lit: the per-point, per-light and ambient entries
  std::vector<Uniform> uniforms;                     // --uniforms: the inputs as uniforms
};

// Throws std::invalid_argument where the options do not apply to three.js.
ThreeExport plan_export(const Options& options);

// The fragment shader's text (before the module escapes it).
std::string fragment_shader(const Options& options, const ThreeExport& e);

}  // namespace oss::glsl::threejs_detail
