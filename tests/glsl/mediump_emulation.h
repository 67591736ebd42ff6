// The mediump forward pass of the exact mode (point light), line by line as
// the shader library (glsl/shaders/) writes it under OSS_MEDIUMP, in C++
// over a scalar type M: `Half` (GCC's _Float16: every mediump operation
// rounded to fp16, as a phone GPU computes mediump; SwiftShader and llvmpipe
// do not show it) or `float` (the same structure in fp32, which the parity
// test runs against the generated mediump GLSL compiled at highp, so that a
// change to the shader's structure without this file fails test_mediump).
//
// GLSL ES precision rules (ES 3.00 section 4.5.2) mirrored here: an operation
// takes the highest precision of its operands (a literal has none); the
// result is rounded to the precision of what it is stored in. OSS_HIGHP
// variables (positions, distances) are `float`; everything else is M. The
// functions keep the shaders' names (oss_f_ward_isotropic, ...).
//
// Half records the largest magnitude it was ever asked to hold (before
// rounding) and counts values past fp16's 65504 (or NaN), so a sweep can
// assert that no intermediate leaves fp16's range. exp, sqrt and inversesqrt
// are computed in fp32 and rounded once: correctly rounded, where a GPU's
// fp16 transcendentals may be 1-2 ulp (5e-4 to 1e-3 relative) off.
#pragma once

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <vector>

#include "oss/glsl.h"
#include "oss/models.h"

namespace oss::mediump {

struct Stats {
  float max_abs = 0.0f;  // the largest |value| a Half was made from
  long overflows = 0;    // values past 65504, or NaN
};
inline thread_local Stats stats;

inline constexpr float kHalfMax = 65504.0f;

struct Half {
  _Float16 v{};
  Half() = default;
  explicit Half(float f) : v(static_cast<_Float16>(f)) {
    const float a = std::fabs(f);
    if (a > stats.max_abs) stats.max_abs = a;
    if (!(a <= kHalfMax)) ++stats.overflows;
  }
  float f() const { return static_cast<float>(v); }
  // A literal or a prelude bound: rounded like any mediump value, not counted
  // as an intermediate.
  static Half literal(float x) {
    Half h;
    h.v = static_cast<_Float16>(x);
    return h;
  }
};

inline float val(float x) { return x; }
inline float val(Half x) { return x.f(); }
// A literal in a mediump expression (it takes the operation's precision).
template <class M>
M m(float x) {
  if constexpr (std::is_same_v<M, Half>)
    return Half::literal(x);
  else
    return x;
}

// Mediump operations: fp16 in, fp16 out.
inline Half operator+(Half a, Half b) { return Half(a.f() + b.f()); }
inline Half operator-(Half a, Half b) { return Half(a.f() - b.f()); }
inline Half operator-(Half a) { return Half(-a.f()); }
inline Half operator*(Half a, Half b) { return Half(a.f() * b.f()); }
inline Half operator/(Half a, Half b) { return Half(a.f() / b.f()); }
inline bool operator>(Half a, Half b) { return a.f() > b.f(); }
inline bool operator<=(Half a, Half b) { return a.f() <= b.f(); }

// Built-ins for both scalar types.
inline float exp_(float x) { return std::exp(x); }
inline Half exp_(Half x) { return Half(std::exp(x.f())); }
inline float sqrt_(float x) { return std::sqrt(x); }
inline Half sqrt_(Half x) { return Half(std::sqrt(x.f())); }
inline float inversesqrt_(float x) { return 1.0f / std::sqrt(x); }
inline Half inversesqrt_(Half x) { return Half(1.0f / std::sqrt(x.f())); }
inline float abs_(float x) { return std::fabs(x); }
inline Half abs_(Half x) { return Half(std::fabs(x.f())); }
// GLSL's min/max (no NaN rule): the second operand unless the first is smaller/larger.
template <class S>
S min_(S a, S b) {
  return val(b) < val(a) ? b : a;
}
template <class S>
S max_(S a, S b) {
  return val(a) < val(b) ? b : a;
}
template <class S>
S clamp_(S x, S lo, S hi) {
  return min_(max_(x, lo), hi);
}

template <class S>
struct V3 {
  S x, y, z;
};
template <class S>
V3<S> operator+(V3<S> a, V3<S> b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class S>
V3<S> operator-(V3<S> a, V3<S> b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class S>
V3<S> operator*(V3<S> a, V3<S> b) {
  return {a.x * b.x, a.y * b.y, a.z * b.z};
}
template <class S>
V3<S> operator/(V3<S> a, V3<S> b) {
  return {a.x / b.x, a.y / b.y, a.z / b.z};
}
template <class S>
V3<S> operator*(V3<S> a, S s) {
  return {a.x * s, a.y * s, a.z * s};
}
template <class S>
V3<S> operator*(S s, V3<S> a) {
  return {s * a.x, s * a.y, s * a.z};
}
template <class S>
V3<S> operator+(V3<S> a, S s) {
  return {a.x + s, a.y + s, a.z + s};
}
template <class S>
V3<S> operator-(V3<S> a) {
  return {-a.x, -a.y, -a.z};
}
template <class S>
S dot(V3<S> a, V3<S> b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class S>
V3<S> splat(S s) {
  return {s, s, s};
}
template <class S>
V3<S> exp_(V3<S> a) {
  return {exp_(a.x), exp_(a.y), exp_(a.z)};
}
template <class S>
V3<S> inversesqrt_(V3<S> a) {
  return {inversesqrt_(a.x), inversesqrt_(a.y), inversesqrt_(a.z)};
}
template <class S>
V3<S> min_(V3<S> a, V3<S> b) {
  return {min_(a.x, b.x), min_(a.y, b.y), min_(a.z, b.z)};
}
template <class S>
V3<S> max_(V3<S> a, V3<S> b) {
  return {max_(a.x, b.x), max_(a.y, b.y), max_(a.z, b.z)};
}
template <class S>
V3<S> cross(V3<S> a, V3<S> b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
// Rounds a highp (float) vector into a mediump one (a store).
template <class M>
V3<M> to(V3<float> v) {
  return {M(v.x), M(v.y), M(v.z)};
}
template <class M>
V3<M> to(const Vec3& v) {
  return {M(static_cast<float>(v.x)), M(static_cast<float>(v.y)), M(static_cast<float>(v.z))};
}
inline Vec3 to_double(V3<float> v) { return {v.x, v.y, v.z}; }
inline Vec3 to_double(V3<Half> v) { return {v.x.f(), v.y.f(), v.z.f()}; }

// The prelude's mediump bounds (generator.cpp prelude_common).
inline constexpr float kMediumpMax = 16384.0f, kMinLen = 1e-2f, kWardMinCos = 1e-3f, kWardMinAlpha = 1e-2f,
                       kWardMax = 16384.0f, kExpArgMax = 17.0f, kInvDMax = 200.0f, kRdMaxR = 200.0f, kDlLow = 0.025f,
                       kDlHigh = 50.0f, kTranslucencyMax = 16384.0f;
inline constexpr float kPi = 3.14159265358979f, kInvPi = 0.318309886183791f;

// common.glsl: oss_mul_capped, oss_safe_normalize, oss_fresnel_dielectric/_schlick.
template <class M>
M oss_mul_capped(M a, M b) {
  return min_(a, m<M>(kMediumpMax) / max_(b, m<M>(1.0f))) * b;
}
template <class M>
V3<M> oss_mul_capped(V3<M> a, M b) {
  return min_(a, splat(m<M>(kMediumpMax) / max_(b, m<M>(1.0f)))) * b;
}
template <class M>
V3<M> oss_mul_capped(V3<M> a, V3<M> b) {
  return min_(a, splat(m<M>(kMediumpMax)) / max_(b, splat(m<M>(1.0f)))) * b;
}

template <class M>
V3<M> oss_safe_normalize(V3<M> v, V3<M> fallback) {
  M mx = max_(max_(abs_(v.x), abs_(v.y)), abs_(v.z));
  if (!(mx > m<M>(kMinLen))) return fallback;
  v = v * (m<M>(1.0f) / mx);
  return v * inversesqrt_(dot(v, v));
}

template <class M>
M oss_fresnel_dielectric(M cos_i, M eta) {
  const M one = m<M>(1.0f);
  cos_i = clamp_(cos_i, m<M>(0.0f), one);
  M sin2_t = (one - cos_i * cos_i) / (eta * eta);
  if (!(sin2_t <= one) || !(one > sin2_t)) return one;  // sin2_t >= 1: total internal reflection
  M cos_t = sqrt_(one - sin2_t);
  M r_s = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  M r_p = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  return m<M>(0.5f) * (r_s * r_s + r_p * r_p);
}

template <class M>
M oss_fresnel_schlick(M cos_i, M eta) {
  const M one = m<M>(1.0f);
  cos_i = clamp_(cos_i, m<M>(0.0f), one);
  M f0 = (eta - one) / (eta + one);
  f0 = f0 * f0;
  M mm = one - cos_i;
  return f0 + (one - f0) * (mm * mm) * (mm * mm) * mm;
}

// light.glsl, point light: L and dist from highp P and light position.
template <class M>
void oss_shading_frame(V3<float> P, V3<M>& N, V3<M>& V, V3<float> light_position, V3<M>& L, float& dist) {
  N = oss_safe_normalize(N, V3<M>{m<M>(0.0f), m<M>(0.0f), m<M>(1.0f)});
  V = oss_safe_normalize(V, N);
  V3<float> to_light = light_position - P;
  float len2 = dot(to_light, to_light);
  dist = std::sqrt(len2);
  L = len2 > 1e-30f ? to<M>(to_light * inversesqrt_(len2)) : N;  // OSS_HIGHP_MIN_LEN2 with highp
}

// ward.glsl, mediump branches.
template <class M>
void oss_tangent_frame(V3<M> N, V3<M> T_hint, V3<M>& T, V3<M>& B) {
  V3<M> t = T_hint - N * dot(N, T_hint);
  M len2 = dot(t, t);
  if (val(len2) > 1e-12f) {
    T = t * inversesqrt_(len2);
  } else {
    const M one = m<M>(1.0f);
    M s = val(N.z) >= 0.0f ? one : m<M>(-1.0f);
    M a = m<M>(-1.0f) / (s + N.z);
    M b = N.x * N.y * a;
    T = V3<M>{one + s * N.x * N.x * a, s * b, -s * N.x};
  }
  B = cross(N, T);
}

template <class M>
M oss_ward_normalization(WardVariant variant, M NoL, M NoV, M hoN, M hoh, M ax_ay, M rho_s) {
  const M one = m<M>(1.0f);
  M f;
  if (variant == WardVariant::duer) {
    f = oss_mul_capped(oss_mul_capped(rho_s / (m<M>(4.0f) * m<M>(kPi) * ax_ay), one / NoL), one / NoV);
  } else if (variant == WardVariant::balanced) {
    M inv_hoN = one / hoN;
    f = oss_mul_capped(
        oss_mul_capped(oss_mul_capped(oss_mul_capped(rho_s / (m<M>(kPi) * ax_ay), hoh * inv_hoN), inv_hoN), inv_hoN),
        inv_hoN);
  } else {
    f = oss_mul_capped(oss_mul_capped(rho_s / (m<M>(4.0f) * m<M>(kPi) * ax_ay), inversesqrt_(NoL)), inversesqrt_(NoV));
  }
  return min_(f, m<M>(kWardMax));
}

template <class M>
M oss_ward_exponent(M s, M hoN) {
  M inv_hoN = m<M>(1.0f) / hoN;
  return oss_mul_capped(oss_mul_capped(s, inv_hoN), inv_hoN);
}

// oss_ward_visible: branch-free, the lobe is computed on clamped cosines and multiplied by 0 or 1.
template <class M>
M oss_ward_visible(M NoL, M NoV) {
  return NoL > m<M>(kWardMinCos) && NoV > m<M>(kWardMinCos) ? m<M>(1.0f) : m<M>(0.0f);
}

template <class M>
M oss_f_ward(WardVariant variant, V3<M> N, V3<M> T, V3<M> B, V3<M> L, V3<M> V, M alpha_x, M alpha_y, M rho_s) {
  M NoL = dot(N, L), NoV = dot(N, V);
  M visible = oss_ward_visible(NoL, NoV);
  M hoN_h = NoL + NoV;  // h.N
  NoL = max_(NoL, m<M>(kWardMinCos));
  NoV = max_(NoV, m<M>(kWardMinCos));
  alpha_x = max_(alpha_x, m<M>(kWardMinAlpha));
  alpha_y = max_(alpha_y, m<M>(kWardMinAlpha));
  V3<M> h = L + V;
  M hoN = max_(hoN_h, m<M>(2.0f) * m<M>(kWardMinCos));
  M hoT = dot(h, T) / alpha_x;
  M hoB = dot(h, B) / alpha_y;
  M lobe = exp_(-oss_ward_exponent(hoT * hoT + hoB * hoB, hoN));
  return visible * (oss_ward_normalization(variant, NoL, NoV, hoN, dot(h, h), alpha_x * alpha_y, rho_s) * lobe);
}

template <class M>
M oss_f_ward_isotropic(WardVariant variant, V3<M> N, V3<M> L, V3<M> V, M alpha, M rho_s) {
  M NoL = dot(N, L), NoV = dot(N, V);
  M visible = oss_ward_visible(NoL, NoV);
  M hoN_h = NoL + NoV;  // h.N
  NoL = max_(NoL, m<M>(kWardMinCos));
  NoV = max_(NoV, m<M>(kWardMinCos));
  V3<M> h = L + V;
  M hoN = max_(hoN_h, m<M>(2.0f) * m<M>(kWardMinCos));
  M hoh = dot(h, h);
  alpha = max_(alpha, m<M>(kWardMinAlpha));
  V3<M> h_t = h - N * hoN_h;
  M lobe = exp_(-oss_ward_exponent(dot(h_t, h_t) / (alpha * alpha), hoN));
  return visible * (oss_ward_normalization(variant, NoL, NoV, hoN, hoh, alpha * alpha, rho_s) * lobe);
}

// The material as the shader sees it: shader_inputs' values rounded to fp16
// (baked mediump constants), and the switches.
template <class M>
struct Inputs {
  Model model;
  WardVariant variant = WardVariant::original;
  bool isotropic = false, L_all = false, schlick = false;
  M alpha_x{}, alpha_y{}, rho_s{}, rho_d{}, rho_ts{}, dL_min{}, mm_per_unit{}, k{}, eta{};
  V3<M> f_d{}, sigma_tr{}, f_s{}, albedo{}, alpha{}, z_r{}, z_v{};

  M Fdr_eta{};
  V3<M> R_d_total{}, R_d_0{};
  bool lit = false;  // the scene-lit mode's inputs

  Inputs(Model mdl, const Material& mat, bool scene_lit = false) : model(mdl), lit(scene_lit) {
    variant = mat.ward_variant;
    isotropic = mat.alpha_x == mat.alpha_y;  // baked: ward_isotropic()
    L_all = mat.L_all;
    schlick = mat.fresnel == FresnelMode::schlick;
    for (const auto& in : glsl::shader_inputs(mdl, mat, false, lit ? glsl::Lighting::scene : glsl::Lighting::exact)) {
      const std::string& n = in.name;
      const M s = M(static_cast<float>(in.value.x));
      const V3<M> v = to<M>(in.value);
      if (n == "alpha_x")
        alpha_x = s;
      else if (n == "alpha_y")
        alpha_y = s;
      else if (n == "rho_s")
        rho_s = s;
      else if (n == "rho_d")
        rho_d = s;
      else if (n == "rho_ts")
        rho_ts = s;
      else if (n == "dL_min")
        dL_min = s;
      else if (n == "mm_per_unit")
        mm_per_unit = s;
      else if (n == "k")
        k = s;
      else if (n == "eta")
        eta = s;
      else if (n == "f_d")
        f_d = v;
      else if (n == "sigma_tr")
        sigma_tr = v;
      else if (n == "f_s")
        f_s = v;
      else if (n == "albedo")
        albedo = v;
      else if (n == "alpha")
        alpha = v;
      else if (n == "z_r")
        z_r = v;
      else if (n == "z_v")
        z_v = v;
      else if (n == "Fdr_eta")
        Fdr_eta = s;
      else if (n == "R_d_total")
        R_d_total = v;
      else if (n == "R_d_0")
        R_d_0 = v;
    }
  }
};

template <class M>
M oss_ward_term(const Inputs<M>& in, V3<M> N, V3<M> T_hint, V3<M> L, V3<M> V) {
  if (in.isotropic) return oss_f_ward_isotropic(in.variant, N, L, V, in.alpha_x, in.rho_s);
  V3<M> T, B;
  oss_tangent_frame(N, T_hint, T, B);
  return oss_f_ward(in.variant, N, T, B, L, V, in.alpha_x, in.alpha_y, in.rho_s);
}

// dipole.glsl, mediump branch.
template <class M>
V3<M> oss_dipole_source(V3<M> sigma_tr, V3<M> z, M r) {
  V3<M> mx = max_(splat(r), z);
  V3<M> rm = splat(r) / mx, zm = z / mx;
  V3<M> inv_d = min_(inversesqrt_(rm * rm + zm * zm) / mx, splat(m<M>(kInvDMax)));
  V3<M> x = min_(sigma_tr, splat(m<M>(kExpArgMax)) * inv_d) * (splat(m<M>(1.0f)) / inv_d);
  return ((x + m<M>(1.0f)) * exp_(-x)) * (z * inv_d) * (inv_d * inv_d);
}

template <class M>
V3<M> oss_R_d(V3<M> alpha, V3<M> sigma_tr, V3<M> z_r, V3<M> z_v, M r) {
  r = min_(r, m<M>(kRdMaxR));
  return alpha * (m<M>(0.25f) * m<M>(kInvPi)) *
         (oss_dipole_source(sigma_tr, z_r, r) + oss_dipole_source(sigma_tr, z_v, r));
}

template <class M>
M oss_fresnel_transmittance(bool schlick, M cos_i, M eta) {
  return m<M>(1.0f) - (schlick ? oss_fresnel_schlick(cos_i, eta) : oss_fresnel_dielectric(cos_i, eta));
}

// oss.glsl, mediump branch.
template <class M>
M oss_translucency(M rho_ts, M dL, M dL_min) {
  M dl = clamp_(dL, max_(dL_min, m<M>(kDlLow)), m<M>(kDlHigh));
  M c = m<M>(20.0f) * rho_ts;
  return c / max_(dl * dl * sqrt_(dl), c * (m<M>(1.0f) / m<M>(kTranslucencyMax)));
}

template <class M>
V3<M> oss_thickness_transmittance(V3<M> sigma_tr, float t_mm) {
  float t = t_mm > 0.0f ? t_mm : 0.0f;
  // highp t: sigma_tr * t, the min and exp are highp operations; the result
  // is rounded when the mediump vec3 is returned.
  auto e = [&](M s) { return std::exp(-std::min(val(s) * t, kExpArgMax)); };
  return to<M>(V3<float>{e(sigma_tr.x), e(sigma_tr.y), e(sigma_tr.z)});
}

// The node functions of the exact mode with a point light: radiance for
// light_color and light_L, the shading point P (highp), the interpolated N,
// tangent T and view vector V = camera - P (each a mediump varying), and the
// thickness in scene units (OSS: node_oss_oss_thickness; 0 is the paper's form).
template <class M>
V3<M> node_radiance(const Inputs<M>& in, V3<float> P, V3<float> N_in, V3<float> T_in, V3<float> V_in,
                    V3<float> light_position, V3<float> light_color_in, float light_L_in, float thickness = 0.0f) {
  V3<M> N = to<M>(N_in), T = to<M>(T_in), V = to<M>(V_in), L;
  const V3<M> light_color = to<M>(light_color_in);
  const M light_L = M(light_L_in);
  float dist;
  oss_shading_frame(P, N, V, light_position, L, dist);
  M NoL = dot(N, L);
  const M zero = m<M>(0.0f);
  switch (in.model) {
    case Model::brdf: {  // node_brdf.glsl
      if (!(NoL > zero)) return splat(zero);
      M fw = oss_ward_term(in, N, T, L, V);
      return oss_mul_capped(oss_mul_capped(in.albedo * m<M>(kInvPi) + fw, light_L * NoL), light_color);
    }
    case Model::bssrdf: {                            // node_bssrdf.glsl
      M r = M(std::min(val(in.k) * dist, kRdMaxR));  // highp product and min, then stored
      M ft = oss_fresnel_transmittance(in.schlick, abs_(NoL), in.eta) *
             oss_fresnel_transmittance(in.schlick, dot(N, V), in.eta);
      V3<M> S_d = (m<M>(kInvPi) * ft) * oss_R_d(in.alpha, in.sigma_tr, in.z_r, in.z_v, r);
      return oss_mul_capped(oss_mul_capped(S_d, light_L), light_color);
    }
    case Model::oss:
      break;
  }
  // node_oss.glsl: node_oss_oss_terms, then oss_radiance with the transmittance.
  M fw = zero;
  if (NoL > zero) fw = oss_ward_term(in, N, T, L, V);
  // mm_per_unit * 1e-3 is a mediump product; times the highp dist a highp one, stored.
  M dL = M(dist * val(in.mm_per_unit * m<M>(1e-3f)));
  float t_mm = thickness;
  t_mm *= val(in.mm_per_unit);
  V3<M> transmit = oss_thickness_transmittance(in.sigma_tr, t_mm);
  M cos_l = max_(NoL, zero);
  V3<M> diffuse =
      oss_mul_capped(in.f_d, splat(in.rho_d * cos_l) + transmit * oss_translucency(in.rho_ts, dL, in.dL_min));
  if (in.L_all) diffuse = oss_mul_capped(diffuse, light_L);
  return oss_mul_capped(diffuse + oss_mul_capped(in.f_s, oss_mul_capped(cos_l * fw, light_L)), light_color);
}

// ---- The scene-lit mode (scene_light.glsl, node_*_lit.glsl), point lights ----

struct ScenePoint {
  V3<float> position, color;
  float power, shadow;
};

// oss_scene_light for a point light (OSS_LIGHT_POINT): its irradiance E and L.
template <class M>
V3<M> oss_scene_light(const ScenePoint& l, V3<float> P, V3<M> N, V3<M>& L) {
  L = N;
  const M shadow = M(l.shadow), power = M(l.power), zero = m<M>(0.0f);  // mediump uniforms
  const V3<M> color = to<M>(l.color);
  M vis = shadow > zero ? min_(shadow, m<M>(1.0f)) : zero;
  M lowest = min_(min_(color.x, color.y), min_(color.z, power));
  M total = color.x + color.y + color.z + power;
  const bool usable = val(lowest) >= 0.0f && val(total) < 1e30f;
  V3<M> E = splat(zero);
  if (usable && vis > zero) {
    float scale = val(vis) * val(power);  // OSS_HIGHP
    V3<float> to_light = l.position - P;
    float len2 = dot(to_light, to_light);
    V3<float> N_high{val(N.x), val(N.y), val(N.z)};
    V3<float> L_high = len2 > 1e-30f ? to_light * inversesqrt_(len2) : N_high;
    L = to<M>(L_high);
    float d = std::max(std::sqrt(len2), 1e-4f);  // OSS_HIGHP_MIN_DIST
    scale /= 4.0f * kPi * d * d;
    // color (mediump) * scale (highp): a highp product, capped, then stored (OSS_LIGHT_E_MAX).
    E = to<M>(V3<float>{std::min(val(color.x) * scale, 16384.0f), std::min(val(color.y) * scale, 16384.0f),
                        std::min(val(color.z) * scale, 16384.0f)});
  }
  return E;
}

template <class M>
void oss_accumulate(V3<M>& sum, V3<M> x) {
  sum = min_(sum + x, splat(m<M>(kMediumpMax)));
}

// OssLitPoint (scene_light.glsl): one shading point, once per point.
template <class M>
struct LitPoint {
  V3<M> N, V, T, B, front, back;
};

// node_<model>_lit_point: the point's normal, view vector, Ward frame and
// per-light factors, thickness in scene units.
template <class M>
LitPoint<M> node_lit_point(const Inputs<M>& in, V3<float> N_in, V3<float> T_in, V3<float> V_in, float thickness) {
  LitPoint<M> p;
  const M zero = m<M>(0.0f), one = m<M>(1.0f);
  p.N = oss_safe_normalize(to<M>(N_in), V3<M>{zero, zero, one});
  p.V = oss_safe_normalize(to<M>(V_in), p.N);
  p.T = p.B = splat(zero);
  if (in.model != Model::bssrdf && !in.isotropic) oss_tangent_frame(p.N, to<M>(T_in), p.T, p.B);  // oss_ward_frame
  const M th = M(thickness);  // the mediump thickness argument
  switch (in.model) {
    case Model::brdf:
      p.front = in.albedo * m<M>(kInvPi);
      p.back = splat(zero);
      return p;
    case Model::bssrdf: {
      p.front = ((one - in.Fdr_eta) * oss_fresnel_transmittance(in.schlick, dot(p.N, p.V), in.eta) * m<M>(kInvPi)) *
                in.R_d_total;
      float t_mm = val(th) > 0.0f ? val(th) : 0.0f;
      t_mm = std::min(t_mm * val(in.mm_per_unit), kRdMaxR);
      p.back = p.front * oss_R_d(splat(one), in.sigma_tr, in.z_r, in.z_v, M(t_mm)) / in.R_d_0;
      return p;
    }
    case Model::oss:
      break;
  }
  p.front = oss_mul_capped(in.f_d, in.rho_d * m<M>(kInvPi));
  float t_mm = val(th);
  t_mm *= val(in.mm_per_unit);
  p.back = oss_mul_capped(oss_mul_capped(in.f_d, m<M>(20.0f) * in.rho_ts * m<M>(kInvPi)),
                          oss_thickness_transmittance(in.sigma_tr, t_mm));
  return p;
}

// node_<model>_light: one light of direction L and irradiance E added to radiance.
template <class M>
void node_light(const Inputs<M>& in, const LitPoint<M>& p, V3<M> L, V3<M> E, V3<M>& radiance) {
  const M zero = m<M>(0.0f);
  M NoL = dot(p.N, L);
  auto ward = [&]() {  // oss_ward_term_in_frame
    if (in.isotropic) return oss_f_ward_isotropic(in.variant, p.N, L, p.V, in.alpha_x, in.rho_s);
    return oss_f_ward(in.variant, p.N, p.T, p.B, L, p.V, in.alpha_x, in.alpha_y, in.rho_s);
  };
  switch (in.model) {
    case Model::brdf:  // branch-free: ward() is 0 where NoL <= 0
      oss_accumulate(radiance, oss_mul_capped(E, max_(NoL, zero) * (p.front + ward())));
      return;
    case Model::bssrdf:
      oss_accumulate(radiance, E * (NoL > zero ? p.front * NoL : p.back * (-NoL)));
      return;
    case Model::oss:
      break;
  }
  const V3<M> lit = NoL * (p.front + oss_mul_capped(in.f_s, ward()));  // branch-free: both sides, one kept
  const V3<M> far = (-NoL) * p.back;
  oss_accumulate(radiance, oss_mul_capped(E, NoL > zero ? lit : far));
}

// node_<model>_ambient: the ambient entry, hemisphere irradiance E_front
// (around N) and E_back (around -N) added to radiance; a negative irradiance
// counts as 0; the BRDF has no far side.
template <class M>
void node_ambient(const Inputs<M>& in, const LitPoint<M>& p, V3<M> E_front, V3<M> E_back, V3<M>& radiance) {
  const V3<M> zero = splat(m<M>(0.0f));
  if (in.model == Model::brdf) {
    oss_accumulate(radiance, oss_mul_capped(max_(E_front, zero), p.front));
    return;
  }
  oss_accumulate(radiance, oss_mul_capped(max_(E_front, zero), p.front) + oss_mul_capped(max_(E_back, zero), p.back));
}

// node_<model>_lit: radiance for the point lights, thickness in scene units.
template <class M>
V3<M> node_radiance_lit(const Inputs<M>& in, V3<float> P, V3<float> N_in, V3<float> T_in, V3<float> V_in,
                        const std::vector<ScenePoint>& lights, float thickness) {
  const LitPoint<M> p = node_lit_point(in, N_in, T_in, V_in, thickness);
  V3<M> radiance = splat(m<M>(0.0f));
  for (const ScenePoint& l : lights) {
    V3<M> L;
    V3<M> E = oss_scene_light(l, P, p.N, L);
    node_light(in, p, L, E, radiance);
  }
  return radiance;
}

}  // namespace oss::mediump
