// The three reflectance models as ready-to-evaluate objects: each is built
// from a validated Material (its constructor throws std::invalid_argument),
// precomputes its per-material constants once, and evaluates outgoing radiance
// for one point light (the exact mode, the paper's equations to the letter)
// or for the lights of a scene (the scene-lit mode, see oss/lights.h) without
// ever throwing or returning NaN/Inf.
#pragma once

#include <array>
#include <cstddef>
#include <string_view>
#include <vector>

#include "oss/dipole.h"
#include "oss/lights.h"
#include "oss/oss.h"
#include "oss/params.h"
#include "oss/ward.h"

namespace oss {

// The reflectance models (declared in oss/params.h), one enumerator per class
// below, in ModelTypes' order.
enum class Model { brdf, bssrdf, oss };

struct ModelInfo;  // its registry row (oss/model_info.h)

// One shading point. P is in scene units; N, V are unit vectors (normalised
// again here for safety); T is a tangent hint for Ward's anisotropy, made
// orthogonal to N (any vector not parallel to N works; a zero T, or one
// parallel to N, falls back to a basis around N, make_tangent_frame in
// oss/ward.h). `thickness` is the body's local thickness at P in scene units
// (the thickness bake), 0 where unknown: it attenuates the light that crosses
// the body (OSS, scaled BSSRDF).
struct ShadingPoint {
  Vec3 P{0.0}, N{0.0, 0.0, 1.0}, T{1.0, 0.0, 0.0}, V{0.0, 0.0, 1.0};
  double thickness = 0.0;
};

// The key light of the exact mode, PointLight, is defined in oss/lights.h with
// its check point_light_problem(): radiance() is 0 for a light it rejects.

// A strided view of n 3-vectors: element i, component c is at
// data[i * point_stride + c * component_stride]. Covers structure-of-arrays
// (point_stride 1, component_stride n) and numpy (n, 3) arrays (3, 1).
struct Vec3View {
  const double* data = nullptr;
  std::ptrdiff_t point_stride = 3;
  std::ptrdiff_t component_stride = 1;
  Vec3 operator[](std::size_t i) const noexcept {
    const double* p = data + static_cast<std::ptrdiff_t>(i) * point_stride;
    return {p[0], p[component_stride], p[2 * component_stride]};
  }
};

struct Vec3OutView {
  double* data = nullptr;
  std::ptrdiff_t point_stride = 3;
  std::ptrdiff_t component_stride = 1;
  void set(std::size_t i, const Vec3& v) const noexcept {
    double* p = data + static_cast<std::ptrdiff_t>(i) * point_stride;
    p[0] = v.x;
    p[component_stride] = v.y;
    p[2 * component_stride] = v.z;
  }
};

// n shading points as structure of arrays; thickness: n values, or nullptr
// for 0 everywhere.
struct ShadingBatch {
  std::size_t n = 0;
  Vec3View P, N, T, V;
  const double* thickness = nullptr;
  ShadingPoint operator[](std::size_t i) const noexcept {
    return {P[i], N[i], T[i], V[i], thickness ? thickness[i] : 0.0};
  }
};

// The lights of the scene-lit mode and the visibility of each light at each
// point (1 lit, 0 in shadow, between for soft shadows), point-major:
// visibility[i * count + j] is light j at point i; nullptr means all visible.
// (The scalar radiance_lit() reads one point's row, visibility[j].)
// Lights that light_problem() rejects are skipped.
struct SceneLights {
  const Light* lights = nullptr;
  std::size_t count = 0;
  const double* visibility = nullptr;
  // Optional: lights[j] as PreparedLight (oss/lights.h), which the batch
  // entry points fill once per batch; the same values as without.
  const PreparedLight* prepared = nullptr;
};

// One per-material constant that a model's shader reads, derived by the core
// from the material (its shader_constants(mode), below): the GLSL generator
// declares it as oss_<name> beside the table parameters the shader reads
// (glsl::shader_inputs, oss/glsl.h), baked or as a uniform.
struct DerivedConstant {
  std::string_view name;  // "f_d", "sigma_tr", ...
  int components;         // 1 (float) or 3 (vec3)
  Vec3 value;             // .x for a float
  std::string_view unit;  // "mm^-1", or "" for none
  std::string_view doc;   // what it is, with the paper's equation
};

// What every model class below declares, OSS_MODEL_ENTRY_POINTS(Class,
// enumerator, docstring), each defined in core/src/models/<model>.cpp:
//   static constexpr Model kModel;                // its enumerator
//   static constexpr std::string_view kClassName;  // its Python class, "OssModel"
//   static constexpr std::string_view kClassDoc;   // and that class's docstring
//   explicit Class(const Material& m);            // validates (std::invalid_argument)
//   radiance(point or batch, PointLight)           // the exact mode
//   radiance_lit(point or batch, SceneLights)      // the scene-lit mode
//   radiance_ambient(point or batch, E_front, E_back)
//   std::vector<DerivedConstant> shader_constants(Mode mode) const;
//   static const ModelInfo& info();                // its registry row (oss/model_info.h)
// shader_constants: the constants its node functions (glsl/shaders/<model>/)
// read in the exact or the scene-lit mode, in the order the shader declares
// them. ModelTypes (below) lists the classes.
#define OSS_MODEL_ENTRY_POINTS(Class, enumerator, doc)                                                             \
  static constexpr Model kModel = enumerator;                                                                      \
  static constexpr std::string_view kClassName = #Class;                                                           \
  static constexpr std::string_view kClassDoc = doc;                                                               \
  explicit Class(const Material& m);                                                                               \
  Vec3 radiance(const ShadingPoint& s, const PointLight& light) const noexcept;                                    \
  void radiance(const ShadingBatch& b, const PointLight& light, Vec3OutView out) const noexcept;                   \
  Vec3 radiance_lit(const ShadingPoint& s, const SceneLights& lights) const noexcept;                              \
  void radiance_lit(const ShadingBatch& b, const SceneLights& lights, Vec3OutView out) const noexcept;             \
  Vec3 radiance_ambient(const ShadingPoint& s, const Vec3& E_front, const Vec3& E_back) const noexcept;            \
  void radiance_ambient(const ShadingBatch& b, Vec3View E_front, Vec3View E_back, Vec3OutView out) const noexcept; \
  std::vector<DerivedConstant> shader_constants(Mode mode) const;                                                  \
  static const ModelInfo& info()

// The scene-lit form of every model (README "The two modes"): a shading
// function of one light called inside the light loop, radiance
//   sum_j  visibility_j * E_j * f(L_j),
// E_j the light's irradiance with Blender's falloff (oss/lights.h), in place of
// the exact mode's light_color * L. The forms of f are given with each model.
//
// The ambient entry radiance_ambient(s, E_front, E_back) of every model: the
// scene-lit form's diffuse terms (no Ward lobe) under hemisphere irradiance,
// what Blender's Diffuse and Translucent BSDFs give under the world and what
// an engine's ambient, hemisphere and probe lights give its Lambert term.
// E_front is the irradiance from the hemisphere around N (the integral of the
// incident radiance times NoL over NoL > 0), E_back that from the hemisphere
// around -N (times -NoL over NoL < 0); a uniform ambient radiance L_a gives
// E_front = E_back = pi L_a. The per-light form's cosine-weighted light,
// NoL+ E and (-NoL)+ E, becomes E_front and E_back, with the same per-point
// factors as radiance_lit (each model's `front` and `back` below):
//   radiance = front * E_front + back * E_back.
// No Ward term: an ambient light has no direction for a lobe (three.js's
// materials without an environment map get no ambient specular either).
// Per channel, a negative or NaN irradiance counts as 0 (an SH light probe
// rings below 0 in one channel; the others are kept) and +Inf as the largest
// double, so the result is finite and non-negative, as radiance_lit's.
// The batch form reads E_front[i], E_back[i] at point i (point stride 0:
// the same irradiance everywhere).

// The paper's "BRDF" comparison model (MODELS.md "Model 1"): Ward specular
// plus a Lambert diffuse term of albedo R_d(alpha') * texture_color,
//   radiance = light_color * L * (albedo/pi * NoL + f_ward * NoL).
//
// Scene-lit: f = NoL+ (albedo/pi + f_ward), the same model with E for light * L.
// Ambient: front = albedo/pi, back = 0 (no far side).
class BrdfModel {
 public:
  OSS_MODEL_ENTRY_POINTS(BrdfModel, Model::brdf, "The paper's BRDF comparison model: Ward + Lambert(R_d albedo).");
  // shader_constants, both modes: albedo.

  const Vec3& albedo() const noexcept { return albedo_; }
  const WardParams& ward() const noexcept { return ward_; }

 private:
  WardParams ward_;
  Vec3 albedo_;
};

// The scaled dipole BSSRDF (paper Sec. 3.2, eqs. (2)-(4)). The real-time trick:
// r is the distance from the shaded point to the light, r = k |x - x_light|
// (k in mm per scene unit), instead of an integral over surface points:
//   radiance = light_color * L * S_d(r) = light_color * L / pi * Ft(eta, |NoL|) R_d(r) Ft(eta, NoV).
// Eq. (2) has no cosine factor, so none is applied. Ft at the light side takes
// |NoL|: in the scaled model the light stands in for the entry point, which may
// lie on either side of a thin part (this is what makes the far side glow).
//
// Scene-lit: a light loop has no per-light distance to scale, so r becomes the
// path through the body: the lit side sees the dipole's total diffuse
// reflectance, the far side the same attenuated by the dipole profile across
// the thickness t (in mm, t_mm = thickness * mm_per_unit):
//   f = (1 - Fdr) Ft(NoV) R_d / pi * ( NoL+ + R_d(t_mm)/R_d(0) * (-NoL)+ ).
// Ft(|NoL|) of the light side, which a light loop cannot apply per light, is
// replaced by its cosine-weighted mean over the hemisphere, 1 - Fdr(eta).
// Ambient: front = (1 - Fdr) Ft(NoV) R_d / pi, back = front * R_d(t_mm)/R_d(0).
class BssrdfModel {
 public:
  OSS_MODEL_ENTRY_POINTS(BssrdfModel, Model::bssrdf, "The scaled Jensen dipole BSSRDF, paper eqs. (2)-(4).");
  // shader_constants: alpha, sigma_tr, z_r, z_v; scene-lit also Fdr_eta, R_d_total, R_d_0.

  const DipoleConstants& constants() const noexcept { return dipole_; }
  double k() const noexcept { return k_; }
  FresnelMode fresnel() const noexcept { return fresnel_; }
  double mm_per_unit() const noexcept { return mm_per_unit_; }
  // radiance_lit's and radiance_ambient's per-point factors (front, back).
  void lit_factors(const ShadingPoint& s, Vec3& front, Vec3& back) const noexcept;

 private:
  DipoleConstants dipole_;
  Vec3 R_d_total_;
  double k_;
  double mm_per_unit_;
  FresnelMode fresnel_;
};

// OSS, paper eqs. (5) and (6) (oss/oss.h). f_d is computed once per material.
//
// Scene-lit: f_d is a diffuse reflectance, so the diffuse term becomes
// Lambert's f_d rho_d / pi; the translucency term keeps its ratio to it and
// lights the far side through the body; Ward stays a BRDF:
//   f = f_d rho_d / pi NoL+ + f_d 20 rho_ts / pi * exp(-sigma_tr t_mm) (-NoL)+
//       + f_s f_ward NoL+.
// The 1/dL^2.5 of eq. (6) becomes the light's own 1/d^2 inside E (the
// remaining dL^-0.5 is not a falloff any renderer has), its missing cosine a
// cosine on the far side, and L_all and dL_min have no role. The visibility
// of a far-side point counts occluders other than the body itself: a
// renderer, whose shadow ray meets the body's lit side, applies the
// exp(-sigma_tr t_mm) there instead (python-addon nodes/scene.py).
// Ambient: front = f_d rho_d / pi, back = f_d 20 rho_ts / pi exp(-sigma_tr t_mm).
class OssModel {
 public:
  OSS_MODEL_ENTRY_POINTS(OssModel, Model::oss, "The OSS model, paper eqs. (5) and (6).");
  // shader_constants, both modes: f_d, sigma_tr.

  const Vec3& f_d() const noexcept { return f_d_; }
  // The dipole's sigma_tr = sqrt(3 sigma_a (sigma_a + sigma_s')), mm^-1, of
  // the thickness attenuation.
  const Vec3& sigma_tr() const noexcept { return sigma_tr_; }
  double mm_per_unit() const noexcept { return mm_per_unit_; }
  const WardParams& ward() const noexcept { return ward_; }
  const OssShading& shading() const noexcept { return shading_; }
  // radiance_lit's and radiance_ambient's per-point factors: front (the
  // Lambert term without the Ward lobe) and back (the translucency).
  void lit_factors(const ShadingPoint& s, Vec3& diffuse, Vec3& translucent) const noexcept;

 private:
  WardParams ward_;
  OssShading shading_;
  Vec3 f_d_;
  Vec3 sigma_tr_;
  double mm_per_unit_;
};

// The dipole's check of a validated material (BrdfModel and BssrdfModel run
// it at construction; the free formulas of the Python module too): throws
// std::invalid_argument naming sigma_a + sigma_s unless their sum is large
// enough for the dipole in every channel.
void validate_extinction(const Material& m);

// The parameter-struct views of a Material used by the models.
WardParams ward_params(const Material& m) noexcept;
DipoleParams dipole_params(const Material& m) noexcept;
OssLayer oss_layer(const Material& m) noexcept;
OssShading oss_shading(const Material& m) noexcept;

// A list of model classes.
template <class... M>
struct ModelList {};

// The model classes, in the order of the Model enum and of the registry's
// rows (oss/model_info.h): what visit_model, kModels and the Python module's
// classes (plugin/bind_models.cpp) are built from.
using ModelTypes = ModelList<BrdfModel, BssrdfModel, OssModel>;

namespace models_list {

template <class... M>
constexpr bool in_enum_order(ModelList<M...>) {
  std::size_t i = 0;
  return ((static_cast<std::size_t>(M::kModel) == i++) && ...);
}

template <class... M>
constexpr std::array<Model, sizeof...(M)> enumerators(ModelList<M...>) {
  return {M::kModel...};
}

template <class F, class First, class... Rest>
decltype(auto) visit(Model m, const Material& material, F& f, ModelList<First, Rest...>) {
  if constexpr (sizeof...(Rest) == 0) {
    return f(First(material));
  } else {
    if (m == First::kModel) return f(First(material));
    return visit(m, material, f, ModelList<Rest...>{});
  }
}

}  // namespace models_list

static_assert(models_list::in_enum_order(ModelTypes{}), "ModelTypes lists the classes in the Model enum's order");

// The models, in the order of the Model enum and of the registry's rows
// (which tests/core/test_model_info.cpp checks).
inline constexpr auto kModels = models_list::enumerators(ModelTypes{});

// Calls f(model object) with the model `m` built for the material (its
// constructor validates, throwing std::invalid_argument), and returns what f
// returns: the one place that maps a Model to its class (ModelTypes; a value
// outside the enum gets the last class).
template <class F>
decltype(auto) visit_model(Model m, const Material& material, F&& f) {
  return models_list::visit(m, material, f, ModelTypes{});
}

}  // namespace oss
