// The GLSL generator: assembles the shader library (glsl/shaders/) into
// a complete forward-pass shader pair, or a snippet of node functions, for a
// target dialect, with the material's parameters baked as constants or
// exposed as uniforms; for one key light (the exact mode) or for up to
// kMaxLights scene lights in a loop (the scene-lit mode). Per-material
// constants that do not vary per pixel (OSS f_d and sigma_tr, the dipole's
// alpha', sigma_tr, z_r, z_v, R_d, R_d(0), Fdr, the BRDF albedo) are computed
// here, on the CPU, by the core.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "oss/models.h"  // Model, Material

namespace oss::glsl {

enum class Target { gles100, gles300, glsl330, vk450 };
enum class LightType { point, directional };
enum class Precision { highp, mediump };
// The two modes (README "The two modes", oss/params.h ModeMask): exact, one key
// light and the paper's equations; scene, the models' radiance_lit forms inside
// a light loop over the engine's lights.
using Lighting = Mode;  // oss::Mode (oss/params.h): one type of the mode in every layer

// The largest compile-time light count of the scene-lit mode (OSS_MAX_LIGHTS).
inline constexpr int kMaxLights = 16;

std::string_view target_name(Target t) noexcept;
Target target_from_name(std::string_view name);  // throws std::invalid_argument
std::string_view light_name(LightType l) noexcept;
LightType light_from_name(std::string_view name);
std::string_view precision_name(Precision p) noexcept;
Precision precision_from_name(std::string_view name);

// One input the model's shader reads: a table parameter used per pixel, or a
// per-material constant derived by the core. Its GLSL name is "oss_" + name
// (with the material's identifier inserted when one is given).
struct ShaderInput {
  std::string name;  // "f_d", "alpha_x", ...
  int components;    // 1 (float) or 3 (vec3)
  Vec3 value;        // .x for a float
  std::string unit;
  std::string doc;
  bool derived;  // computed by the core, not a table parameter
};

// The inputs of a model's shader, in a fixed order, with the material's
// values (isotropic: one roughness, alpha_x, for both directions), for the
// exact or the scene-lit mode. Throws std::invalid_argument if the material is
// invalid for the model.
std::vector<ShaderInput> shader_inputs(Model model, const Material& material, bool isotropic = false,
                                       Lighting lighting = Lighting::exact);

// The compile-time switches of a model in a mode (table Enum and Bool
// parameters that the mode reads): {"OSS_WARD_VARIANT", 0}, ...
std::vector<std::pair<std::string, int>> shader_switches(Model model, const Material& material,
                                                         Lighting lighting = Lighting::exact);

// The index of every choice of the Enum parameters that a model reads in a
// mode, as the shaders compare OSS_WARD_VARIANT with them:
// {"OSS_WARD_VARIANT_ORIGINAL", 0}, {"OSS_WARD_VARIANT_DUER", 1}, ...
std::vector<std::pair<std::string, int>> shader_choices(Model model, Lighting lighting = Lighting::exact);

// Whether a model's shader reads the thickness (the a_thickness attribute):
// OSS in both modes, the scaled BSSRDF in the scene-lit mode.
bool reads_thickness(Model model, Lighting lighting) noexcept;

// The OCIO config that Debian's Blender ships: the default of the export.
inline constexpr const char* kBlenderOcioConfig = "/usr/share/blender/datafiles/colormanagement/config.ocio";

// An OpenColorIO display/view transform appended to the fragment shader.
struct OcioOptions {
  std::string config_path;  // an OCIO config file (e.g. Blender's config.ocio)
  std::string view;         // a view of the display, e.g. "Standard"
  std::string display;      // empty: the config's default display
};

// A lookup texture that the OCIO transform samples; the engine uploads it.
struct OcioTexture {
  std::string sampler;                        // the GLSL sampler name
  unsigned width = 0, height = 0, depth = 0;  // depth > 0 for a 3D texture
  int channels = 0;                           // 1 (red) or 3 (RGB)
  bool linear = true;                         // interpolation: linear or nearest
  std::vector<float> values;                  // width * height * depth * channels floats
};

struct Options {
  Model model = Model::oss;
  Target target = Target::gles300;
  Material material;                   // build with oss::make_material()
  bool uniforms = false;               // material inputs as uniforms (default: baked constants)
  bool isotropic = false;              // with uniforms: one roughness uniform (needs alpha_x == alpha_y);
                                       // baked materials with equal roughnesses are isotropic anyway
  LightType light = LightType::point;  // the exact mode's key light
  int lights = 0;                      // 0: the exact mode (one key light); 1..kMaxLights: the
                                       // scene-lit mode with OSS_MAX_LIGHTS = lights
  bool thickness = true;               // read a_thickness where the model uses it (reads_thickness);
                                       // false: thickness 0, the paper's form, and no attribute
  Precision precision = Precision::highp;
  bool snippet = false;  // node functions only, no main()
  std::string name;      // material name (sanitised into identifiers); may be empty
  std::optional<OcioOptions> ocio;
};

struct Shader {
  std::string vertex;                 // empty for a snippet
  std::string fragment;               // the fragment shader, or the snippet
  std::vector<OcioTexture> textures;  // OCIO lookup textures (may be empty)
  std::string node_function;          // e.g. "node_oss_oss", "node_oss_oss_skin", "node_oss_oss_lit"
  bool reads_thickness = false;       // the vertex shader reads a_thickness (location 4)
};

// Generates the shader; deterministic (the same options give the same bytes).
// Throws std::invalid_argument on invalid options (naming the option) and
// std::runtime_error on OCIO failures (naming the config, display or view).
Shader generate(const Options& options);

// A shader library: any number of materials in one translation unit
// (README "A shader library of many materials"). Each material gets its own
// inputs (oss_<id>_*), node functions (node_oss_<model>_<id>, ..._lit_<id>)
// and copies of the model functions (oss_<id>_f_ward, ...) with its switches
// (Ward variant, L_all, Fresnel, isotropy) resolved at generation time: no
// global variant macro. <id> comes from the material's name
// (sanitize_identifier; "material" when empty).
enum class OnClash {
  rename,  // a material whose identifiers clash with an earlier one's gets <id>_2, _3, ...
  refuse,  // std::invalid_argument naming both materials and the identifier
};

struct LibraryMaterial {
  std::string name;        // as given
  std::string identifier;  // <id> in the GLSL names
  Model model;
  std::string node_function;  // the one main() calls: node_oss_<model>[_lit|_thickness]_<id>
  int index;                  // main()'s oss_material value for this material
};

struct Library {
  std::string vertex;    // empty for a snippet
  std::string fragment;  // every material's functions and, unless a snippet, a main()
                         // that shades with material oss_material (an int uniform)
  std::vector<OcioTexture> textures;
  std::vector<LibraryMaterial> materials;  // in the order given
  bool reads_thickness = false;            // the vertex shader reads a_thickness
};

// Generates one shader of several materials. Per material: model, material,
// name, uniforms, isotropic. For the whole shader, from materials[0], which
// the others must equal (an error names the two materials and the option):
// target, precision, light, lights, thickness, snippet, ocio. Throws
// std::invalid_argument on invalid options or refused clashes.
Library generate_library(const std::vector<Options>& materials, OnClash on_clash = OnClash::rename);

// A material name made into a GLSL identifier fragment: [A-Za-z0-9_] only, no
// "__" (reserved), not starting with a digit, at most 48 characters;
// "material" when nothing usable is left.
std::string sanitize_identifier(std::string_view name);
// Text safe inside a // comment: printable ASCII without backslashes.
std::string sanitize_comment(std::string_view text);

// The name of the GLSL input for a shader input (or light/camera uniform).
std::string input_identifier(std::string_view material_id, std::string_view name);

}  // namespace oss::glsl
