// The parameter table: the single description of every material parameter
// (name, type, unit, default, range, one-line doc; the models that read it
// come from the models' registry rows). Node sockets, GLSL uniforms, Python
// keyword arguments and the docs are generated from it; adding a parameter
// touches this header's Material struct, the table in params.cpp and the
// registry rows (core/src/models/<model>.cpp) of the models that read it.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "oss/common.h"
#include "oss/fresnel.h"
#include "oss/ward.h"

namespace oss {

// The reflectance models: the enumerators are in oss/models.h, beside the
// model classes.
enum class Model;

// A model's bit in the masks of the models that read a parameter.
inline unsigned model_bit(Model m) noexcept { return 1u << static_cast<unsigned>(m); }

// The two ways a material is lit (README "The two modes"): exact, one key
// light and the paper's equations to the letter; scene, a shading function
// inside the renderer's light loop (oss/models.h, SceneLights). Bit mask of
// the modes that read a parameter.
enum ModeMask : unsigned {
  kModeExact = 1u << 0,
  kModeScene = 1u << 1,
  kModeAll = kModeExact | kModeScene,
};

// The mode itself: one type for the models, the fit (FitMode) and the GLSL
// generator (glsl::Lighting), and one parser of its two names.
enum class Mode { exact, scene };
inline unsigned mode_bit(Mode m) noexcept { return m == Mode::exact ? kModeExact : kModeScene; }
std::string_view mode_name(Mode m) noexcept;  // "exact", "scene"
// Throws std::invalid_argument: "mode = 'NAME': expected 'scene' or 'exact'".
Mode mode_from_name(std::string_view name);

std::string_view model_name(Model m) noexcept;
// Throws std::invalid_argument naming the allowed models.
Model model_from_name(std::string_view name);

// Every material parameter, with its unit beside it. Defaults and ranges live
// in the table (params.cpp) only: build a Material with make_material(), not
// by hand (a value-initialised Material is all zeros and invalid).
struct Material {
  Vec3 sigma_a{0.0};   // mm^-1, absorption
  Vec3 sigma_s{0.0};   // mm^-1, reduced scattering sigma_s'
  double eta = 0;      // relative index of refraction (dipole)
  double eta_t = 0;    // OSS top-boundary index (follows eta)
  double eta_b = 0;    // OSS bottom-boundary index (follows eta)
  double g = 0;        // Henyey-Greenstein anisotropy
  double d = 0;        // mm, OSS layer depth
  double alpha_x = 0;  // Ward roughness along T
  double alpha_y = 0;  // Ward roughness along B
  double rho_s = 0;    // Ward specular coefficient
  WardVariant ward_variant = WardVariant::original;
  double rho_d = 0;                          // OSS diffuse coefficient
  double rho_ts = 0;                         // OSS translucency coefficient
  Vec3 f_s{0.0};                             // OSS specular colour
  double dL_min = 0;                         // m, OSS light-distance clamp
  bool L_all = false;                        // OSS: light intensity on every term
  Vec3 texture_color{0.0};                   // BRDF model: texture colour times albedo
  double k = 0;                              // mm per scene unit, scaled-dipole distance scale
  FresnelMode fresnel = FresnelMode::exact;  // dipole Ft: exact or Schlick
  double mm_per_unit = 0;                    // mm per scene unit: thickness to mm, OSS dL to m
};

enum class ParamType { Float, Color, Enum, Bool };

// A pointer to the Material field a table row describes.
using ParamField = std::variant<double Material::*, Vec3 Material::*, bool Material::*, WardVariant Material::*,
                                FresnelMode Material::*>;

struct ParamInfo {
  std::string_view name;  // the identifier: C++, GLSL, Python, socket keys, files
  // What an artist reads (UTF-8): the node's socket, the panel's field, the
  // README; the symbol of the paper after the words ("Absorption σa").
  std::string_view label;
  // The panel of inputs it sits in, as Principled groups its own: "Base"
  // (no panel, first), "Subsurface", "Specular", "Translucency", "Light",
  // "Advanced" (param_groups(), in that order).
  std::string_view group;
  ParamType type;
  std::string_view unit;  // "" for dimensionless
  Vec3 default_value;     // a Float, Bool or Enum index uses .x
  double min;             // inclusive unless min_exclusive
  double max;             // inclusive
  bool min_exclusive;
  std::string_view choices;  // Enum only: "a|b|c", in index order
  std::string_view doc;
  std::string_view follows;  // a parameter whose value this one takes unless set
  ParamField field;
  // What reads it, from the models' registry rows (ModelInfo::reads_exact and
  // reads_scene, oss/model_info.h), not from this table's rows: the models
  // (model_bit masks) that read it in the exact and in the scene-lit mode
  // (the scaled BSSRDF reads mm_per_unit for the thickness, which its exact
  // mode has not), their union, and the modes (ModeMask) in which any reads it.
  unsigned read_exact = 0, read_scene = 0;
  unsigned models = 0, modes = 0;
};

// Whether a model reads a parameter in a mode (kModeExact, kModeScene, or
// kModeAll: in either).
inline bool param_read(const ParamInfo& p, Model m, unsigned mode) noexcept {
  const unsigned bit = model_bit(m);
  return ((mode & kModeExact) && (p.read_exact & bit)) || ((mode & kModeScene) && (p.read_scene & bit));
}

// The table, in a fixed order (the order of sockets and uniforms).
const std::vector<ParamInfo>& param_table();
// Throws std::invalid_argument listing the known names.
const ParamInfo& param_info(std::string_view name);
// The choices of an Enum row, split.
std::vector<std::string_view> param_choices(const ParamInfo& info);
// The groups of inputs, in the order the node and the panel show them.
const std::vector<std::string_view>& param_groups();
// A unit as it is read ("mm^-1" -> "mm⁻¹", UTF-8); "" for dimensionless.
std::string unit_label(std::string_view unit);

// A value given for a parameter: a number (Float, Bool, or a grey Color), a
// colour, or a choice name (Enum; a Bool also takes "true"/"false").
using ParamValue = std::variant<double, Vec3, std::string>;
using ParamList = std::vector<std::pair<std::string, ParamValue>>;

// Sets one parameter, checking its name, type and range; throws
// std::invalid_argument naming the parameter, the value and the range.
void set_param(Material& m, std::string_view name, const ParamValue& value);
// Reads one parameter as a number (Float, Bool, Enum index) or a colour.
ParamValue get_param(const Material& m, std::string_view name);

// Checks every field against the table; throws like set_param.
void validate(const Material& m);

// Builds a material: the table's defaults, then the preset (if not empty),
// then the overrides in order. eta_t and eta_b follow eta unless they are
// given themselves. Throws std::invalid_argument on an unknown preset or
// parameter and on any value out of range.
Material make_material(std::string_view preset = {}, const ParamList& overrides = {});

}  // namespace oss
