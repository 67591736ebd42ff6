// The three.js target: an ES module whose createMaterial() returns a ready
// THREE.ShaderMaterial of one model and material, built on the generator's
// GLSL ES 3.00 node functions (generate() with snippet = true) and lit by
// three.js's own lights (`lights: true`, UniformsLib.lights): PointLight,
// SpotLight, DirectionalLight (and their shadow maps), with no wiring by the
// application. README "Use in three.js" documents the module.
#pragma once

#include <string>

#include "oss/glsl.h"

namespace oss::glsl {

// The three.js version the module's shader chunks were written against and
// tested with (web/package.json pins it).
inline constexpr const char* kThreejsVersion = "0.187.0";

// The module's text. Reads of `options`: model, material, uniforms,
// isotropic, light (the exact mode's key light: the scene's first PointLight,
// or with LightType::directional its first DirectionalLight), lights (0: the
// exact mode; N > 0: the scene-lit mode over at most N of three.js's direct
// lights, each evaluated with the model's radiance_lit form), thickness (a
// geometry attribute `a_thickness`), precision, name. The target must be
// gles300 (WebGL 2), snippet false and ocio empty (three.js applies its own
// output colour space and tone mapping): otherwise std::invalid_argument.
// Deterministic, like generate().
std::string threejs_module(const Options& options);

}  // namespace oss::glsl
