// The scaled dipole BSSRDF in the scene-lit mode, inside the light loop; core
// BssrdfModel::radiance_lit. r becomes the path through the body: the lit side
// sees the total diffuse reflectance R_d, the far side the same attenuated by
// the dipole profile across the thickness t_mm = thickness * mm_per_unit:
//   f = (1 - Fdr) Ft(NoV) R_d / pi * ( NoL+ + R_d(t_mm)/R_d(0) (-NoL)+ ),
// Ft(|NoL|) replaced by its cosine-weighted mean 1 - Fdr(eta). oss_Fdr_eta,
// oss_R_d_total and oss_R_d_0 come from the CPU.

// Once per shading point: the normal and the two per-light factors, front and
// back (no Ward term: T, B and V unused by the light).
void node_oss_bssrdf_lit_point(OSS_HIGHP vec3 P, vec3 N, vec3 T, vec3 V, float thickness,
                               out OssLitPoint point) {
  point.N = oss_safe_normalize(N, vec3(0.0, 0.0, 1.0));
  point.V = oss_safe_normalize(V, point.N);
  point.T = vec3(0.0);
  point.B = vec3(0.0);
  point.front = ((1.0 - oss_Fdr_eta) * oss_fresnel_transmittance(dot(point.N, point.V), oss_eta) * OSS_INV_PI) *
                oss_R_d_total;
  // A negative or NaN thickness (a broken bake) counts as 0, as in the core.
  // In highp, and capped at OSS_R_D_MAX_R (as oss_R_d caps r) before it becomes
  // oss_R_d's mediump argument: thickness * mm_per_unit may pass 65504.
  OSS_HIGHP float t_mm = thickness > 0.0 ? thickness : 0.0;
  t_mm = min(t_mm * oss_mm_per_unit, OSS_R_D_MAX_R);
  // The falloff R_d(t_mm)/R_d(0), alpha' cancelled (core R_d_falloff): oss_R_d_0
  // is the profile at 0 for alpha' = 1, > 0 since sigma_t' >= 1e-3 (the core).
  point.back = point.front * oss_R_d(vec3(1.0), oss_sigma_tr, oss_z_r, oss_z_v, t_mm) / oss_R_d_0;
}

// One light, already evaluated by the engine: L the unit vector toward it, E
// its irradiance on a surface facing it (shadow, falloff and cone included),
// added to radiance.
void node_oss_bssrdf_light(OssLitPoint point, vec3 L, vec3 E, inout vec3 radiance) {
  float NoL = dot(point.N, L);
  OSS_ACCUMULATE(radiance, E * (NoL > 0.0 ? NoL * point.front : -NoL * point.back));  // front, back <= 1
}

// The ambient entry (core BssrdfModel::radiance_ambient): the per-light form's
// diffuse terms under hemisphere irradiance, front * E_front + back * E_back,
// added to radiance. E_front is the irradiance from the hemisphere around N,
// E_back from the one around -N (pi L each for a uniform ambient radiance L;
// three.js's `irradiance` of its ambient, hemisphere and probe lights is
// E_front). A negative irradiance (an SH probe's ringing) counts as 0 per
// channel, as in the core.
void node_oss_bssrdf_ambient(OssLitPoint point, vec3 E_front, vec3 E_back, inout vec3 radiance) {
  // Each product capped in mediump: the sum stays below 2 x OSS_MEDIUMP_MAX.
  OSS_ACCUMULATE(radiance,
                 OSS_MUL(max(E_front, vec3(0.0)), point.front) + OSS_MUL(max(E_back, vec3(0.0)), point.back));
}
