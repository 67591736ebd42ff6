// Model 2: the scaled Jensen et al. 2001 dipole, paper eqs. (2)-(4);
// core/include/oss/dipole.h. The per-material constants (alpha', sigma_tr,
// z_r, z_v) are computed once on the CPU by the core.
// Expects OSS_FRESNEL (compared with OSS_FRESNEL_EXACT and OSS_FRESNEL_SCHLICK,
// the indices of the core's table) and OSS_R_D_MAX_R from the prelude, and, in
// mediump only, OSS_INV_D_MAX.
#ifndef OSS_DIPOLE_GLSL
#define OSS_DIPOLE_GLSL

// R_d(r) for the three channels, paper eq. (3) with the symmetric z_r / z_v
// form (the printed stray 1/sigma_t is dimensionally wrong, MODELS.md), mm^-2.
vec3 oss_R_d(vec3 alpha, vec3 sigma_tr, vec3 z_r, vec3 z_v, float r) {
  // Capped (as the core caps r at 1e100): a light too far for float gives
  // r = inf, and inf^2 / inf would be NaN. R_d is ~0 long before the cap.
  r = min(r, OSS_R_D_MAX_R);
  float r2 = r * r;
  vec3 dr2 = r2 + z_r * z_r;
  vec3 dv2 = r2 + z_v * z_v;
  // 1/d and d = (r^2 + z^2)/d: one square root per source.
  vec3 inv_dr = inversesqrt(dr2);
  vec3 inv_dv = inversesqrt(dv2);
#ifdef OSS_INV_D_MAX
  // mediump only: caps 1/d so that 1/d^3 stays below fp16's 65504.
  inv_dr = min(inv_dr, vec3(OSS_INV_D_MAX));
  inv_dv = min(inv_dv, vec3(OSS_INV_D_MAX));
#endif
  vec3 d_r = dr2 * inv_dr;
  vec3 d_v = dv2 * inv_dv;
  vec3 real = z_r * (sigma_tr * d_r + 1.0) * exp(-sigma_tr * d_r) * (inv_dr * inv_dr * inv_dr);
  vec3 virt = z_v * (sigma_tr * d_v + 1.0) * exp(-sigma_tr * d_v) * (inv_dv * inv_dv * inv_dv);
  return alpha * (0.25 * OSS_INV_PI) * (real + virt);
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
