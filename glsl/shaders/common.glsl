// OSS Material shader library: common helpers (GLSL ES 1.00 compatible).
// The same math as core/include/oss/common.h, fresnel.h and phase.h; the
// parity tests in tests/glsl compare the two.
// Expects OSS_MIN_LEN2 (the smallest squared length that can be normalised)
// from the generated prelude.
#ifndef OSS_COMMON_GLSL
#define OSS_COMMON_GLSL

#define OSS_PI 3.14159265358979
#define OSS_INV_PI 0.318309886183791

// Products of non-negative factors: plain in highp; in mediump capped at
// OSS_MEDIUMP_MAX without any intermediate above it: min(a, MAX / max(b, 1)) b
// is at most MAX whether b is below 1 or not, and MAX / max(b, 1) <= MAX.
// (Radiance past 16384 is white in every display view, and an engine's
// exposure that needs more should export highp.)
#ifdef OSS_MEDIUMP
float oss_mul_capped(float a, float b) { return min(a, OSS_MEDIUMP_MAX / max(b, 1.0)) * b; }
vec3 oss_mul_capped(vec3 a, float b) { return min(a, vec3(OSS_MEDIUMP_MAX / max(b, 1.0))) * b; }
vec3 oss_mul_capped(vec3 a, vec3 b) { return min(a, OSS_MEDIUMP_MAX / max(b, vec3(1.0))) * b; }
#define OSS_MUL(a, b) oss_mul_capped(a, b)
// A light loop's sum: each term is capped, so the sum stays below 2 x 16384.
#define OSS_ACCUMULATE(sum, x) sum = min(sum + (x), vec3(OSS_MEDIUMP_MAX))
#else
#define OSS_MUL(a, b) ((a) * (b))
#define OSS_ACCUMULATE(sum, x) sum += (x)
#endif

// Normalises v; a zero vector, which has no direction, yields `fallback`
// instead of 0/0 = NaN.
vec3 oss_safe_normalize(vec3 v, vec3 fallback) {
#ifdef OSS_MEDIUMP
  // Range reduction: v is first divided by its largest component, so that
  // dot(v, v) lies in [1, 3] (a view vector 300 units long has |v|^2 = 9e4,
  // past fp16's 65504, and one of 5 mm has 2.5e-5, below its normal range).
  float m = max(max(abs(v.x), abs(v.y)), abs(v.z));
  if (!(m > OSS_MIN_LEN)) return fallback;
  v = v * (1.0 / m);
  return v * inversesqrt(dot(v, v));
#else
  float len2 = dot(v, v);
  return len2 > OSS_MIN_LEN2 ? v * inversesqrt(len2) : fallback;
#endif
}

// Unpolarised Fresnel reflectance of a smooth dielectric boundary, light
// arriving from outside onto a medium of relative index eta (Born & Wolf,
// "Principles of Optics", sec. 1.5.2).
float oss_fresnel_dielectric(float cos_i, float eta) {
  cos_i = clamp(cos_i, 0.0, 1.0);
  // Snell's law: sin^2(theta_t) = sin^2(theta_i) / eta^2.
  float sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
  if (sin2_t >= 1.0) return 1.0;  // total internal reflection (eta < 1)
  float cos_t = sqrt(1.0 - sin2_t);
  float r_s = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  float r_p = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  return 0.5 * (r_s * r_s + r_p * r_p);
}

// Schlick's approximation (Schlick 1994, eq. 24), valid for eta >= 1.
float oss_fresnel_schlick(float cos_i, float eta) {
  cos_i = clamp(cos_i, 0.0, 1.0);
  float f0 = (eta - 1.0) / (eta + 1.0);
  f0 *= f0;
  float m = 1.0 - cos_i;
  return f0 + (1.0 - f0) * (m * m) * (m * m) * m;
}

// Diffuse Fresnel reflectance Fdr, paper eq. (4) and its eta < 1 branch
// (MODELS.md, "Model 3").
float oss_Fdr(float eta) {
  if (eta >= 1.0) return -1.440 / (eta * eta) + 0.710 / eta + 0.668 + 0.0636 * eta;
  float inv = 1.0 / eta;
  return -0.4399 + 0.7099 * inv - 0.3319 * inv * inv + 0.0636 * inv * inv * inv;
}

// P(g): back-hemisphere integral of the Henyey-Greenstein phase function,
// paper eq. (5); the Taylor series near g = 0, where the closed form is 0/0.
float oss_P_hg(float g) {
  if (abs(g) < 1e-2) return (1.0 - g) * (0.5 - 0.25 * g - 0.25 * g * g);
  return (1.0 - g) / (2.0 * g) * ((1.0 + g) / sqrt(1.0 + g * g) - 1.0);
}

#endif  // OSS_COMMON_GLSL
