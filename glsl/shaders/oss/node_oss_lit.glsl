// OSS in the scene-lit mode, inside the light loop; core OssModel::radiance_lit.
// f_d is a diffuse reflectance, so eq. (6)'s diffuse term becomes Lambert's;
// the translucency term keeps its ratio to it and lights the far side through
// the body (t_mm = thickness * mm_per_unit); Ward stays a BRDF:
//   f = f_d rho_d / pi NoL+ + f_d 20 rho_ts / pi exp(-sigma_tr t_mm) (-NoL)+
//       + f_s f_ward NoL+,
// radiance = sum_j vis_j E_j f(L_j). The 1/dL^2.5 of eq. (6) becomes the
// light's own 1/d^2 inside E; dL_min and L_all have no role here.

// Once per shading point: the normal, view vector, Ward frame, and the
// per-light factors front = f_d rho_d / pi and back = the translucency.
void node_oss_oss_lit_point(OSS_HIGHP vec3 P, vec3 N, vec3 T, vec3 V, float thickness,
                            out OssLitPoint point) {
  point.N = oss_safe_normalize(N, vec3(0.0, 0.0, 1.0));
  point.V = oss_safe_normalize(V, point.N);
  oss_ward_frame(point.N, T, point.T, point.B);  // once per point, for every light
  // Capped products (OSS_MUL, OSS_ACCUMULATE): plain in highp, within fp16's
  // range in mediump (f_d up to 65504 times rho_d up to 10 would not be).
  point.front = OSS_MUL(oss_f_d, oss_rho_d * OSS_INV_PI);
  OSS_HIGHP float t_mm = thickness;  // highp: thickness * mm_per_unit may pass 65504
  t_mm *= oss_mm_per_unit;
  point.back = OSS_MUL(OSS_MUL(oss_f_d, 20.0 * oss_rho_ts * OSS_INV_PI),
                       oss_thickness_transmittance(oss_sigma_tr, t_mm));
}

// One light, already evaluated by the engine: L the unit vector toward it, E
// its irradiance on a surface facing it (shadow, falloff and cone included),
// added to radiance. Branch-free (ward.glsl, oss_ward_visible): both sides are
// computed and one is kept; the Ward term is 0 on the far side.
void node_oss_oss_light(OssLitPoint point, vec3 L, vec3 E, inout vec3 radiance) {
  float NoL = dot(point.N, L);
  float fw = oss_ward_term_in_frame(point.N, point.T, point.B, L, point.V, oss_alpha_x, oss_alpha_y, oss_rho_s);
  vec3 lit = NoL * (point.front + OSS_MUL(oss_f_s, fw));
  vec3 far = -NoL * point.back;  // the far side, no Ward lobe
  OSS_ACCUMULATE(radiance, OSS_MUL(E, NoL > 0.0 ? lit : far));
}

// The ambient entry (core OssModel::radiance_ambient): the per-light form's
// diffuse terms under hemisphere irradiance, front * E_front + back * E_back,
// added to radiance. E_front is the irradiance from the hemisphere around N,
// E_back from the one around -N (pi L each for a uniform ambient radiance L;
// three.js's `irradiance` of its ambient, hemisphere and probe lights is
// E_front). The Ward lobe has no ambient term. A negative irradiance (an SH
// probe's ringing) counts as 0 per channel, as in the core.
void node_oss_oss_ambient(OssLitPoint point, vec3 E_front, vec3 E_back, inout vec3 radiance) {
  // Each product capped in mediump: the sum stays below 2 x OSS_MEDIUMP_MAX.
  OSS_ACCUMULATE(radiance,
                 OSS_MUL(max(E_front, vec3(0.0)), point.front) + OSS_MUL(max(E_back, vec3(0.0)), point.back));
}
