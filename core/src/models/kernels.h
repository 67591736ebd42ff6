// The models' shared kernels (internal to core/src/models/): the shading
// geometry, OSS's block (shared with the BRDF,
// which is its Ward lobe plus a Lambert term), the scene-lit light loop, the
// exact mode's light, and the batch and ambient loops. Each model's unit
// (brdf.cpp, bssrdf.cpp, oss.cpp) includes this one header, so that the
// scalar and the batch entry points of a model share one kernel and give the
// same bits: the BRDF's and the scene-lit forms are inline per-point
// kernels; the exact mode of the scaled BSSRDF and of OSS runs in blocks of
// points (BssrdfBlock in bssrdf.cpp, OssBlock here: structure of arrays,
// vectorised, the exponentials through libmvec: vector_exp.h), a scalar point being a
// block of one. Compiled with -fno-trapping-math (core/CMakeLists.txt).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "oss/models.h"
#include "vector_exp.h"

namespace oss::models_detail {

// The dipole divides by sigma_t' = sigma_a + sigma_s; each parameter may be 0
// on its own (Spectralon has sigma_a = 0), but their sum must reach
// kMinExtinction (oss/dipole.h) in every channel.
inline void require_extinction(const Material& m) {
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
// unconditionally and selected after: branch-free, so vectorised. Returns
// the length (the light's distance, for the direction toward it).
[[gnu::always_inline]] inline double unit_or(double& x, double& y, double& z, double fx, double fy,
                                             double fz) noexcept {
  const double l2 = dot3(x, y, z, x, y, z);
  const double l = std::sqrt(l2);
  const bool ok = l2 > 1e-300;
  const double qx = x / l, qy = y / l, qz = z / l;
  x = ok ? qx : fx, y = ok ? qy : fy, z = ok ? qz : fz;
  return l;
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

constexpr std::size_t kBlock = 64;  // points per block (a multiple of 8)

// A block's inputs hold one row per coordinate: P in rows 0-2, N in 3-5,
// then each block's own (V; OssBlock: T, V, thickness). put3: a vector's
// three rows of lane i.
[[gnu::always_inline]] inline void put3(double (*in)[kBlock], int row, std::size_t i, const Vec3& x) noexcept {
  in[row][i] = x.x, in[row + 1][i] = x.y, in[row + 2][i] = x.z;
}

// One point through a block (OssBlock, BssrdfBlock) at its width (the
// scalar entry points: the same values as in a batch); thickness: the
// point's, or null where the block reads none.
template <class Block>
Vec3 block_point(const Block& block, const ShadingPoint& s, const PointLight& light, const double* thickness) noexcept {
  const ShadingBatch one{1, {&s.P.x, 3, 1}, {&s.N.x, 3, 1}, {&s.T.x, 3, 1}, {&s.V.x, 3, 1}, thickness};
  alignas(32) double out[3][kBlock];
  double(*const rows)[kBlock] = out;  // run_lanes's arguments are const references
  run_lanes(Block::width(), block, one, 0, 1, light, rows);
  return {out[0][0], out[1][0], out[2][0]};
}

// geometry() for lane i of a block: N (fallback +z) and V (rows v to v + 2,
// fallback N) made unit, and L, the unit direction from P to the light at
// (lx, ly, lz), with its distance.
struct LaneGeometry {
  double nx, ny, nz, vx, vy, vz, Lx, Ly, Lz, dist;
};

[[gnu::always_inline]] inline LaneGeometry lane_geometry(double (*in)[kBlock], int v, std::size_t i, double lx,
                                                         double ly, double lz) noexcept {
  LaneGeometry g{in[3][i],     in[4][i],      in[5][i],      in[v][i],      in[v + 1][i],
                 in[v + 2][i], lx - in[0][i], ly - in[1][i], lz - in[2][i], 0.0};
  unit_or(g.nx, g.ny, g.nz, 0.0, 0.0, 1.0);
  unit_or(g.vx, g.vy, g.vz, g.nx, g.ny, g.nz);
  // A light at the shaded point has no direction; take the normal (NoL = 1).
  g.dist = unit_or(g.Lx, g.Ly, g.Lz, g.nx, g.ny, g.nz);
  return g;
}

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

  // The lanes that for_each_block runs it at (vector_exp.h).
  static int width() noexcept { return block_width(); }

  // The block's code for W lanes (run_lanes, vector_exp.h).
  template <int W>
  [[gnu::always_inline]] void lanes(const ShadingBatch& b, std::size_t begin, std::size_t m, const PointLight& light,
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

  template <WardVariant Variant, int W>
  [[gnu::always_inline]] void run(const ShadingBatch& b, std::size_t begin, std::size_t m, const PointLight& light,
                                  double (*out)[kBlock]) const noexcept {
    alignas(32) double in[13][kBlock];
    // Whole vectors: the lanes past m repeat the first point, and are dropped.
    const std::size_t me = (m + W - 1) / W * W;
    for (std::size_t i = 0; i < me; ++i) {
      const std::size_t j = begin + (i < m ? i : 0);
      put3(in, 0, i, b.P[j]), put3(in, 3, i, b.N[j]), put3(in, 6, i, b.T[j]), put3(in, 9, i, b.V[j]);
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
      const auto [nx, ny, nz, vx, vy, vz, Lx, Ly, Lz, dist] = lane_geometry(in, 9, i, lx, ly, lz);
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
    return block_point(*this, s, light, &s.thickness);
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
  double(*const rows)[kBlock] = v;  // run_lanes's arguments are const references
  for (std::size_t begin = 0; begin < b.n; begin += kBlock) {
    const std::size_t m = std::min(kBlock, b.n - begin);
    run_lanes(Block::width(), block, b, begin, m, light, rows);  // points [begin, begin + m): v[c][i]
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
}  // namespace oss::models_detail

// The batch entry points every model defines the same way, point by point
// from its scalar radiance_lit() and radiance_ambient() (oss/models.h):
// OSS_MODEL_BATCH_ENTRY_POINTS(OssModel) in the model's .cpp.
#define OSS_MODEL_BATCH_ENTRY_POINTS(Class)                                                                    \
  void Class::radiance_lit(const ShadingBatch& b, const SceneLights& lights, Vec3OutView out) const noexcept { \
    models_detail::for_each_point_lit(*this, b, lights, out);                                                  \
  }                                                                                                            \
  void Class::radiance_ambient(const ShadingBatch& b, Vec3View E_front, Vec3View E_back, Vec3OutView out)      \
      const noexcept {                                                                                         \
    models_detail::for_each_point_ambient(*this, b, E_front, E_back, out);                                     \
  }
