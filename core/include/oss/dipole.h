// Model 2: the Jensen et al. 2001 dipole (paper eqs. (2)-(4); MODELS.md
// "Model 2"). Jensen, Marschner, Levoy, Hanrahan, "A Practical Model for
// Subsurface Light Transport", SIGGRAPH 2001.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "oss/common.h"
#include "oss/fresnel.h"

namespace oss {

// Optical parameters of a homogeneous medium, per RGB channel.
struct DipoleParams {
  Vec3 sigma_a;  // absorption, mm^-1
  Vec3 sigma_s;  // reduced scattering sigma_s', mm^-1
  double eta;    // relative index of refraction
};

// The smallest reduced extinction sigma_t' = sigma_a + sigma_s' of a channel
// (mm^-1), checked by the models: a mean free path of at most 1 m. Below it
// the dipole is no subsurface model at the scale of any object, and its
// source depths z_r = 1/sigma_t' and z_v (up to 13 z_r at eta = 3.5) leave
// float's range in z^2 once sigma_t' < 1e-19; at 1e-3, z_v^2 < 2e8.
inline constexpr double kMinExtinction = 1e-3;

// The per-material constants of the dipole, computed once (on the CPU).
// Every channel needs sigma_a + sigma_s >= kMinExtinction (checked by the
// models).
struct DipoleConstants {
  Vec3 sigma_t;   // reduced extinction  s_t' = s_a + s_s'
  Vec3 alpha;     // reduced albedo      alpha' = s_s'/s_t'
  Vec3 sigma_tr;  // effective transport s_tr = sqrt(3 s_a s_t')
  Vec3 z_r;       // real source depth   z_r = 1/s_t'
  Vec3 z_v;       // virtual source      z_v = z_r + 4 A D, D = 1/(3 s_t')
  double Fdr;     // diffuse Fresnel reflectance, eq. (4)
  double A;       // boundary term A = (1 + Fdr)/(1 - Fdr)
  double eta;

  static DipoleConstants from(const DipoleParams& p) noexcept {
    DipoleConstants c;
    c.eta = p.eta;
    c.Fdr = oss::Fdr(p.eta);
    c.A = (1.0 + c.Fdr) / (1.0 - c.Fdr);
    c.sigma_t = p.sigma_a + p.sigma_s;
    c.alpha = p.sigma_s / c.sigma_t;
    c.sigma_tr = glm::sqrt(3.0 * p.sigma_a * c.sigma_t);
    c.z_r = 1.0 / c.sigma_t;
    const Vec3 D = 1.0 / (3.0 * c.sigma_t);
    c.z_v = c.z_r + 4.0 * c.A * D;
    return c;
  }
};

// The diffuse mean free path l_d = 1/sigma_tr of Jensen et al. 2001 (Sec. 2.4:
// "the average distance at which light scatters"), in mm, per channel: the
// distance an artist sets, as Principled BSDF's Subsurface Radius. Infinite
// where sigma_a = 0 (no absorption: light travels without bound).
inline Vec3 mean_free_path(const DipoleConstants& c) noexcept {
  Vec3 out;
  for (int i = 0; i < 3; ++i)
    out[i] = c.sigma_tr[i] > 0.0 ? 1.0 / c.sigma_tr[i] : std::numeric_limits<double>::infinity();
  return out;
}

// The inverse of (sigma_tr, alpha') above: the coefficients of a mean free
// path l_d > 0 (mm) and a reduced albedo 0 <= alpha' < 1, per channel, from
// sigma_tr = sqrt(3 sigma_a sigma_t') with sigma_a = (1 - alpha') sigma_t':
//   sigma_t' = 1 / (l_d sqrt(3 (1 - alpha'))), sigma_a = (1 - alpha') sigma_t',
//   sigma_s' = alpha' sigma_t'.
// Callers check the ranges (the module's mean_free_path_coefficients).
inline DipoleParams coefficients_from_mean_free_path(const Vec3& l_d, const Vec3& alpha, double eta) noexcept {
  DipoleParams p{Vec3(0.0), Vec3(0.0), eta};
  for (int i = 0; i < 3; ++i) {
    const double sigma_t = 1.0 / (l_d[i] * std::sqrt(3.0 * (1.0 - alpha[i])));
    p.sigma_a[i] = (1.0 - alpha[i]) * sigma_t;
    p.sigma_s[i] = alpha[i] * sigma_t;
  }
  return p;
}

// One channel of R_d(r), paper eq. (3) / Jensen 2001 eq. 4, in mm^-2:
//   R_d(r) = alpha'/(4 pi) [ z_r (s_tr d_r + 1) e^(-s_tr d_r) / d_r^3
//                          + z_v (s_tr d_v + 1) e^(-s_tr d_v) / d_v^3 ].
// The paper's printed stray 1/s_t on the virtual term is dimensionally wrong;
// we use the symmetric z_r / z_v form (MODELS.md). d_r >= z_r > 0, so r = 0 is
// finite.
inline double R_d_channel(double alpha, double sigma_tr, double z_r, double z_v, double r) noexcept {
  // Past 1e100 mm R_d is 0 to double precision (it falls as 1/r^3 at least);
  // the cap keeps r^2 finite for a light at infinity or an infinite thickness.
  // A NaN r (no distance at all) is taken as infinitely far: R_d = 0.
  r = std::abs(r) < 1e100 ? std::abs(r) : 1e100;
  const double r2 = r * r;
  // 1/d and d = (r^2 + z^2) / d: one square root and one division per source.
  const double dr2 = r2 + z_r * z_r, dv2 = r2 + z_v * z_v;
  const double inv_dr = 1.0 / std::sqrt(dr2), inv_dv = 1.0 / std::sqrt(dv2);
  const double d_r = dr2 * inv_dr, d_v = dv2 * inv_dv;
  const double real = z_r * (sigma_tr * d_r + 1.0) * std::exp(-sigma_tr * d_r) * (inv_dr * inv_dr * inv_dr);
  const double virt = z_v * (sigma_tr * d_v + 1.0) * std::exp(-sigma_tr * d_v) * (inv_dv * inv_dv * inv_dv);
  return alpha / (4.0 * kPi) * (real + virt);
}

// R_d(r) for the three channels, r in mm.
inline Vec3 R_d(const DipoleConstants& c, double r) noexcept {
  return {R_d_channel(c.alpha.x, c.sigma_tr.x, c.z_r.x, c.z_v.x, r),
          R_d_channel(c.alpha.y, c.sigma_tr.y, c.z_r.y, c.z_v.y, r),
          R_d_channel(c.alpha.z, c.sigma_tr.z, c.z_r.z, c.z_v.z, r)};
}

// The dipole's falloff with distance, R_d(r) / R_d(0). alpha' scales both
// and cancels, so it is taken as 1 here: the falloff is defined for
// alpha' = 0 as well (sigma_s' = 0), where R_d itself is 0. In (0, 1].
inline Vec3 R_d_falloff(const DipoleConstants& c, double r) noexcept {
  Vec3 out;
  for (int i = 0; i < 3; ++i)
    out[i] = R_d_channel(1.0, c.sigma_tr[i], c.z_r[i], c.z_v[i], r) /
             R_d_channel(1.0, c.sigma_tr[i], c.z_r[i], c.z_v[i], 0.0);
  return out;
}

// Total diffuse reflectance (Jensen 2001, eq. 6), the integral of
// 2 pi r R_d(r) over r in [0, inf):
//   R_d = alpha'/2 (1 + e^(-(4/3) A sqrt(3(1 - alpha')))) e^(-sqrt(3(1 - alpha'))).
inline Vec3 R_d_total(const DipoleConstants& c) noexcept {
  const Vec3 s = glm::sqrt(3.0 * (1.0 - c.alpha));
  return 0.5 * c.alpha * (1.0 + glm::exp(-(4.0 / 3.0) * c.A * s)) * glm::exp(-s);
}

// The diffusion term of the BSSRDF, paper eq. (2) / Jensen 2001 eq. 5:
//   S_d = (1/pi) Ft(eta, cos_i) R_d(r) Ft(eta, cos_o),   in mm^-2 sr^-1.
inline Vec3 S_d(const DipoleConstants& c, double r, double cos_i, double cos_o,
                FresnelMode mode = FresnelMode::exact) noexcept {
  const double ft = fresnel_transmittance(cos_i, c.eta, mode) * fresnel_transmittance(cos_o, c.eta, mode);
  return kInvPi * ft * R_d(c, r);
}

}  // namespace oss
