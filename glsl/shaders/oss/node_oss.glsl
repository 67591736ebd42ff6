// The OSS model as node functions, paper eqs. (5) and (6); core OssModel (the
// exact mode). f_d (eq. 5) and sigma_tr come from the CPU as oss_f_d and
// oss_sigma_tr.

// The terms of eq. (6) that do not depend on the thickness: NoL, the light
// distance dL = dist * mm_per_unit / 1000 in metres, and f_ward.
void node_oss_oss_terms(OSS_HIGHP vec3 P, vec3 N, vec3 T, vec3 V, OSS_LIGHT_PARAMS, out float NoL,
                        out float dL, out float fw) {
  vec3 L;
  OSS_HIGHP float dist;
  oss_shading_frame(P, N, V, OSS_LIGHT_ARGS, L, dist);
  NoL = dot(N, L);
  fw = 0.0;
  if (NoL > 0.0) {  // f_ward is 0 for NoL <= 0; skip the frame there
    fw = oss_ward_term(N, T, L, V, oss_alpha_x, oss_alpha_y, oss_rho_s);
  }
  dL = dist * (oss_mm_per_unit * 1e-3);  // metres
}

// Eq. (6) with the thickness transmittance exp(-sigma_tr t_mm) on the
// translucency term, t_mm = thickness * mm_per_unit (thickness in scene units).
void node_oss_oss_thickness(OSS_HIGHP vec3 P, vec3 N, vec3 T, vec3 V, float thickness,
                            OSS_LIGHT_PARAMS, vec3 light_color, float light_L, out vec3 radiance) {
  float NoL, dL, fw;
  node_oss_oss_terms(P, N, T, V, OSS_LIGHT_ARGS, NoL, dL, fw);
  // t_mm in highp: thickness * mm_per_unit passes fp16's 65504 at 66 units of 1 m.
  OSS_HIGHP float t_mm = thickness;
  t_mm *= oss_mm_per_unit;
  vec3 transmit = oss_thickness_transmittance(oss_sigma_tr, t_mm);
  radiance = oss_radiance(oss_f_d, oss_rho_d, oss_rho_ts, oss_f_s, oss_dL_min, NoL, dL, fw,
                          light_color, light_L, transmit);
}

// Eq. (6), the paper's form (thickness 0); the snippet signature of every model.
void node_oss_oss(OSS_HIGHP vec3 P, vec3 N, vec3 T, vec3 V, OSS_LIGHT_PARAMS, vec3 light_color,
                  float light_L, out vec3 radiance) {
  float NoL, dL, fw;
  node_oss_oss_terms(P, N, T, V, OSS_LIGHT_ARGS, NoL, dL, fw);
  radiance = oss_radiance(oss_f_d, oss_rho_d, oss_rho_ts, oss_f_s, oss_dL_min, NoL, dL, fw,
                          light_color, light_L);
}
