// The lights of a scene, with Blender's own falloff: the inputs of the
// scene-lit mode (README "The two modes"), where each model is a shading
// function called once per light inside a renderer's light loop, as the
// paper's Unity shaders were.
//
// A light gives, at a shaded point, the unit vector L toward it, its distance,
// and its irradiance E on a surface facing it (W m^-2 per RGB channel, scene
// units taken as metres, as Blender does: Blender's falloff ignores the unit
// scale). E takes the place of the paper's light_color * L.
//
// Measured in Blender 3.4 (EEVEE and Cycles), a white Diffuse BSDF facing a
// light shows the radiance E / pi with
//   point: E = color * power / (4 pi d^2)                    (power in W)
//   spot:  E = color * power / (4 pi d^2) * spotmask         (Cycles 3.4's
//          spot_light_attenuation: with c = dot(-L, axis), c0 = cos(size/2),
//          s = (1 - c0) blend: 0 for c <= c0, else c * smoothstep(0, s, c - c0));
//          Cycles 4.0 and later drop the factor c (spot_light_attenuation is
//          smoothstep((c - c0) / s) alone): Light::spot_cosine = false
//   sun:   E = color * strength                              (strength in W m^-2)
#pragma once

#include <algorithm>
#include <cmath>
#include <glm/common.hpp>
#include <limits>
#include <string>

#include "oss/common.h"
#include "oss/enum_names.h"

namespace oss {

enum class LightType { point, spot, sun };

// The light types as the Python module and the add-on spell them (oss.Light's
// `type`, Blender's light types in lower case).
inline constexpr EnumName<LightType> kLightTypes[] = {
    {LightType::point, "point"}, {LightType::spot, "spot"}, {LightType::sun, "sun"}};

// An amount of light (a colour channel, a power, an intensity) that a light
// may have: finite and >= 0. Written so that NaN fails.
inline bool usable_amount(double v) noexcept { return v >= 0.0 && v <= std::numeric_limits<double>::max(); }

inline bool all_finite(const Vec3& v) noexcept {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

struct Light {
  LightType type = LightType::point;
  Vec3 position{0.0, 0.0, 1.0};    // point, spot: world space, scene units
  Vec3 direction{0.0, 0.0, -1.0};  // spot, sun: the way the light shines (its object's -Z)
  Vec3 color{1.0};                 // linear RGB, >= 0
  double power = 1000.0;           // point, spot: W; sun: strength, W m^-2
  double spot_size = kPi / 4.0;    // spot: full cone angle, rad, (0, pi]
  double spot_blend = 0.15;        // spot: softness of the cone's edge, [0, 1]
  bool spot_cosine = true;         // spot: the mask times c, as Cycles 3.x (false: Cycles 4.0+)
};

// The key light of the exact mode (oss/models.h radiance()): a point light at
// `position` (scene units) of colour `color` and intensity L. MODELS.md, the
// GLSL uniforms and the Python keywords call them light_position, light_color
// and L; the problems below use those names.
struct PointLight {
  Vec3 position{0.0, 0.0, 1.0};
  Vec3 color{1.0};  // linear RGB, >= 0
  double L = 1.0;   // >= 0
};

// The reason a key light is unusable, or "" when it is fine: a NaN or
// infinite position, a NaN, infinite or negative colour or intensity. The
// models' exact-mode radiance() is 0 for such a light (it would render NaN or
// negative pixels), as the light loop skips a Light that light_problem()
// rejects.
std::string point_light_problem(const PointLight& light);

// radiance()'s check, without building a message: true exactly when
// point_light_problem() is "" (tests/core/test_models.cpp checks that they agree).
inline bool point_light_usable(const PointLight& light) noexcept {
  return all_finite(light.position) && usable_amount(light.color.x) && usable_amount(light.color.y) &&
         usable_amount(light.color.z) && usable_amount(light.L);
}

// What a light gives at one point.
struct LightSample {
  Vec3 L{0.0, 0.0, 1.0};  // unit, toward the light
  double dist = 0.0;      // scene units (a sun: 0, it has no position)
  Vec3 E{0.0};            // irradiance on a surface facing the light
};

// The reason a light is unusable, or "" when it is fine: a NaN, Inf or
// negative colour or power, a zero direction, a spot angle or blend out of
// range. Renderers skip such lights (they would render NaN or negative pixels);
// `name` goes into the message.
std::string light_problem(const Light& light, const std::string& name);

// The light loop's check, without building a message: true exactly when
// light_problem() is "" (tests/core/test_lights.cpp checks that they agree).
inline bool light_usable(const Light& light) noexcept {
  if (!(usable_amount(light.color.x) && usable_amount(light.color.y) && usable_amount(light.color.z) &&
        usable_amount(light.power) && all_finite(light.position) && all_finite(light.direction)))
    return false;
  if (light.type != LightType::point && !(glm::dot(light.direction, light.direction) > 1e-300)) return false;
  if (light.type == LightType::spot)
    return light.spot_size > 0.0 && light.spot_size <= kPi && light.spot_blend >= 0.0 && light.spot_blend <= 1.0;
  return true;
}

// Throws std::invalid_argument with light_problem's text.
void validate_light(const Light& light, const std::string& name);

// Cycles' spot attenuation, 3.x's or (spot_cosine false) 4.0's (see the top
// of this file).
inline double spot_attenuation(const Light& light, const Vec3& axis, double c0, const Vec3& L) noexcept {
  const double c = -glm::dot(L, axis);
  if (c <= c0) return 0.0;
  const double s = (1.0 - c0) * light.spot_blend;
  const double t = c - c0;
  const double cosine = light.spot_cosine ? c : 1.0;
  if (s > 0.0 && t < s) {
    const double x = t / s;
    return cosine * x * x * (3.0 - 2.0 * x);
  }
  return cosine;
}

// axis: the spot's unit direction; c0 = cos(size/2), its cone's edge.
inline Vec3 spot_axis(const Light& light) noexcept { return safe_normalize(light.direction, Vec3(0.0, 0.0, -1.0)); }
inline double spot_edge(const Light& light) noexcept { return std::cos(0.5 * light.spot_size); }

inline double spot_attenuation(const Light& light, const Vec3& L) noexcept {
  return spot_attenuation(light, spot_axis(light), spot_edge(light), L);
}

// A light with what sample_light() computes of it alone, once (a batch's
// loop takes these, the same values as the plain Light's).
struct PreparedLight {
  const Light* light = nullptr;
  bool usable = false;        // light_usable()
  Vec3 axis{0.0, 0.0, -1.0};  // spot: spot_axis()
  double c0 = 1.0;            // spot: spot_edge()
  Vec3 sun_L{0.0, 0.0, 1.0};  // sun: the unit direction toward it
  PreparedLight() = default;
  explicit PreparedLight(const Light& l) noexcept : light(&l), usable(light_usable(l)) {
    if (l.type == LightType::spot) {
      axis = spot_axis(l);
      c0 = spot_edge(l);
    }
    if (l.type == LightType::sun) sun_L = -safe_normalize(l.direction, Vec3(0.0, 0.0, -1.0));
  }
};

// The light at point P; N is the fallback direction for a point light at P.
// Distances below 1e-4 scene units are clamped there: 1/d^2 diverges at the
// light, and a tenth of a millimetre is below any shading detail.
inline LightSample sample_light(const PreparedLight& prepared, const Vec3& P, const Vec3& N) noexcept {
  const Light& light = *prepared.light;
  LightSample s;
  // E is capped at the largest double: a usable power or colour near 1e308
  // (up close: 1/d^2 up to 1e8) would overflow to Inf, and Inf times a zero
  // colour channel or a spot's zero attenuation is NaN. Capped, such a light
  // gives white, never Inf or NaN. (color * power of two finite values >= 0
  // is finite or Inf, never NaN, so one cap after the product suffices.)
  constexpr double kMax = std::numeric_limits<double>::max();
  if (light.type == LightType::sun) {
    s.L = prepared.sun_L;
    s.E = glm::min(light.color * light.power, Vec3(kMax));
    return s;
  }
  // Halved first: positions near the largest double would overflow their
  // difference; and scaled: the squared length of a vector 1e200 long would.
  const Vec3 half = 0.5 * light.position - 0.5 * P;
  const double scale = std::max({std::abs(half.x), std::abs(half.y), std::abs(half.z)});
  const double half_len = scale > 0.0 ? scale * glm::length(half / scale) : 0.0;
  s.dist = 2.0 * half_len;  // may be Inf: the falloff below is then 0
  s.L = scale > 0.0 ? half / half_len : N;
  const double d = std::max(s.dist, 1e-4);
  double falloff = std::min(light.power / (4.0 * kPi * d * d), kMax);
  if (light.type == LightType::spot) falloff *= spot_attenuation(light, prepared.axis, prepared.c0, s.L);  // in [0, 1]
  s.E = glm::min(light.color * falloff, Vec3(kMax));
  return s;
}

inline LightSample sample_light(const Light& light, const Vec3& P, const Vec3& N) noexcept {
  return sample_light(PreparedLight(light), P, N);
}

}  // namespace oss
