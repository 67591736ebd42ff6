// The scaled dipole BSSRDF as a node function (paper Sec. 3.2); core
// BssrdfModel: r = k |x - x_light| (k in mm per scene unit) and
//   radiance = light_color * L * S_d(r), Ft at the light side taking |NoL|
// (the light stands in for the entry point, on either side of a thin part).
void node_oss_bssrdf(OSS_HIGHP vec3 P, vec3 N, vec3 T, vec3 V, OSS_LIGHT_PARAMS, vec3 light_color,
                     float light_L, out vec3 radiance) {
  vec3 L;
  OSS_HIGHP float dist;
  oss_shading_frame(P, N, V, OSS_LIGHT_ARGS, L, dist);
#ifdef OSS_MEDIUMP
  // The scaled distance in mm, capped (as oss_R_d caps it) before it is
  // stored: dist is highp, so the product and the min are, and a mediump r
  // never holds k dist = 1e5.
  float r = min(oss_k * dist, OSS_R_D_MAX_R);
#else
  float r = oss_k * dist;  // the scaled distance, mm
#endif
  vec3 S_d = oss_S_d(oss_alpha, oss_sigma_tr, oss_z_r, oss_z_v, oss_eta, r, abs(dot(N, L)), dot(N, V));
  radiance = OSS_MUL(OSS_MUL(S_d, light_L), light_color);
}
