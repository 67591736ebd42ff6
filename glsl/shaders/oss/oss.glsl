// Model 3: OSS, paper eq. (6); core/include/oss/oss.h. The subsurface colour
// f_d of eq. (5) is computed once per material on the CPU by the core.
// Expects OSS_L_ALL (0: L on the specular term only, as in the paper; 1: on
// every term) from the prelude in the exact mode, and, in mediump only
// (OSS_MEDIUMP), OSS_TRANSLUCENCY_MAX, OSS_DL_LOW, OSS_DL_HIGH, OSS_EXP_ARG_MAX.
#ifndef OSS_OSS_GLSL
#define OSS_OSS_GLSL

// 20 rho_ts / dL^2.5, dL the light distance in metres clamped at dL_min (the
// term diverges as dL -> 0); no cosine, on purpose: it lights the far side.
float oss_translucency(float rho_ts, float dL, float dL_min) {
#ifdef OSS_MEDIUMP
  // mediump: dl within [OSS_DL_LOW, OSS_DL_HIGH], where dl^2.5 is a normal
  // fp16 (outside, the term is past 2000 or below 1.2e-4: white or black),
  // and the quotient capped at OSS_TRANSLUCENCY_MAX by its divisor, so that
  // no quotient past it is formed (c / max(s, c / MAX) <= MAX).
  float dl = clamp(dL, max(dL_min, OSS_DL_LOW), OSS_DL_HIGH);
  float c = 20.0 * rho_ts;
  return c / max(dl * dl * sqrt(dl), c * (1.0 / OSS_TRANSLUCENCY_MAX));
#else
  float dl = max(dL, dL_min);
  return 20.0 * rho_ts / (dl * dl * sqrt(dl));
#endif
}

// Our extension of eq. (6) (core thickness_transmittance, README "Thickness"):
// the light that crosses the body's local thickness t_mm is attenuated by
// exp(-sigma_tr t_mm), sigma_tr = sqrt(3 sigma_a sigma_t') (Jensen et al.
// 2001, eq. 4's exponent). A thickness is never negative; a negative or NaN
// one (a broken bake) counts as 0, the paper's form.
vec3 oss_thickness_transmittance(vec3 sigma_tr, OSS_HIGHP float t_mm) {
  OSS_HIGHP float t = t_mm > 0.0 ? t_mm : 0.0;
#ifdef OSS_MEDIUMP
  // t is highp, so sigma_tr t is; capped before it is stored in fp16
  // (exp(-17) is below fp16's smallest value).
  return exp(-min(sigma_tr * t, vec3(OSS_EXP_ARG_MAX)));
#else
  return exp(-sigma_tr * t);
#endif
}

#ifdef OSS_L_ALL  // the exact mode only (L_all is an exact-mode switch)
// Eq. (6): light_color * (f_d (rho_d NoL + 20 rho_ts / dL^2.5) + f_s L NoL f_ward),
// the paper's form.
vec3 oss_radiance(vec3 f_d, float rho_d, float rho_ts, vec3 f_s, float dL_min, float NoL, float dL,
                  float f_ward, vec3 light_color, float light_L) {
  float cos_l = max(NoL, 0.0);
  // Capped products (OSS_MUL): plain in highp; in mediump each within fp16's
  // range (rho_d cos_l + the translucency is at most 16394, f_ward 16384).
  vec3 diffuse = OSS_MUL(f_d, rho_d * cos_l + oss_translucency(rho_ts, dL, dL_min));
#if OSS_L_ALL == 1
  diffuse = OSS_MUL(diffuse, light_L);
#endif
  return OSS_MUL(diffuse + OSS_MUL(f_s, OSS_MUL(cos_l * f_ward, light_L)), light_color);
}

// Eq. (6) with the thickness transmittance (core oss_radiance):
//   light_color * (f_d (rho_d NoL + 20 rho_ts / dL^2.5 * transmit) + f_s L NoL f_ward).
vec3 oss_radiance(vec3 f_d, float rho_d, float rho_ts, vec3 f_s, float dL_min, float NoL, float dL,
                  float f_ward, vec3 light_color, float light_L, vec3 transmit) {
  float cos_l = max(NoL, 0.0);
  // Capped products (OSS_MUL): plain in highp; in mediump each within fp16's
  // range (rho_d cos_l + the translucency is at most 16394, f_ward 16384).
  vec3 diffuse = OSS_MUL(f_d, rho_d * cos_l + oss_translucency(rho_ts, dL, dL_min) * transmit);
#if OSS_L_ALL == 1
  diffuse = OSS_MUL(diffuse, light_L);
#endif
  return OSS_MUL(diffuse + OSS_MUL(f_s, OSS_MUL(cos_l * f_ward, light_L)), light_color);
}
#endif

#endif  // OSS_OSS_GLSL
