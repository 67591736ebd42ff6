// The lights of the scene-lit mode, with Blender's falloff; core
// core/include/oss/lights.h (sample_light, spot_attenuation, light_usable) and
// the light loop of core/src/models.cpp. The engine supplies the light arrays
// oss_light_* (declared by the generator) from its light list.
// Expects OSS_MAX_LIGHTS, OSS_HIGHP, OSS_HIGHP_MIN_LEN2 and OSS_HIGHP_MIN_DIST
// (1e-4 scene units as in the core; 1e-2 where highp is missing) from the prelude,
// and, in mediump only, OSS_LIGHT_E_MAX.
#ifndef OSS_SCENE_LIGHT_GLSL
#define OSS_SCENE_LIGHT_GLSL

// One shading point of the scene-lit mode, computed once per point by the
// model's node_oss_<model>_lit_point and read for every light by its per-light
// entry node_oss_<model>_light(point, L, E, radiance): the core's radiance_lit
// computes the same per-point factors before its light loop (core
// src/models.cpp). An engine with its own light loop (three.js's RE_Direct)
// calls the per-light entry with its own L and E.
struct OssLitPoint {
  vec3 N;      // the unit normal
  vec3 V;      // the unit view vector
  vec3 T;      // Ward's tangent frame (unused where isotropic, and by the BSSRDF)
  vec3 B;
  vec3 front;  // the lit side's f / NoL without the Ward lobe (NoL > 0)
  vec3 back;   // the far side's f / -NoL (NoL <= 0; the BRDF: 0)
};

#define OSS_LIGHT_POINT 0
#define OSS_LIGHT_SPOT 1
#define OSS_LIGHT_SUN 2

// The shadow factor of light j at P: the engine's per-light oss_light_shadow
// by default. An engine with shadow maps defines OSS_LIGHT_SHADOW(j, P) before
// this file to its own per-fragment lookup (1 lit, 0 in shadow).
#ifndef OSS_LIGHT_SHADOW
#define OSS_LIGHT_SHADOW(j, P) oss_light_shadow[j]
#endif

// Cycles 3.4's spot attenuation (core spot_attenuation): with c = dot(-L, axis),
// c0 = cos(size/2) = spot.x and s = (1 - c0) blend (blend = spot.y):
// 0 for c <= c0, else c * smoothstep(0, s, c - c0).
// In highp even in a mediump shader: c - c0 near the cone's edge is a small
// difference of numbers near 1, which fp16 (ulp 5e-4 there) would band.
OSS_HIGHP float oss_spot_attenuation(OSS_HIGHP vec3 axis, OSS_HIGHP vec2 spot, OSS_HIGHP vec3 L) {
  OSS_HIGHP float c = -dot(L, axis);
  OSS_HIGHP float c0 = spot.x;
  if (c <= c0) return 0.0;
  OSS_HIGHP float s = (1.0 - c0) * spot.y;
  OSS_HIGHP float t = c - c0;
  if (s > 0.0 && t < s) {
    OSS_HIGHP float x = t / s;
    return c * x * x * (3.0 - 2.0 * x);
  }
  return c;
}

// One light at P (core sample_light): L, the unit vector toward it, and its
// irradiance E on a surface facing it (W m^-2, scene units taken as metres as
// Blender does) times the shadow factor:
//   point: E = color * power / (4 pi d^2)      spot: the same times the spot mask
//   sun:   E = color * power (strength)
// The shadow factor is clamped to [0, 1] (shadows only remove light).
// A light that the core's light_problem rejects gives 0 (models.h SceneLights:
// such lights are skipped): a negative, NaN or infinite colour or power
// (min() >= 0 rejects negative values, and the sum, NaN or Inf if any term
// is, must stay below 1e30, where the core's bound is the largest double), a
// spot or sun without a direction, a spot outside 0 < size <= pi (0 <=
// cos(size/2) < 1) or 0 <= blend <= 1. Positions and directions are not
// checked for NaN. GLSL does not guarantee NaN semantics (min(NaN, x) may be
// x, and compilers may merge comparisons), so this holds where the driver
// keeps IEEE comparisons, as Mesa's llvmpipe does (tested): an engine should
// not send such lights.
vec3 oss_scene_light(int type, OSS_HIGHP vec3 position, OSS_HIGHP vec3 direction, vec3 color,
                     float power, OSS_HIGHP vec2 spot, float shadow, OSS_HIGHP vec3 P, vec3 N,
                     out vec3 L) {
  L = N;
  float vis = shadow > 0.0 ? min(shadow, 1.0) : 0.0;  // NaN counts as 0
  float lowest = min(min(color.r, color.g), min(color.b, power));
  float total = color.r + color.g + color.b + power;
  bool usable = lowest >= 0.0 && total < 1e30;
  OSS_HIGHP float axis_len2 = dot(direction, direction);
  if (type != OSS_LIGHT_POINT) usable = usable && axis_len2 > OSS_HIGHP_MIN_LEN2;
  if (type == OSS_LIGHT_SPOT)
    usable = usable && spot.x >= 0.0 && spot.x < 1.0 && spot.y >= 0.0 && spot.y <= 1.0;
  vec3 E = vec3(0.0);
  if (usable && vis > 0.0) {
    OSS_HIGHP vec3 axis = direction * inversesqrt(max(axis_len2, OSS_HIGHP_MIN_LEN2));  // unused by a point
    OSS_HIGHP float scale = vis * power;  // sun: its strength
    if (type == OSS_LIGHT_SUN) {
      L = -axis;
    } else {
      // In highp even in a mediump shader: a light 1 cm away has |to_light|^2 = 1e-4.
      OSS_HIGHP vec3 to_light = position - P;
      OSS_HIGHP float len2 = dot(to_light, to_light);
      // A light at P has no direction: L = N there (as in the core).
      OSS_HIGHP vec3 L_high = len2 > OSS_HIGHP_MIN_LEN2 ? to_light * inversesqrt(len2) : N;
      L = L_high;
      // Distances below 1e-4 scene units are clamped (core sample_light): 1/d^2
      // diverges at the light.
      OSS_HIGHP float d = max(sqrt(len2), OSS_HIGHP_MIN_DIST);
      scale /= 4.0 * OSS_PI * d * d;
      if (type == OSS_LIGHT_SPOT) scale *= oss_spot_attenuation(axis, spot, L_high);
    }
#ifdef OSS_LIGHT_E_MAX
    // mediump only: E stays below fp16's 65504 (a 1 kW bulb 1 cm away gives 8e5).
    E = min(color * scale, vec3(OSS_LIGHT_E_MAX));
#else
    E = color * scale;
#endif
  }
  return E;
}

// Light j of the engine's arrays at P (j a loop index: GLSL ES 1.00 indexes
// uniform arrays only with constant-index expressions, Appendix A).
#define OSS_SCENE_LIGHT(j, P, N, L) oss_scene_light(oss_light_type[j], oss_light_position[j], oss_light_direction[j], oss_light_color[j], oss_light_power[j], oss_light_spot[j], OSS_LIGHT_SHADOW(j, P), P, N, L)

#endif  // OSS_SCENE_LIGHT_GLSL
