// Model 2: the scaled Jensen et al. 2001 dipole, paper eqs. (2)-(4);
// core/include/oss/dipole.h. The per-material constants (alpha', sigma_tr,
// z_r, z_v) are computed once on the CPU by the core.
// Expects OSS_FRESNEL (compared with OSS_FRESNEL_EXACT and OSS_FRESNEL_SCHLICK,
// the indices of the core's table) and OSS_R_D_MAX_R from the prelude, and, in
// mediump only (OSS_MEDIUMP), OSS_INV_D_MAX and OSS_EXP_ARG_MAX.
#ifndef OSS_DIPOLE_GLSL
#define OSS_DIPOLE_GLSL

// R_d(r) for the three channels, paper eq. (3) with the symmetric z_r / z_v
// form (the printed stray 1/sigma_t is dimensionally wrong, MODELS.md), mm^-2.
#ifdef OSS_MEDIUMP
// One source's term z (sigma_tr d + 1) e^(-sigma_tr d) / d^3 in fp16's range:
// d = sqrt(r^2 + z^2) from the larger of r and z (range reduction: z_v^2 of a
// 250 mm source would be 6e4), 1/d capped at OSS_INV_D_MAX, sigma_tr d at
// OSS_EXP_ARG_MAX (past it the term is below fp16's smallest value), and
// z / d^3 as (z / d) (1 / d)^2 <= 1/z^2 (z / d <= 1), never 1/d^3 alone.
vec3 oss_dipole_source(vec3 sigma_tr, vec3 z, float r) {
  vec3 m = max(vec3(r), z);  // > 0: z >= 1/sigma_t' > 0
  vec3 rm = r / m, zm = z / m;
  vec3 inv_d = min(inversesqrt(rm * rm + zm * zm) / m, vec3(OSS_INV_D_MAX));
  // x = sigma_tr d <= 17 without the product itself (2e4 mm^-1 x 200 mm = 4e6):
  vec3 x = min(sigma_tr, OSS_EXP_ARG_MAX * inv_d) * (1.0 / inv_d);
  return ((x + 1.0) * exp(-x)) * (z * inv_d) * (inv_d * inv_d);
}
#endif

vec3 oss_R_d(vec3 alpha, vec3 sigma_tr, vec3 z_r, vec3 z_v, float r) {
  // Capped (as the core caps r at 1e100): a light too far for float gives
  // r = inf, and inf^2 / inf would be NaN. R_d is ~0 long before the cap.
  r = min(r, OSS_R_D_MAX_R);
#ifdef OSS_MEDIUMP
  return alpha * (0.25 * OSS_INV_PI) * (oss_dipole_source(sigma_tr, z_r, r) + oss_dipole_source(sigma_tr, z_v, r));
#else
  float r2 = r * r;
  vec3 dr2 = r2 + z_r * z_r;
  vec3 dv2 = r2 + z_v * z_v;
  // 1/d and d = (r^2 + z^2)/d: one square root per source.
  vec3 inv_dr = inversesqrt(dr2);
  vec3 inv_dv = inversesqrt(dv2);
  vec3 d_r = dr2 * inv_dr;
  vec3 d_v = dv2 * inv_dv;
  vec3 real = z_r * (sigma_tr * d_r + 1.0) * exp(-sigma_tr * d_r) * (inv_dr * inv_dr * inv_dr);
  vec3 virt = z_v * (sigma_tr * d_v + 1.0) * exp(-sigma_tr * d_v) * (inv_dv * inv_dv * inv_dv);
  return alpha * (0.25 * OSS_INV_PI) * (real + virt);
#endif
}

// Fresnel transmittance Ft = 1 - Fr (Jensen 2001, eq. 5).
float oss_fresnel_transmittance(float cos_i, float eta) {
#if OSS_FRESNEL == OSS_FRESNEL_SCHLICK
  return 1.0 - oss_fresnel_schlick(cos_i, eta);
#else
  return 1.0 - oss_fresnel_dielectric(cos_i, eta);
#endif
}

// S_d = (1/pi) Ft(eta, cos_i) R_d(r) Ft(eta, cos_o), paper eq. (2).
vec3 oss_S_d(vec3 alpha, vec3 sigma_tr, vec3 z_r, vec3 z_v, float eta, float r, float cos_i,
             float cos_o) {
  float ft = oss_fresnel_transmittance(cos_i, eta) * oss_fresnel_transmittance(cos_o, eta);
  return (OSS_INV_PI * ft) * oss_R_d(alpha, sigma_tr, z_r, z_v, r);
}

#endif  // OSS_DIPOLE_GLSL
