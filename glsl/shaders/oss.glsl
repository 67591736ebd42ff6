// Model 3: OSS, paper eq. (6); core/include/oss/oss.h. The subsurface colour
// f_d of eq. (5) is computed once per material on the CPU by the core.
// Expects OSS_L_ALL (0: L on the specular term only, as in the paper; 1: on
// every term) from the prelude in the exact mode, and, in mediump only,
// OSS_TRANSLUCENCY_MAX.
#ifndef OSS_OSS_GLSL
#define OSS_OSS_GLSL

// 20 rho_ts / dL^2.5, dL the light distance in metres clamped at dL_min (the
// term diverges as dL -> 0); no cosine, on purpose: it lights the far side.
float oss_translucency(float rho_ts, float dL, float dL_min) {
  float dl = max(dL, dL_min);
  float t = 20.0 * rho_ts / (dl * dl * sqrt(dl));
#ifdef OSS_TRANSLUCENCY_MAX
  t = min(t, OSS_TRANSLUCENCY_MAX);  // mediump only: below fp16's 65504
#endif
  return t;
}

// Our extension of eq. (6) (core thickness_transmittance, README "Thickness"):
// the light that crosses the body's local thickness t_mm is attenuated by
// exp(-sigma_tr t_mm), sigma_tr = sqrt(3 sigma_a sigma_t') (Jensen et al.
// 2001, eq. 4's exponent). A thickness is never negative; a negative or NaN
// one (a broken bake) counts as 0, the paper's form.
vec3 oss_thickness_transmittance(vec3 sigma_tr, float t_mm) {
  float t = t_mm > 0.0 ? t_mm : 0.0;
  return exp(-sigma_tr * t);
}

#ifdef OSS_L_ALL  // the exact mode only (L_all is an exact-mode switch)
// Eq. (6): light_color * (f_d (rho_d NoL + 20 rho_ts / dL^2.5) + f_s L NoL f_ward),
// the paper's form.
vec3 oss_radiance(vec3 f_d, float rho_d, float rho_ts, vec3 f_s, float dL_min, float NoL, float dL,
                  float f_ward, vec3 light_color, float light_L) {
  float cos_l = max(NoL, 0.0);
  vec3 diffuse = f_d * (rho_d * cos_l + oss_translucency(rho_ts, dL, dL_min));
#if OSS_L_ALL == 1
  diffuse *= light_L;
#endif
  return light_color * (diffuse + f_s * (light_L * cos_l * f_ward));
}

// Eq. (6) with the thickness transmittance (core oss_radiance):
//   light_color * (f_d (rho_d NoL + 20 rho_ts / dL^2.5 * transmit) + f_s L NoL f_ward).
vec3 oss_radiance(vec3 f_d, float rho_d, float rho_ts, vec3 f_s, float dL_min, float NoL, float dL,
                  float f_ward, vec3 light_color, float light_L, vec3 transmit) {
  float cos_l = max(NoL, 0.0);
  vec3 diffuse = f_d * (rho_d * cos_l + oss_translucency(rho_ts, dL, dL_min) * transmit);
#if OSS_L_ALL == 1
  diffuse *= light_L;
#endif
  return light_color * (diffuse + f_s * (light_L * cos_l * f_ward));
}
#endif

#endif  // OSS_OSS_GLSL
