// The three reflectance models (see oss/models.h). The scalar and the batch
// entry points share one kernel per model and mode, so that they give the
// same bits: the BRDF's and the scene-lit forms are inline per-point kernels;
// the exact mode of the scaled BSSRDF and of OSS runs in blocks of points
// (BssrdfBlock, OssBlock: structure of arrays, vectorised, the exponentials
// through libmvec), a scalar point being a block of one.
#include "oss/models.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#if OSS_VECTOR_EXP
#include <immintrin.h>
// glibc's libmvec (GLIBC_2.22): exp of two doubles (the SSE2 variant of the
// x86-64 vector ABI, ifunc-dispatched to SSE4.1 code where present) and of
// four (the AVX2 variant).
extern "C" __m128d _ZGVbN2v_exp(__m128d);
extern "C" [[gnu::target("avx2")]] __m256d _ZGVdN4v_exp(__m256d);
#endif

namespace oss {
namespace {

// The dipole divides by sigma_t' = sigma_a + sigma_s; each parameter may be 0
// on its own (Spectralon has sigma_a = 0), but their sum must reach
// kMinExtinction (oss/dipole.h) in every channel.
void require_extinction(const Material& m) {
  static const char* kChannel[] = {"R", "G", "B"};
  for (int c = 0; c < 3; ++c)
    if (!(m.sigma_a[c] + m.sigma_s[c] >= kMinExtinction)) {
      char value[32];
      std::snprintf(value, sizeof value, "%.17g", m.sigma_a[c] + m.sigma_s[c]);
      throw std::invalid_argument(
          std::string("parameters 'sigma_a' + 'sigma_s' = ") + value + " in channel " + kChannel[c] +
          ": expected sigma_a + sigma_s >= 0.001 (mm^-1, a mean free path of at most 1 m) in every "
          "channel for the dipole");
    }
}

// Shading geometry common to all models: normalised N, V, the light direction
// and distance (the blocks below compute the same, point by point).
// The blocks' vector helpers, on one lane's scalars (the loops are
// `omp simd`). glm::dot's order.
[[gnu::always_inline]] inline double dot3(double ax, double ay, double az, double bx, double by, double bz) noexcept {
  return ax * bx + ay * by + az * bz;
}

// geometry()'s safe_normalize: (x, y, z) / its length, or the fallback
// (fx, fy, fz) where its squared length is at most 1e-300. Divided
// unconditionally and selected after: branch-free, so vectorised.
[[gnu::always_inline]] inline void unit_or(double& x, double& y, double& z, double fx, double fy, double fz) noexcept {
  const double l2 = dot3(x, y, z, x, y, z);
  const double l = std::sqrt(l2);
  const bool ok = l2 > 1e-300;
  const double qx = x / l, qy = y / l, qz = z / l;
  x = ok ? qx : fx, y = ok ? qy : fy, z = ok ? qz : fz;
}

struct Geometry {
  Vec3 N, V, L;
  double dist;  // |x_light - x|, scene units
};

inline Geometry geometry(const ShadingPoint& s, const PointLight& light) noexcept {
  Geometry g;
  g.N = safe_normalize(s.N, Vec3(0.0, 0.0, 1.0));
  g.V = safe_normalize(s.V, g.N);
  const Vec3 to_light = light.position - s.P;
  g.dist = std::sqrt(glm::dot(to_light, to_light));
  // A light at the shaded point has no direction; take the normal (NoL = 1).
  g.L = safe_normalize(to_light, g.N);
  return g;
}

// exp(x[i]) in place for i in [0, n), n a multiple of W. With
// OSS_VECTOR_EXP (glibc's libmvec, core/CMakeLists.txt) W at a time by
// libmvec's vector exp of GCC's `omp declare simd` ABI (_ZGVbN2v_exp,
// _ZGVdN4v_exp on AVX2): within 3 ulp of the scalar std::exp (measured over
// [-708, 709]: 55% equal, 43% 1 ulp, 2% 2-3 ulp), exact at 0, +-Inf and NaN.
// Every caller, scalar point or batch, goes through the same W (chosen once
// per process, block_width()), so a point's value does not depend on where
// it falls in a batch, nor on the thread count.
#if OSS_VECTOR_EXP
inline void exp2_in_place(double* x, std::size_t n) noexcept {
  for (std::size_t i = 0; i < n; i += 2) _mm_storeu_pd(x + i, _ZGVbN2v_exp(_mm_loadu_pd(x + i)));
}
[[gnu::target("avx2")]] inline void exp4_in_place(double* x, std::size_t n) noexcept {
  for (std::size_t i = 0; i < n; i += 4) _mm256_storeu_pd(x + i, _ZGVdN4v_exp(_mm256_loadu_pd(x + i)));
}
// 4 lanes (AVX2 loops and exp) where the CPU has AVX2, 2 (SSE2) otherwise.
inline int block_width() noexcept {
  static const int w = __builtin_cpu_supports("avx2") ? 4 : 2;
  return w;
}
#else
inline int block_width() noexcept { return 2; }
#endif

template <int W>
[[gnu::always_inline]] inline void exp_in_place(double* x, std::size_t n) noexcept {
#if OSS_VECTOR_EXP
  if constexpr (W == 4)
    exp4_in_place(x, n);
  else
    exp2_in_place(x, n);
#else
  for (std::size_t i = 0; i < n; ++i) x[i] = std::exp(x[i]);
#endif
}

// thickness_transmittance() (oss/oss.h) with its three exponentials in one
// exp_in_place() call: the scene-lit OSS's, scalar and batch alike.
inline Vec3 thickness_transmittance_lanes(const Vec3& sigma_tr, double t_mm) noexcept {
  const double t = t_mm > 0.0 ? std::min(t_mm, std::numeric_limits<double>::max()) : 0.0;
  alignas(32) double x[4] = {-sigma_tr.x * t, -sigma_tr.y * t, -sigma_tr.z * t, 0.0};
  if (block_width() == 4)
    exp_in_place<4>(x, 4);
  else
    exp_in_place<2>(x, 4);
  return {x[0], x[1], x[2]};
}

// The scaled dipole over blocks of points, structure of arrays, so that the
// compiler vectorises the square roots and divisions and exp_in_place()
// takes the six exponentials of a point (two sources, three channels) in
// vectors. The same arithmetic, in the same order, as R_d_channel() and
// S_d() (oss/dipole.h); the constants of a material are hoisted here.
constexpr std::size_t kBlock = 64;  // points per block (a multiple of 4)

struct BssrdfBlock {
  DipoleConstants c;
  double k;
  FresnelMode mode;
  double eta2;  // eta * eta (fresnel_dielectric's)
  double f0;    // Schlick's f0
  double z_r[3], z_v[3], zr2[3], zv2[3], s_tr[3], a4pi[3];

  BssrdfBlock(const DipoleConstants& dc, double k_, FresnelMode m) noexcept : c(dc), k(k_), mode(m) {
    eta2 = c.eta * c.eta;
    f0 = ((c.eta - 1.0) / (c.eta + 1.0)) * ((c.eta - 1.0) / (c.eta + 1.0));
    for (int j = 0; j < 3; ++j) {
      z_r[j] = c.z_r[j];
      z_v[j] = c.z_v[j];
      zr2[j] = c.z_r[j] * c.z_r[j];
      zv2[j] = c.z_v[j] * c.z_v[j];
      s_tr[j] = c.sigma_tr[j];
      a4pi[j] = c.alpha[j] / (4.0 * kPi);
    }
  }

  // fresnel_transmittance(cos_i, eta, Mode), written without branches.
  template <FresnelMode Mode>
  double ft(double cos_i) const noexcept {
    const double ci = std::clamp(cos_i, 0.0, 1.0);
    if constexpr (Mode == FresnelMode::schlick) {
      const double m = 1.0 - ci;
      return 1.0 - (f0 + (1.0 - f0) * (m * m) * (m * m) * m);
    }
    const double eta = c.eta;
    const double sin2_t = (1.0 - ci * ci) / eta2;
    // Total internal reflection (sin2_t >= 1, eta < 1 only) reflects all;
    // the max() only keeps that lane's unused square root quiet.
    const double cos_t = std::sqrt(std::max(1.0 - sin2_t, 0.0));
    const double r_s = (ci - eta * cos_t) / (ci + eta * cos_t);
    const double r_p = (eta * ci - cos_t) / (eta * ci + cos_t);
    const double fr = 0.5 * (r_s * r_s + r_p * r_p);
    return 1.0 - (sin2_t >= 1.0 ? 1.0 : fr);
  }

  // Points [begin, begin + m) of b (m <= kBlock) for `light`: out[c][i].
  void operator()(const ShadingBatch& b, std::size_t begin, std::size_t m, const PointLight& light,
                  double (*out)[kBlock]) const noexcept {
    if (block_width() == 4)
      run4(b, begin, m, light, out);
    else
      run2(b, begin, m, light, out);
  }

  // The block's code for W lanes: compiled for SSE2 (W = 2) and AVX2 (W = 4,
  // without FMA: no contraction, the same roundings).
  void run2(const ShadingBatch& b, std::size_t begin, std::size_t m, const PointLight& light,
            double (*out)[kBlock]) const noexcept {
    if (mode == FresnelMode::schlick)
      run<FresnelMode::schlick, 2>(b, begin, m, light, out);
    else
      run<FresnelMode::exact, 2>(b, begin, m, light, out);
  }
#if OSS_VECTOR_EXP
  [[gnu::target("avx2")]] void run4(const ShadingBatch& b, std::size_t begin, std::size_t m, const PointLight& light,
                                    double (*out)[kBlock]) const noexcept {
    if (mode == FresnelMode::schlick)
      run<FresnelMode::schlick, 4>(b, begin, m, light, out);
    else
      run<FresnelMode::exact, 4>(b, begin, m, light, out);
  }
#else
  void run4(const ShadingBatch& b, std::size_t begin, std::size_t m, const PointLight& light,
            double (*out)[kBlock]) const noexcept {
    run2(b, begin, m, light, out);
  }
#endif

  template <FresnelMode Mode, int W>
  [[gnu::always_inline]] void run(const ShadingBatch& b, std::size_t begin, std::size_t m, const PointLight& light,
                                  double (*out)[kBlock]) const noexcept {
    alignas(32) double in[12][kBlock];
    // Whole vectors: the lanes past m repeat the first point, and are dropped.
    const std::size_t me = (m + W - 1) / W * W;
    for (std::size_t i = 0; i < me; ++i) {
      const std::size_t j = begin + (i < m ? i : 0);
      const Vec3 P = b.P[j], N = b.N[j], V = b.V[j];
      in[0][i] = P.x, in[1][i] = P.y, in[2][i] = P.z;
      in[3][i] = N.x, in[4][i] = N.y, in[5][i] = N.z;
      in[6][i] = V.x, in[7][i] = V.y, in[8][i] = V.z;
    }
    alignas(32) double r[kBlock], pre[kBlock];
    const double lx = light.position.x, ly = light.position.y, lz = light.position.z;
#pragma omp simd
    for (std::size_t i = 0; i < me; ++i) {
      // geometry(): safe_normalize of N (fallback +z) and V (fallback N).
      double nx = in[3][i], ny = in[4][i], nz = in[5][i];
      unit_or(nx, ny, nz, 0.0, 0.0, 1.0);
      double vx = in[6][i], vy = in[7][i], vz = in[8][i];
      unit_or(vx, vy, vz, nx, ny, nz);
      const double tx = lx - in[0][i], ty = ly - in[1][i], tz = lz - in[2][i];
      const double t2 = dot3(tx, ty, tz, tx, ty, tz);
      const double dist = std::sqrt(t2);
      const bool t_ok = t2 > 1e-300;
      // A light at the shaded point has no direction; take the normal (NoL = 1).
      const double qx = tx / dist, qy = ty / dist, qz = tz / dist;
      const double Lx = t_ok ? qx : nx, Ly = t_ok ? qy : ny, Lz = t_ok ? qz : nz;
      // The scaled distance, mm; k = 0 gives r = 0 also for a light at infinity.
      const double kd = k * dist;
      r[i] = k > 0.0 ? kd : 0.0;
      const double cos_i = std::abs(dot3(nx, ny, nz, Lx, Ly, Lz));
      pre[i] = kInvPi * (ft<Mode>(cos_i) * ft<Mode>(dot3(nx, ny, nz, vx, vy, vz)));
    }
    // R_d_channel(): in[] is reused for 1/d_r, 1/d_v (rows 0-5); ex holds
    // the exponents, then the exponentials.
    alignas(32) double ex[6][kBlock], d[6][kBlock];
    for (int c3 = 0; c3 < 3; ++c3)
#pragma omp simd
      for (std::size_t i = 0; i < me; ++i) {
        const double ar = std::abs(r[i]);
        const double rr = ar < 1e100 ? ar : 1e100;
        const double r2 = rr * rr;
        const double dr2 = r2 + zr2[c3], dv2 = r2 + zv2[c3];
        const double inv_dr = 1.0 / std::sqrt(dr2), inv_dv = 1.0 / std::sqrt(dv2);
        const double d_r = dr2 * inv_dr, d_v = dv2 * inv_dv;
        in[2 * c3][i] = inv_dr, in[2 * c3 + 1][i] = inv_dv;
        d[2 * c3][i] = d_r, d[2 * c3 + 1][i] = d_v;
        ex[2 * c3][i] = -s_tr[c3] * d_r, ex[2 * c3 + 1][i] = -s_tr[c3] * d_v;
      }
    for (int q = 0; q < 6; ++q) exp_in_place<W>(ex[q], me);
    for (int c3 = 0; c3 < 3; ++c3) {
      const double lc = light.color[c3] * light.L;
#pragma omp simd
      for (std::size_t i = 0; i < me; ++i) {
        const double inv_dr = in[2 * c3][i], inv_dv = in[2 * c3 + 1][i];
        const double real = z_r[c3] * (s_tr[c3] * d[2 * c3][i] + 1.0) * ex[2 * c3][i] * (inv_dr * inv_dr * inv_dr);
        const double virt =
            z_v[c3] * (s_tr[c3] * d[2 * c3 + 1][i] + 1.0) * ex[2 * c3 + 1][i] * (inv_dv * inv_dv * inv_dv);
        out[c3][i] = lc * (pre[i] * (a4pi[c3] * (real + virt)));
      }
    }
  }

  // One point, through the same block code.
  Vec3 point(const ShadingPoint& s, const PointLight& light) const noexcept {
    const ShadingBatch one{1, {&s.P.x, 3, 1}, {&s.N.x, 3, 1}, {&s.T.x, 3, 1}, {&s.V.x, 3, 1}, nullptr};
    alignas(16) double out[3][kBlock];
    (*this)(one, 0, 1, light, out);
    return {out[0][0], out[1][0], out[2][0]};
  }
};

// OSS's eq. (6) over blocks of points, as BssrdfBlock: the same arithmetic,
// in the same order, as geometry() above, make_tangent_frame() and f_ward()
// (oss/ward.h; f_ward() skipped unless NoL > 0), oss_radiance() and
// thickness_transmittance() (oss/oss.h), with dL = (dist * mm_per_unit) *
// 1e-3 in metres (multiplied in this order so that a tiny mm_per_unit times
// an infinite distance stays infinite), branch-free so that the compiler vectorises it, with the
// exponentials (Ward's lobe, the thickness's three) through exp_in_place().
struct OssBlock {
  WardParams ward;
  OssShading sh;
  Vec3 fd, sigma_tr;
  double mm_per_unit;
  // Set: the BRDF model instead (oss/models.h: light_color * L * NoL *
  // (albedo / pi + f_ward), 0 unless NoL > 0), which shares the geometry and
  // Ward's lobe; sh, fd, sigma_tr and mm_per_unit are then unused.
  const Vec3* brdf_albedo = nullptr;

  void operator()(const ShadingBatch& b, std::size_t begin, std::size_t m, const PointLight& light,
                  double (*out)[kBlock]) const noexcept {
    if (block_width() == 4)
      run4(b, begin, m, light, out);
    else
      run2(b, begin, m, light, out);
  }

  template <int W>
  void variant(const ShadingBatch& b, std::size_t begin, std::size_t m, const PointLight& light,
               double (*out)[kBlock]) const noexcept {
    switch (ward.variant) {
      case WardVariant::duer:
        return run<WardVariant::duer, W>(b, begin, m, light, out);
      case WardVariant::balanced:
        return run<WardVariant::balanced, W>(b, begin, m, light, out);
      case WardVariant::original:
      default:
        return run<WardVariant::original, W>(b, begin, m, light, out);
    }
  }
  void run2(const ShadingBatch& b, std::size_t begin, std::size_t m, const PointLight& light,
            double (*out)[kBlock]) const noexcept {
    variant<2>(b, begin, m, light, out);
  }
#if OSS_VECTOR_EXP
  [[gnu::target("avx2")]] void run4(const ShadingBatch& b, std::size_t begin, std::size_t m, const PointLight& light,
                                    double (*out)[kBlock]) const noexcept {
    variant<4>(b, begin, m, light, out);
  }
#else
  void run4(const ShadingBatch& b, std::size_t begin, std::size_t m, const PointLight& light,
            double (*out)[kBlock]) const noexcept {
    run2(b, begin, m, light, out);
  }
#endif

  template <WardVariant Variant, int W>
  [[gnu::always_inline]] void run(const ShadingBatch& b, std::size_t begin, std::size_t m, const PointLight& light,
                                  double (*out)[kBlock]) const noexcept {
    alignas(32) double in[13][kBlock];
    // Whole vectors: the lanes past m repeat the first point, and are dropped.
    const std::size_t me = (m + W - 1) / W * W;
    for (std::size_t i = 0; i < me; ++i) {
      const std::size_t j = begin + (i < m ? i : 0);
      const Vec3 P = b.P[j], N = b.N[j], T = b.T[j], V = b.V[j];
      in[0][i] = P.x, in[1][i] = P.y, in[2][i] = P.z;
      in[3][i] = N.x, in[4][i] = N.y, in[5][i] = N.z;
      in[6][i] = T.x, in[7][i] = T.y, in[8][i] = T.z;
      in[9][i] = V.x, in[10][i] = V.y, in[11][i] = V.z;
      in[12][i] = b.thickness ? b.thickness[j] : 0.0;
    }
    const double lx = light.position.x, ly = light.position.y, lz = light.position.z;
    const double ax = ward.alpha_x, ay = ward.alpha_y, ax_ay = ax * ay;
    // f_ward()'s prefactors, left to right as there.
    const double k_orig = 4.0 * kPi * ax_ay, k_bal = kPi * ax_ay;
    const double ts = 20.0 * sh.rho_ts;  // oss_translucency()
    const bool thick = b.thickness != nullptr && !brdf_albedo;
    // ex: Ward's exponent, then (thick) the thickness's three; the rest are
    // the per-point factors.
    alignas(32) double ex[4][kBlock], pre[kBlock], cosl[kBlock], trans[kBlock], nol[kBlock];
#pragma omp simd
    for (std::size_t i = 0; i < me; ++i) {
      // geometry(): safe_normalize of N (fallback +z) and V (fallback N).
      double nx = in[3][i], ny = in[4][i], nz = in[5][i];
      unit_or(nx, ny, nz, 0.0, 0.0, 1.0);
      double vx = in[9][i], vy = in[10][i], vz = in[11][i];
      unit_or(vx, vy, vz, nx, ny, nz);
      const double tx = lx - in[0][i], ty = ly - in[1][i], tz = lz - in[2][i];
      const double t2 = dot3(tx, ty, tz, tx, ty, tz);
      const double dist = std::sqrt(t2);
      const bool t_ok = t2 > 1e-300;
      const double qx = tx / dist, qy = ty / dist, qz = tz / dist;
      // A light at the shaded point has no direction; take the normal (NoL = 1).
      const double Lx = t_ok ? qx : nx, Ly = t_ok ? qy : ny, Lz = t_ok ? qz : nz;
      const double NoL = dot3(nx, ny, nz, Lx, Ly, Lz);
      const double NoV = dot3(nx, ny, nz, vx, vy, vz);
      // make_tangent_frame(N, T): Gram-Schmidt, or Duff et al.'s basis.
      const double hx = in[6][i], hy = in[7][i], hz = in[8][i];
      const double nh = dot3(nx, ny, nz, hx, hy, hz);
      const double gx = hx - nx * nh, gy = hy - ny * nh, gz = hz - nz * nh;
      const double g2 = dot3(gx, gy, gz, gx, gy, gz);
      const double gl = std::sqrt(g2);
      const double sign = std::copysign(1.0, nz);
      const double a = -1.0 / (sign + nz);
      const double bb = nx * ny * a;
      const bool g_ok = g2 > 1e-12;
      const double qgx = gx / gl, qgy = gy / gl, qgz = gz / gl;
      const double Tx = g_ok ? qgx : 1.0 + sign * nx * nx * a;
      const double Ty = g_ok ? qgy : sign * bb;
      const double Tz = g_ok ? qgz : -sign * nx;
      // glm::cross(N, T)'s order.
      const double Bx = ny * Tz - Ty * nz, By = nz * Tx - Tz * nx, Bz = nx * Ty - Tx * ny;
      // f_ward(): 0 where the light or the view is grazing (kWardMinCos).
      // (f_ward() is skipped unless NoL > 0: that decides for a NaN NoL.)
      const double Hx = Lx + vx, Hy = Ly + vy, Hz = Lz + vz;
      const double hoN = dot3(Hx, Hy, Hz, nx, ny, nz);
      const double hoT = dot3(Hx, Hy, Hz, Tx, Ty, Tz) / ax;
      const double hoB = dot3(Hx, Hy, Hz, Bx, By, Bz) / ay;
      const double e = -(hoT * hoT + hoB * hoB) / (hoN * hoN);
      double f;
      if constexpr (Variant == WardVariant::duer) {
        f = ward.rho_s / (k_orig * NoL * NoV);
      } else if constexpr (Variant == WardVariant::balanced) {
        const double hoN2 = hoN * hoN;
        f = ward.rho_s * dot3(Hx, Hy, Hz, Hx, Hy, Hz) / (k_bal * hoN2 * hoN2);
      } else {
        f = ward.rho_s / (k_orig * std::sqrt(NoL * NoV));
      }
      // One select per test (no && or ||, which GCC keeps as branches).
      double ev = NoL <= kWardMinCos ? 0.0 : e, fv = NoL <= kWardMinCos ? 0.0 : f;
      ev = NoV <= kWardMinCos ? 0.0 : ev, fv = NoV <= kWardMinCos ? 0.0 : fv;
      ex[0][i] = NoL > 0.0 ? ev : 0.0, pre[i] = NoL > 0.0 ? fv : 0.0;
      cosl[i] = std::max(NoL, 0.0);
      nol[i] = NoL;
      // dL in metres (see above).
      const double dL = (dist * mm_per_unit) * 1e-3;
      const double dl = std::max(dL, sh.dL_min);
      trans[i] = ts / (dl * dl * std::sqrt(dl));
      // thickness_transmittance()'s t.
      const double t_mm = in[12][i] * mm_per_unit;
      const double tc = std::min(t_mm, std::numeric_limits<double>::max());
      in[12][i] = t_mm > 0.0 ? tc : 0.0;
    }
    exp_in_place<W>(ex[0], me);
    if (brdf_albedo) {
      for (int c3 = 0; c3 < 3; ++c3) {
        const double lc = light.color[c3], alb = (*brdf_albedo)[c3] * kInvPi;
#pragma omp simd
        for (std::size_t i = 0; i < me; ++i) {
          const double v = lc * (light.L * nol[i]) * (alb + pre[i] * ex[0][i]);
          out[c3][i] = nol[i] <= 0.0 ? 0.0 : v;  // both terms carry the cosine NoL
        }
      }
      return;
    }
    if (thick) {
      for (int c3 = 0; c3 < 3; ++c3) {
        const double s_tr = -sigma_tr[c3];
#pragma omp simd
        for (std::size_t i = 0; i < me; ++i) ex[1 + c3][i] = s_tr * in[12][i];
        exp_in_place<W>(ex[1 + c3], me);
      }
    }
    const double diffuse_scale = sh.L_all ? light.L : 1.0;
    for (int c3 = 0; c3 < 3; ++c3) {
      const double lc = light.color[c3], fdc = fd[c3], fsc = sh.f_s[c3];
      // Without a thickness, exp(-sigma_tr * 0) = 1 exactly: not evaluated.
      const double* transmit = thick ? ex[1 + c3] : nullptr;
#pragma omp simd
      for (std::size_t i = 0; i < me; ++i) {
        const double fw = pre[i] * ex[0][i];  // f_ward(): prefactor * lobe
        const double tr = transmit ? transmit[i] : 1.0;
        const double diffuse = fdc * (sh.rho_d * cosl[i] + trans[i] * tr);
        out[c3][i] = lc * (diffuse_scale * diffuse + fsc * (light.L * cosl[i] * fw));
      }
    }
  }

  // One point, through the same block code.
  Vec3 point(const ShadingPoint& s, const PointLight& light) const noexcept {
    const ShadingBatch one{1, {&s.P.x, 3, 1}, {&s.N.x, 3, 1}, {&s.T.x, 3, 1}, {&s.V.x, 3, 1}, &s.thickness};
    alignas(32) double out[3][kBlock];
    (*this)(one, 0, 1, light, out);
    return {out[0][0], out[1][0], out[2][0]};
  }
};

// The scene-lit loop: sum over the usable lights of visibility * E * f(L),
// where f(N, V, L, NoL) is a model's per-light shading function.
template <class PerLight>
Vec3 light_loop(const ShadingPoint& s, const SceneLights& lights, PerLight&& f) noexcept {
  const Vec3 N = safe_normalize(s.N, Vec3(0.0, 0.0, 1.0));
  const Vec3 V = safe_normalize(s.V, N);
  Vec3 sum(0.0);
  for (std::size_t j = 0; j < lights.count; ++j) {
    const PreparedLight one = lights.prepared ? PreparedLight() : PreparedLight(lights.lights[j]);
    const PreparedLight& light = lights.prepared ? lights.prepared[j] : one;
    if (!light.usable) continue;  // what light_problem() rejects is skipped
    // A visibility outside [0, 1] (or NaN) is clamped: shadows only remove light.
    double vis = lights.visibility ? lights.visibility[j] : 1.0;
    vis = vis > 0.0 ? std::min(vis, 1.0) : 0.0;
    if (vis == 0.0) continue;
    const LightSample ls = sample_light(light, s.P, N);
    // A usable light can still overflow E to Inf (power 1e308 up close);
    // capped, so that a zero lobe gives 0, not Inf * 0 = NaN.
    const Vec3 E = glm::min(ls.E, Vec3(std::numeric_limits<double>::max()));
    sum += vis * E * f(N, V, ls.L, glm::dot(N, ls.L));
  }
  // Finite inputs give finite sums; a light of power 1e308 could still
  // overflow, and a renderer would rather show white than Inf.
  return glm::min(sum, Vec3(std::numeric_limits<double>::max()));
}

// The exact mode's light, applied to a kernel(point, light): 0 for a light
// that point_light_problem() rejects (it would give NaN or negative radiance).
// A usable light can still overflow a kernel's products to Inf when its
// colour or intensity is near 1e308 (L NoL with NoL a rounding above 1,
// light_color L f_ward), and Inf times a zero term is NaN. Where the kernel's
// value is not finite, it is evaluated again for a white light of the same
// intensity, the colour multiplied afterwards, each step capped at the
// largest double (white, never Inf); and where even the white light's value
// is NaN, `split(point, white light)` gives it from factors evaluated for
// L = 1, times L. Finite values, the usual case, are the kernel's own.
constexpr double kMax = std::numeric_limits<double>::max();

inline bool any_nan(const Vec3& v) noexcept { return std::isnan(v.x) || std::isnan(v.y) || std::isnan(v.z); }

template <class Kernel, class Split>
class ExactLight {
 public:
  ExactLight(const PointLight& light, const Kernel& kernel, const Split& split) noexcept
      : light_(light), white_(light), usable_(point_light_usable(light)), kernel_(kernel), split_(split) {
    white_.color = Vec3(1.0);
  }
  Vec3 operator()(const ShadingPoint& s) const noexcept {
    if (!usable_) return Vec3(0.0);
    const Vec3 v = kernel_(s, light_);
    // x * 0 is 0 for a finite x, NaN for Inf or NaN: one test for the three.
    return finish(s, v);
  }
  bool usable() const noexcept { return usable_; }
  // v, the kernel's value at s, where it is finite; the overflow path otherwise.
  Vec3 finish(const ShadingPoint& s, const Vec3& v) const noexcept {
    if (v.x * 0.0 + v.y * 0.0 + v.z * 0.0 == 0.0) return v;
    return overflowed(s);
  }

 private:
  // Out of the batch loop's way (not inlined): it keeps the loop as tight
  // as the kernel alone, a tenth faster for OSS.
  [[gnu::noinline, gnu::cold]] Vec3 overflowed(const ShadingPoint& s) const noexcept {
    Vec3 w = kernel_(s, white_);
    if (any_nan(w)) w = split_(s, white_);
    return glm::min(light_.color * glm::min(w, Vec3(kMax)), Vec3(kMax));
  }

  PointLight light_, white_;
  bool usable_;
  const Kernel& kernel_;
  const Split& split_;
};

// The split of a model whose radiance is linear in L (BRDF, scaled BSSRDF):
// the kernel for L = 1, times L (finite times finite: Inf at worst, not NaN).
template <class Kernel>
auto linear_in_L(const Kernel& kernel) noexcept {
  return [&kernel](const ShadingPoint& s, const PointLight& white) {
    PointLight one = white;
    one.L = 1.0;
    return glm::min(kernel(s, one), Vec3(kMax)) * white.L;
  };
}

// OSS's kernel and split: eq. (6) is linear in L but for its diffuse terms
// without L_all, so the split evaluates the diffuse terms (f_s = 0) and the
// specular one (rho_d = rho_ts = 0) apart for L = 1, each exactly its terms
// (the dropped ones are exact zeros).
struct OssExact {
  OssBlock block;  // a copy: kept in registers over a batch

  Vec3 operator()(const ShadingPoint& s, const PointLight& light) const noexcept { return block.point(s, light); }
  auto split() const noexcept {
    return [this](const ShadingPoint& s, const PointLight& white) {
      PointLight one = white;
      one.L = 1.0;
      OssBlock diffuse = block, specular = block;
      diffuse.sh.f_s = Vec3(0.0);
      diffuse.sh.L_all = specular.sh.L_all = false;
      specular.sh.rho_d = specular.sh.rho_ts = 0.0;
      const Vec3 d = glm::min(diffuse.point(s, one), Vec3(kMax));
      const Vec3 f = glm::min(specular.point(s, one), Vec3(kMax));
      return glm::min(d * (block.sh.L_all ? white.L : 1.0), Vec3(kMax)) + glm::min(f * white.L, Vec3(kMax));
    };
  }
};

// A batch through a block kernel (BssrdfBlock, OssBlock) and the exact
// mode's light (ExactLight): the same values as the scalar entry points,
// which evaluate a block of one.
template <class Block, class Kernel, class Split>
void for_each_block(const ShadingBatch& b, const PointLight& light, Vec3OutView out, const Block& block,
                    const Kernel& kernel, const Split& split) noexcept {
  const ExactLight<Kernel, Split> exact(light, kernel, split);
  if (!exact.usable()) {
    for (std::size_t i = 0; i < b.n; ++i) out.set(i, Vec3(0.0));
    return;
  }
  alignas(32) double v[3][kBlock];
  for (std::size_t begin = 0; begin < b.n; begin += kBlock) {
    const std::size_t m = std::min(kBlock, b.n - begin);
    block(b, begin, m, light, v);
    for (std::size_t i = 0; i < m; ++i) {
      const Vec3 r(v[0][i], v[1][i], v[2][i]);
      out.set(begin + i, r.x * 0.0 + r.y * 0.0 + r.z * 0.0 == 0.0 ? r : exact.finish(b[begin + i], r));
    }
  }
}

template <class Kernel, class Split>
Vec3 exact_radiance(const ShadingPoint& s, const PointLight& light, const Kernel& kernel, const Split& split) noexcept {
  return ExactLight<Kernel, Split>(light, kernel, split)(s);
}

template <class Kernel, class Split>
void for_each_point(const ShadingBatch& b, const PointLight& light, Vec3OutView out, const Kernel& kernel,
                    const Split& split) noexcept {
  const ExactLight<Kernel, Split> exact(light, kernel, split);
  for (std::size_t i = 0; i < b.n; ++i) out.set(i, exact(b[i]));
}

template <class Model>
void for_each_point_lit(const Model& model, const ShadingBatch& b, const SceneLights& lights,
                        Vec3OutView out) noexcept {
  // The lights' own constants once per batch (up to 16 lights; more are
  // prepared at each point, as the scalar entry points do).
  constexpr std::size_t kPrepared = 16;
  PreparedLight prepared[kPrepared];
  SceneLights scene = lights;
  if (!lights.prepared && lights.count <= kPrepared) {
    for (std::size_t j = 0; j < lights.count; ++j) prepared[j] = PreparedLight(lights.lights[j]);
    scene.prepared = prepared;
  }
  for (std::size_t i = 0; i < b.n; ++i) {
    SceneLights row = scene;
    if (lights.visibility) row.visibility = lights.visibility + i * lights.count;
    out.set(i, model.radiance_lit(b[i], row));
  }
}

// An ambient irradiance as radiance_ambient() reads it (oss/models.h), per
// channel: a negative or NaN value counts as 0 (irradiance is never
// negative; an SH probe's ringing in one channel leaves the others), +Inf as
// the largest double (as light_loop caps E), so that a zero factor gives 0.
inline Vec3 ambient_irradiance(const Vec3& E) noexcept {
  Vec3 out;
  for (int c = 0; c < 3; ++c) out[c] = E[c] > 0.0 ? std::min(E[c], kMax) : 0.0;
  return out;
}

// The ambient entry of every model (oss/models.h): front * E_front + back *
// E_back, each product capped as light_loop caps its sum.
inline Vec3 ambient_sum(const Vec3& front, const Vec3& back, const Vec3& E_front, const Vec3& E_back) noexcept {
  const Vec3 sum = glm::min(ambient_irradiance(E_front) * front, Vec3(kMax)) +
                   glm::min(ambient_irradiance(E_back) * back, Vec3(kMax));
  return glm::min(sum, Vec3(kMax));
}

// A model with lit_factors(s, front, back): its ambient entry.
template <class Model>
Vec3 ambient_of(const Model& model, const ShadingPoint& s, const Vec3& E_front, const Vec3& E_back) noexcept {
  Vec3 front, back;
  model.lit_factors(s, front, back);
  return ambient_sum(front, back, E_front, E_back);
}

template <class Model>
void for_each_point_ambient(const Model& model, const ShadingBatch& b, Vec3View E_front, Vec3View E_back,
                            Vec3OutView out) noexcept {
  for (std::size_t i = 0; i < b.n; ++i) out.set(i, model.radiance_ambient(b[i], E_front[i], E_back[i]));
}

}  // namespace

WardParams ward_params(const Material& m) noexcept { return {m.alpha_x, m.alpha_y, m.rho_s, m.ward_variant}; }

DipoleParams dipole_params(const Material& m) noexcept { return {m.sigma_a, m.sigma_s, m.eta}; }

OssLayer oss_layer(const Material& m) noexcept { return {m.sigma_a, m.sigma_s, m.g, m.d, m.eta_t, m.eta_b}; }

OssShading oss_shading(const Material& m) noexcept { return {m.rho_d, m.rho_ts, m.f_s, m.dL_min, m.L_all}; }

BrdfModel::BrdfModel(const Material& m) {
  validate(m);
  require_extinction(m);
  ward_ = ward_params(m);
  albedo_ = R_d_total(DipoleConstants::from(dipole_params(m))) * m.texture_color;
}

// The scalar and the batch entry points share OssBlock's BRDF form (one
// point is a block of one), so the two give the same bits.
Vec3 BrdfModel::radiance(const ShadingPoint& s, const PointLight& light) const noexcept {
  const OssBlock block{ward_, {}, Vec3(0.0), Vec3(0.0), 0.0, &albedo_};
  const auto kernel = [&](const ShadingPoint& p, const PointLight& l) { return block.point(p, l); };
  return exact_radiance(s, light, kernel, linear_in_L(kernel));
}

void BrdfModel::radiance(const ShadingBatch& b, const PointLight& light, Vec3OutView out) const noexcept {
  const OssBlock block{ward_, {}, Vec3(0.0), Vec3(0.0), 0.0, &albedo_};
  const auto kernel = [&](const ShadingPoint& p, const PointLight& l) { return block.point(p, l); };
  for_each_block(b, light, out, block, kernel, linear_in_L(kernel));
}

Vec3 BrdfModel::radiance_lit(const ShadingPoint& s, const SceneLights& lights) const noexcept {
  const TangentFrame tb = make_tangent_frame(safe_normalize(s.N, Vec3(0.0, 0.0, 1.0)), s.T);
  return light_loop(s, lights, [&](const Vec3& N, const Vec3& V, const Vec3& L, double NoL) {
    if (NoL <= 0.0) return Vec3(0.0);
    return NoL * (albedo_ * kInvPi + f_ward(ward_, N, tb, L, V));
  });
}

void BrdfModel::radiance_lit(const ShadingBatch& b, const SceneLights& lights, Vec3OutView out) const noexcept {
  for_each_point_lit(*this, b, lights, out);
}

// The ambient entry: radiance_lit's Lambert term albedo / pi NoL+ with NoL+ E
// -> E_front; no far side, no Ward lobe (oss/models.h).
Vec3 BrdfModel::radiance_ambient(const ShadingPoint&, const Vec3& E_front, const Vec3&) const noexcept {
  return ambient_sum(albedo_ * kInvPi, Vec3(0.0), E_front, Vec3(0.0));
}

void BrdfModel::radiance_ambient(const ShadingBatch& b, Vec3View E_front, Vec3View E_back,
                                 Vec3OutView out) const noexcept {
  for_each_point_ambient(*this, b, E_front, E_back, out);
}

BssrdfModel::BssrdfModel(const Material& m) {
  validate(m);
  require_extinction(m);
  dipole_ = DipoleConstants::from(dipole_params(m));
  R_d_total_ = R_d_total(dipole_);
  k_ = m.k;
  mm_per_unit_ = m.mm_per_unit;
  fresnel_ = m.fresnel;
}

// The scalar and the batch entry points share BssrdfBlock (one point is a
// block of one), so the two give the same bits.
Vec3 BssrdfModel::radiance(const ShadingPoint& s, const PointLight& light) const noexcept {
  const BssrdfBlock block(dipole_, k_, fresnel_);
  const auto kernel = [&](const ShadingPoint& p, const PointLight& l) { return block.point(p, l); };
  return exact_radiance(s, light, kernel, linear_in_L(kernel));
}

void BssrdfModel::radiance(const ShadingBatch& b, const PointLight& light, Vec3OutView out) const noexcept {
  const BssrdfBlock block(dipole_, k_, fresnel_);
  const auto kernel = [&](const ShadingPoint& p, const PointLight& l) { return block.point(p, l); };
  for_each_block(b, light, out, block, kernel, linear_in_L(kernel));
}

void BssrdfModel::lit_factors(const ShadingPoint& s, Vec3& front, Vec3& back) const noexcept {
  const Vec3 N = safe_normalize(s.N, Vec3(0.0, 0.0, 1.0));
  const double NoV = glm::dot(N, safe_normalize(s.V, N));
  // Per point: the view-side Fresnel and the light-side mean 1 - Fdr.
  front = (1.0 - dipole_.Fdr) * fresnel_transmittance(NoV, dipole_.eta, fresnel_) * R_d_total_ * kInvPi;
  const double t_mm = s.thickness > 0.0 ? s.thickness * mm_per_unit_ : 0.0;
  back = front * R_d_falloff(dipole_, t_mm);
}

Vec3 BssrdfModel::radiance_lit(const ShadingPoint& s, const SceneLights& lights) const noexcept {
  Vec3 front, back;
  lit_factors(s, front, back);
  return light_loop(s, lights, [&](const Vec3&, const Vec3&, const Vec3&, double NoL) {
    return NoL > 0.0 ? NoL * front : -NoL * back;
  });
}

void BssrdfModel::radiance_lit(const ShadingBatch& b, const SceneLights& lights, Vec3OutView out) const noexcept {
  for_each_point_lit(*this, b, lights, out);
}

// The ambient entry: radiance_lit's front NoL+ + back (-NoL)+ with the
// cosine-weighted light replaced by E_front and E_back (oss/models.h).
Vec3 BssrdfModel::radiance_ambient(const ShadingPoint& s, const Vec3& E_front, const Vec3& E_back) const noexcept {
  return ambient_of(*this, s, E_front, E_back);
}

void BssrdfModel::radiance_ambient(const ShadingBatch& b, Vec3View E_front, Vec3View E_back,
                                   Vec3OutView out) const noexcept {
  for_each_point_ambient(*this, b, E_front, E_back, out);
}

OssModel::OssModel(const Material& m) {
  validate(m);
  ward_ = ward_params(m);
  shading_ = oss_shading(m);
  f_d_ = oss::f_d(oss_layer(m));
  sigma_tr_ = sigma_tr_of(m.sigma_a, m.sigma_s);
  mm_per_unit_ = m.mm_per_unit;
}

Vec3 OssModel::radiance(const ShadingPoint& s, const PointLight& light) const noexcept {
  const OssExact kernel{{ward_, shading_, f_d_, sigma_tr_, mm_per_unit_}};
  return exact_radiance(s, light, kernel, kernel.split());
}

void OssModel::radiance(const ShadingBatch& b, const PointLight& light, Vec3OutView out) const noexcept {
  const OssExact kernel{{ward_, shading_, f_d_, sigma_tr_, mm_per_unit_}};
  for_each_block(b, light, out, kernel.block, kernel, kernel.split());
}

void OssModel::lit_factors(const ShadingPoint& s, Vec3& diffuse, Vec3& translucent) const noexcept {
  diffuse = f_d_ * (shading_.rho_d * kInvPi);
  translucent =
      f_d_ * (20.0 * shading_.rho_ts * kInvPi) * thickness_transmittance_lanes(sigma_tr_, s.thickness * mm_per_unit_);
}

Vec3 OssModel::radiance_lit(const ShadingPoint& s, const SceneLights& lights) const noexcept {
  const TangentFrame tb = make_tangent_frame(safe_normalize(s.N, Vec3(0.0, 0.0, 1.0)), s.T);
  Vec3 diffuse, translucent;
  lit_factors(s, diffuse, translucent);
  return light_loop(s, lights, [&](const Vec3& N, const Vec3& V, const Vec3& L, double NoL) {
    if (NoL <= 0.0) return -NoL * translucent;
    return NoL * (diffuse + shading_.f_s * f_ward(ward_, N, tb, L, V));
  });
}

void OssModel::radiance_lit(const ShadingBatch& b, const SceneLights& lights, Vec3OutView out) const noexcept {
  for_each_point_lit(*this, b, lights, out);
}

// The ambient entry: radiance_lit's diffuse terms, f_d rho_d / pi NoL+ and
// f_d 20 rho_ts / pi exp(-sigma_tr t_mm) (-NoL)+, with the cosine-weighted
// light replaced by E_front and E_back; no Ward lobe (oss/models.h).
Vec3 OssModel::radiance_ambient(const ShadingPoint& s, const Vec3& E_front, const Vec3& E_back) const noexcept {
  return ambient_of(*this, s, E_front, E_back);
}

void OssModel::radiance_ambient(const ShadingBatch& b, Vec3View E_front, Vec3View E_back,
                                Vec3OutView out) const noexcept {
  for_each_point_ambient(*this, b, E_front, E_back, out);
}

void validate_extinction(const Material& m) { require_extinction(m); }

}  // namespace oss
