// Conventions shared by every model of the core (see shared design MODELS.md,
// "Conventions"):
//
// - Directions are world space, unit length, pointing away from the shaded
//   point: N normal, L toward the light, V toward the viewer, T/B tangent and
//   bitangent. H = normalize(L + V). Dot products are named NoL, NoV, NoH, ...
// - Optical coefficients are per RGB channel in mm^-1; sigma_s is always the
//   *reduced* scattering coefficient sigma_s'. Depths and dipole radii are mm.
// - Scene distances (light distance, positions) are in scene units; the
//   conversion to mm is an explicit parameter (k), never a hidden constant.
// - Every model returns outgoing radiance for one light of colour light_color
//   and intensity L: the cosine factor is included wherever the paper's
//   equation has one.
// - Parameters are validated once, at construction (std::invalid_argument
//   naming the parameter and its range). Evaluation never throws and never
//   returns NaN or Inf; every clamp says why it is there.
#pragma once

#include <cmath>
#include <glm/exponential.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace oss {

using Vec3 = glm::dvec3;

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kInvPi = 1.0 / kPi;

// Normalises v; a zero (or denormal) vector, which has no direction, yields
// `fallback` instead of 0/0 = NaN.
inline Vec3 safe_normalize(const Vec3& v, const Vec3& fallback) noexcept {
  const double len2 = glm::dot(v, v);
  // 1e-300: below this, 1/sqrt(len2) overflows to Inf.
  return len2 > 1e-300 ? v / std::sqrt(len2) : fallback;
}

}  // namespace oss
