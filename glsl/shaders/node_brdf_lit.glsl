// The paper's "BRDF" comparison model in the scene-lit mode, inside the light
// loop; core BrdfModel::radiance_lit:
//   radiance = sum_j vis_j E_j f(L_j),  f = NoL+ (albedo/pi + f_ward).
// thickness is not read (the signature of every model's lit node).
void node_oss_brdf_lit(OSS_HIGHP vec3 P, vec3 N, vec3 T, vec3 V, float thickness,
                       out vec3 radiance) {
  N = oss_safe_normalize(N, vec3(0.0, 0.0, 1.0));
  V = oss_safe_normalize(V, N);
  vec3 Tw, Bw;
  oss_ward_frame(N, T, Tw, Bw);  // once per point, for every light
  vec3 diffuse = oss_albedo * OSS_INV_PI;
  radiance = vec3(0.0);
  for (int j = 0; j < OSS_MAX_LIGHTS; ++j) {  // GLSL ES 1.00: a constant loop bound
    if (j >= oss_light_count) break;
    vec3 L;
    vec3 E = OSS_SCENE_LIGHT(j, P, N, L);
    float NoL = dot(N, L);
    if (NoL > 0.0) {  // both terms carry the cosine NoL
      float fw = oss_ward_term_in_frame(N, Tw, Bw, L, V, oss_alpha_x, oss_alpha_y, oss_rho_s);
      OSS_ACCUMULATE(radiance, OSS_MUL(E, NoL * (diffuse + fw)));  // capped in mediump
    }
  }
}
