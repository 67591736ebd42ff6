// The paper's "BRDF" comparison model as a node function: Ward specular plus
// a Lambert term of albedo R_d(alpha') * texture_color (computed on the CPU,
// oss_albedo); core BrdfModel:
//   radiance = light_color * L * (albedo/pi * NoL + f_ward * NoL).
void node_oss_brdf(OSS_HIGHP vec3 P, vec3 N, vec3 T, vec3 V, OSS_LIGHT_PARAMS, vec3 light_color,
                   float light_L, out vec3 radiance) {
  vec3 L;
  OSS_HIGHP float dist;
  oss_shading_frame(P, N, V, OSS_LIGHT_ARGS, L, dist);
  float NoL = dot(N, L);
  radiance = vec3(0.0);
  if (NoL > 0.0) {  // both terms carry the cosine NoL
    float fw = oss_ward_term(N, T, L, V, oss_alpha_x, oss_alpha_y, oss_rho_s);
    // Capped products (OSS_MUL): plain in highp, within fp16's range in mediump.
    radiance = OSS_MUL(OSS_MUL(oss_albedo * OSS_INV_PI + fw, light_L * NoL), light_color);
  }
}
