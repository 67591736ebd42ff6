// Fresnel terms of a smooth dielectric boundary.
#pragma once

#include <algorithm>
#include <cmath>

namespace oss {

// How the dipole's Fresnel transmittance Ft is computed.
enum class FresnelMode { exact, schlick };

// Unpolarised Fresnel reflectance of a smooth dielectric boundary, light
// arriving from the outside (index 1) onto a medium of relative index eta
// (Born & Wolf, "Principles of Optics", sec. 1.5.2; pbrt-v4 FrDielectric).
// cos_i is the cosine of the incident angle; values outside [0, 1] are clamped
// (a direction below the surface is treated as grazing).
inline double fresnel_dielectric(double cos_i, double eta) noexcept {
  cos_i = std::clamp(cos_i, 0.0, 1.0);
  // Snell's law: sin^2(theta_t) = sin^2(theta_i) / eta^2.
  const double sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
  if (sin2_t >= 1.0) return 1.0;  // total internal reflection (eta < 1 only)
  const double cos_t = std::sqrt(1.0 - sin2_t);
  const double r_s = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  const double r_p = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  return 0.5 * (r_s * r_s + r_p * r_p);
}

// Schlick's approximation of fresnel_dielectric (Schlick 1994, eq. 24), the
// optional fast path for the dipole's Ft; valid for eta >= 1.
inline double fresnel_schlick(double cos_i, double eta) noexcept {
  cos_i = std::clamp(cos_i, 0.0, 1.0);
  const double f0 = ((eta - 1.0) / (eta + 1.0)) * ((eta - 1.0) / (eta + 1.0));
  const double m = 1.0 - cos_i;
  return f0 + (1.0 - f0) * (m * m) * (m * m) * m;
}

// Fresnel transmittance Ft = 1 - Fr (Jensen et al. 2001, eq. 5).
inline double fresnel_transmittance(double cos_i, double eta, FresnelMode mode = FresnelMode::exact) noexcept {
  return 1.0 - (mode == FresnelMode::exact ? fresnel_dielectric(cos_i, eta) : fresnel_schlick(cos_i, eta));
}

// Diffuse Fresnel reflectance Fdr: the polynomial fits quoted by Jensen et al.
// 2001 (after Egan & Hilgeman 1973), paper eq. (4). For eta >= 1:
//   Fdr = -1.440/eta^2 + 0.710/eta + 0.668 + 0.0636 eta,
// and for eta < 1 the other branch (MODELS.md, "Model 3"):
//   Fdr = -0.4399 + 0.7099/eta - 0.3319/eta^2 + 0.0636/eta^3.
// Both stay inside (0, 1) on the parameter table's eta range [0.4, 3.5].
inline double Fdr(double eta) noexcept {
  if (eta >= 1.0) return -1.440 / (eta * eta) + 0.710 / eta + 0.668 + 0.0636 * eta;
  const double inv = 1.0 / eta;
  return -0.4399 + 0.7099 * inv - 0.3319 * inv * inv + 0.0636 * inv * inv * inv;
}

}  // namespace oss
