// The paper's "BRDF" comparison model in the scene-lit mode, inside the light
// loop; core BrdfModel::radiance_lit:
//   radiance = sum_j vis_j E_j f(L_j),  f = NoL+ (albedo/pi + f_ward).
// thickness is not read (the signature of every model's lit node).

// Once per shading point: the normal, view vector, Ward frame and front =
// albedo / pi (no far side: back = 0).
void node_oss_brdf_lit_point(OSS_HIGHP vec3 P, vec3 N, vec3 T, vec3 V, float thickness,
                             out OssLitPoint point) {
  point.N = oss_safe_normalize(N, vec3(0.0, 0.0, 1.0));
  point.V = oss_safe_normalize(V, point.N);
  oss_ward_frame(point.N, T, point.T, point.B);  // once per point, for every light
  point.front = oss_albedo * OSS_INV_PI;
  point.back = vec3(0.0);
}

// One light, already evaluated by the engine: L the unit vector toward it, E
// its irradiance on a surface facing it (shadow, falloff and cone included),
// added to radiance. Branch-free (ward.glsl, oss_ward_visible): the Ward term
// is 0 and the cosine clamped to 0 where NoL <= 0.
void node_oss_brdf_light(OssLitPoint point, vec3 L, vec3 E, inout vec3 radiance) {
  float NoL = dot(point.N, L);
  float fw = oss_ward_term_in_frame(point.N, point.T, point.B, L, point.V, oss_alpha_x, oss_alpha_y, oss_rho_s);
  OSS_ACCUMULATE(radiance, OSS_MUL(E, max(NoL, 0.0) * (point.front + fw)));  // both terms carry NoL; capped in mediump
}

// The ambient entry (core BrdfModel::radiance_ambient): the per-light form's
// diffuse terms under hemisphere irradiance, front * E_front + back * E_back,
// added to radiance. E_front is the irradiance from the hemisphere around N,
// E_back from the one around -N (pi L each for a uniform ambient radiance L;
// three.js's `irradiance` of its ambient, hemisphere and probe lights is
// E_front). No far side (back = 0: E_back is not read) and no Ward lobe. A
// negative irradiance (an SH probe's ringing) counts as 0 per channel, as in
// the core.
void node_oss_brdf_ambient(OssLitPoint point, vec3 E_front, vec3 E_back, inout vec3 radiance) {
  OSS_ACCUMULATE(radiance, OSS_MUL(max(E_front, vec3(0.0)), point.front));  // capped in mediump
}
