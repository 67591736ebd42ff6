// The one light loop of the scene-lit mode, written once for every model:
// MODEL stands for the model's name (brdf, bssrdf, oss), put in by the
// generator (glsl/src/library.cpp, model_file) when it copies this file after
// the model's node_<model>_lit.glsl. The core's radiance_lit does the same: the
// model's per-point factors once, then its per-light form summed over the
// lights (core/src/models/kernels.h, for_each_point_lit):
//   radiance = sum_j node_oss_MODEL_light(point, L_j, E_j),
// L_j and E_j from the engine's light arrays (scene_light.glsl), up to
// oss_light_count. An engine with its own light loop (three.js's RE_Direct)
// calls node_oss_MODEL_lit_point and node_oss_MODEL_light itself.
void node_oss_MODEL_lit(OSS_HIGHP vec3 P, vec3 N, vec3 T, vec3 V, float thickness, out vec3 radiance) {
  OssLitPoint point;
  node_oss_MODEL_lit_point(P, N, T, V, thickness, point);
  radiance = vec3(0.0);
  for (int j = 0; j < OSS_MAX_LIGHTS; ++j) {  // GLSL ES 1.00: a constant loop bound
    if (j >= oss_light_count) break;
    vec3 L;
    vec3 E = OSS_SCENE_LIGHT(j, P, point.N, L);
    node_oss_MODEL_light(point, L, E, radiance);
  }
}
