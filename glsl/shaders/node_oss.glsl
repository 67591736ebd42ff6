// The OSS model as a node function, paper eqs. (5) and (6); core OssModel.
// f_d (eq. 5) comes from the CPU as oss_f_d.
void node_oss_oss(OSS_HIGHP vec3 P, vec3 N, vec3 T, vec3 V, OSS_LIGHT_PARAMS, vec3 light_color,
                  float light_L, out vec3 radiance) {
  vec3 L;
  OSS_HIGHP float dist;
  oss_shading_frame(P, N, V, OSS_LIGHT_ARGS, L, dist);
  float NoL = dot(N, L);
  float fw = 0.0;
  if (NoL > 0.0) {  // f_ward is 0 for NoL <= 0; skip the frame there
    fw = oss_ward_term(N, T, L, V, oss_alpha_x, oss_alpha_y, oss_rho_s);
  }
  radiance = oss_radiance(oss_f_d, oss_rho_d, oss_rho_ts, oss_f_s, oss_dL_min, NoL, dist, fw,
                          light_color, light_L);
}
