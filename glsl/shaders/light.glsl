// The key light: a point light (OSS_LIGHT_DIRECTIONAL == 0: a position) or a
// directional light (1: a direction toward the light and the distance that
// the distance terms, 1/dL^2.5 and the scaled dipole r, use). The core
// evaluates a directional light as a point light at P + distance * direction.
#ifndef OSS_LIGHT_GLSL
#define OSS_LIGHT_GLSL

#if OSS_LIGHT_DIRECTIONAL == 1
#define OSS_LIGHT_PARAMS vec3 light_direction, OSS_HIGHP float light_distance
#define OSS_LIGHT_ARGS light_direction, light_distance
#else
#define OSS_LIGHT_PARAMS OSS_HIGHP vec3 light_position
#define OSS_LIGHT_ARGS light_position
#endif

// The unit vector L toward the light and the distance to it (scene units).
// A light at the shaded point has no direction: L = N there (as in the core).
void oss_light_vector(OSS_HIGHP vec3 P, vec3 N, OSS_LIGHT_PARAMS, out vec3 L,
                      out OSS_HIGHP float dist) {
#if OSS_LIGHT_DIRECTIONAL == 1
  L = oss_safe_normalize(light_direction, N);
  dist = light_distance;
#else
  // In highp even in a mediump shader: a light 1 cm away has |to_light|^2 =
  // 1e-4, below what mediump can normalise.
  OSS_HIGHP vec3 to_light = light_position - P;
  OSS_HIGHP float len2 = dot(to_light, to_light);
  dist = sqrt(len2);
  L = len2 > OSS_HIGHP_MIN_LEN2 ? to_light * inversesqrt(len2) : N;
#endif
}

// The start of every node function: N and V normalised, L and the distance.
void oss_shading_frame(OSS_HIGHP vec3 P, inout vec3 N, inout vec3 V, OSS_LIGHT_PARAMS, out vec3 L,
                       out OSS_HIGHP float dist) {
  N = oss_safe_normalize(N, vec3(0.0, 0.0, 1.0));
  V = oss_safe_normalize(V, N);
  oss_light_vector(P, N, OSS_LIGHT_ARGS, L, dist);
}

#endif  // OSS_LIGHT_GLSL
