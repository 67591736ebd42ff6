// Model 3: OSS, the paper's own subsurface model (paper eqs. (5) and (6);
// MODELS.md "Model 3"). Lee, Kim, Chin 2014, "Subsurface Scattering-Based
// Object Rendering Techniques for Real-Time Smartphone Games".
#pragma once

#include <algorithm>
#include <limits>

#include "oss/common.h"
#include "oss/fresnel.h"
#include "oss/phase.h"

namespace oss {

// The layer that eq. (5) reduces to a single subsurface colour f_d.
struct OssLayer {
  Vec3 sigma_a;  // absorption, mm^-1
  Vec3 sigma_s;  // reduced scattering, mm^-1
  double g;      // HG anisotropy (0 with reduced coefficients)
  double d;      // layer depth, mm
  double eta_t;  // index at the top boundary
  double eta_b;  // index at the bottom boundary
};

// One channel of eq. (5), reading A (MODELS.md):
//   f_d = (1 - Fdr_t) [ s_s P(g) (d - s_a d^2 + s_a^2 d^3 / 3)
//                     + Fdr_b (1 - s_a d - s_s P(g) d)^2 ].
// Safeguards (our deviation from the paper, MODELS.md): the cubic is the
// integral of the linearised transmittance (1 - s_a z)^2, which turns negative
// past z = 1/s_a, so d is clamped to 1/s_a inside it (there the cubic reaches
// its maximum 1/(3 s_a)); and 1 - s_a d - s_s P d is clamped at 0 before
// squaring, so an optically thick layer does not reflect more from its bottom.
inline double f_d_channel(double sigma_a, double sigma_s, double P, double d, double Fdr_t, double Fdr_b) noexcept {
  // sigma_a * d <= 1 <=> d <= 1/sigma_a, written without dividing by sigma_a = 0.
  const double dc = sigma_a * d > 1.0 ? 1.0 / sigma_a : d;
  const double single = sigma_s * P * (dc - sigma_a * dc * dc + sigma_a * sigma_a * dc * dc * dc / 3.0);
  const double t = std::max(1.0 - sigma_a * d - sigma_s * P * d, 0.0);
  return (1.0 - Fdr_t) * (single + Fdr_b * t * t);
}

// f_d for the three channels (reading A).
inline Vec3 f_d(const OssLayer& l) noexcept {
  const double P = P_hg(l.g);
  const double Ft = Fdr(l.eta_t), Fb = Fdr(l.eta_b);
  return {f_d_channel(l.sigma_a.x, l.sigma_s.x, P, l.d, Ft, Fb), f_d_channel(l.sigma_a.y, l.sigma_s.y, P, l.d, Ft, Fb),
          f_d_channel(l.sigma_a.z, l.sigma_s.z, P, l.d, Ft, Fb)};
}

// Reading E, the exact-exponential parent of reading A (a test oracle):
//   f_d = (1 - Fdr_t) [ s_s P (1 - e^(-2 s_a d))/(2 s_a) + Fdr_b e^(-2 (s_a + s_s P) d) ].
// A and E agree to first order in d.
inline Vec3 f_d_exact(const OssLayer& l) noexcept {
  const double P = P_hg(l.g);
  const double Ft = Fdr(l.eta_t), Fb = Fdr(l.eta_b);
  auto channel = [&](double sa, double ss) {
    // (1 - e^(-2 s_a d))/(2 s_a) -> d as s_a -> 0; expm1 keeps it exact there.
    const double single = sa > 0.0 ? -std::expm1(-2.0 * sa * l.d) / (2.0 * sa) : l.d;
    return (1.0 - Ft) * (ss * P * single + Fb * std::exp(-2.0 * (sa + ss * P) * l.d));
  };
  return {channel(l.sigma_a.x, l.sigma_s.x), channel(l.sigma_a.y, l.sigma_s.y), channel(l.sigma_a.z, l.sigma_s.z)};
}

// The coefficients of eq. (6) (the paper's skin values are the table defaults).
struct OssShading {
  double rho_d;   // diffuse coefficient
  double rho_ts;  // translucency coefficient
  Vec3 f_s;       // specular colour
  double dL_min;  // smallest light distance, m
  bool L_all;     // apply L to every term, not only the specular one
};

// The translucency term of eq. (6), 20 rho_ts / dL^2.5. dL is the distance to
// the light (not the depth d of eq. (5)) in metres: scene units times
// mm_per_unit / 1000, so a scene built in centimetres looks like one built in
// metres (mm_per_unit = 1000, the default, is the paper's form). It is clamped
// at dL_min because the term diverges as dL -> 0. No cosine, on purpose: it
// lights the far side. dL^2.5 is written dL^2 sqrt(dL), cheaper than pow().
inline double oss_translucency(double rho_ts, double dL, double dL_min) noexcept {
  const double dl = std::max(dL, dL_min);
  return 20.0 * rho_ts / (dl * dl * std::sqrt(dl));
}

// Our extension of eq. (6) (README "Thickness"): light that reaches the far
// side crosses the body's local thickness t (mm), and the dipole's effective
// transport coefficient sigma_tr = sqrt(3 sigma_a sigma_t') (Jensen et al.
// 2001, eq. 4's exponent) attenuates it: exp(-sigma_tr t). Ears and fingers
// glow red, a torso does not. t = 0 (no bake) gives the paper's term.
inline Vec3 thickness_transmittance(const Vec3& sigma_tr, double t_mm) noexcept {
  // A thickness is never negative; a NaN one (a broken bake) counts as 0; an
  // infinite one is capped so that sigma_tr = 0 gives exp(0), not exp(NaN).
  const double t = t_mm > 0.0 ? std::min(t_mm, std::numeric_limits<double>::max()) : 0.0;
  return glm::exp(-sigma_tr * t);
}

inline Vec3 sigma_tr_of(const Vec3& sigma_a, const Vec3& sigma_s) noexcept {
  return glm::sqrt(3.0 * sigma_a * (sigma_a + sigma_s));
}

// Eq. (6), the final colour:
//   radiance = light_color * ( f_d (rho_d NoL + 20 rho_ts / dL^2.5 * transmit)
//                              + f_s L NoL f_ward ).
// The paper puts L on the specular term only (the default); L_all applies it
// to every term. NoL is clamped at 0 in both places. transmit is the
// thickness transmittance above (1: the paper's form).
inline Vec3 oss_radiance(const Vec3& fd, const OssShading& s, double NoL, double dL, double f_ward_value,
                         const Vec3& light_color, double L, const Vec3& transmit = Vec3(1.0)) noexcept {
  const double cos_l = std::max(NoL, 0.0);
  const double diffuse_scale = s.L_all ? L : 1.0;
  const Vec3 diffuse = fd * (s.rho_d * cos_l + oss_translucency(s.rho_ts, dL, s.dL_min) * transmit);
  return light_color * (diffuse_scale * diffuse + s.f_s * (L * cos_l * f_ward_value));
}

}  // namespace oss
