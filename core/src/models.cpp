// The three reflectance models (see oss/models.h). The scalar and the batch
// entry points share one inline kernel per model, so the batch loops inline it.
#include "oss/models.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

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
// and distance.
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

inline Vec3 brdf_kernel(const WardParams& ward, const Vec3& albedo, const ShadingPoint& s,
                        const PointLight& light) noexcept {
  const Geometry g = geometry(s, light);
  const double NoL = glm::dot(g.N, g.L);
  if (NoL <= 0.0) return Vec3(0.0);  // both terms carry the cosine NoL
  const double fw = f_ward(ward, g.N, make_tangent_frame(g.N, s.T), g.L, g.V);
  return light.color * (light.L * NoL) * (albedo * kInvPi + fw);
}

inline Vec3 bssrdf_kernel(const DipoleConstants& c, double k, FresnelMode mode,
                          const ShadingPoint& s, const PointLight& light) noexcept {
  const Geometry g = geometry(s, light);
  // The scaled distance, mm; k = 0 gives r = 0 also for a light at infinity.
  const double r = k > 0.0 ? k * g.dist : 0.0;
  const double cos_i = std::abs(glm::dot(g.N, g.L));
  return light.color * light.L * S_d(c, r, cos_i, glm::dot(g.N, g.V), mode);
}

inline Vec3 oss_kernel(const WardParams& ward, const OssShading& sh, const Vec3& fd,
                       const Vec3& sigma_tr, double mm_per_unit, const ShadingPoint& s,
                       const PointLight& light) noexcept {
  const Geometry g = geometry(s, light);
  const double NoL = glm::dot(g.N, g.L);
  // f_ward is 0 for NoL <= 0 already; skipping the frame there saves work.
  const double fw = NoL > 0.0 ? f_ward(ward, g.N, make_tangent_frame(g.N, s.T), g.L, g.V) : 0.0;
  // Metres; multiplied in this order so that a tiny mm_per_unit times an
  // infinite distance stays infinite (mm_per_unit * 1e-3 may underflow to 0).
  const double dL = (g.dist * mm_per_unit) * 1e-3;
  return oss_radiance(fd, sh, NoL, dL, fw, light.color, light.L,
                      thickness_transmittance(sigma_tr, s.thickness * mm_per_unit));
}

// The scene-lit loop: sum over the usable lights of visibility * E * f(L),
// where f(N, V, L, NoL) is a model's per-light shading function.
template <class PerLight>
Vec3 light_loop(const ShadingPoint& s, const SceneLights& lights, PerLight&& f) noexcept {
  const Vec3 N = safe_normalize(s.N, Vec3(0.0, 0.0, 1.0));
  const Vec3 V = safe_normalize(s.V, N);
  Vec3 sum(0.0);
  for (std::size_t j = 0; j < lights.count; ++j) {
    const Light& light = lights.lights[j];
    if (!light_usable(light)) continue;  // what light_problem() rejects is skipped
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
  WardParams ward;  // copies, not references: kept in registers over a batch
  OssShading shading;
  Vec3 fd;
  Vec3 sigma_tr;
  double mm_per_unit;

  Vec3 operator()(const ShadingPoint& s, const PointLight& light) const noexcept {
    return oss_kernel(ward, shading, fd, sigma_tr, mm_per_unit, s, light);
  }
  auto split() const noexcept {
    return [this](const ShadingPoint& s, const PointLight& white) {
      PointLight one = white;
      one.L = 1.0;
      OssShading diffuse = shading, specular = shading;
      diffuse.f_s = Vec3(0.0);
      diffuse.L_all = specular.L_all = false;
      specular.rho_d = specular.rho_ts = 0.0;
      const Vec3 d = glm::min(oss_kernel(ward, diffuse, fd, sigma_tr, mm_per_unit, s, one), Vec3(kMax));
      const Vec3 f = glm::min(oss_kernel(ward, specular, fd, sigma_tr, mm_per_unit, s, one), Vec3(kMax));
      return glm::min(d * (shading.L_all ? white.L : 1.0), Vec3(kMax)) + glm::min(f * white.L, Vec3(kMax));
    };
  }
};

template <class Kernel, class Split>
Vec3 exact_radiance(const ShadingPoint& s, const PointLight& light, const Kernel& kernel,
                    const Split& split) noexcept {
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
  for (std::size_t i = 0; i < b.n; ++i) {
    SceneLights row = lights;
    if (lights.visibility) row.visibility = lights.visibility + i * lights.count;
    out.set(i, model.radiance_lit(b[i], row));
  }
}

}  // namespace

WardParams ward_params(const Material& m) noexcept {
  return {m.alpha_x, m.alpha_y, m.rho_s, m.ward_variant};
}

DipoleParams dipole_params(const Material& m) noexcept { return {m.sigma_a, m.sigma_s, m.eta}; }

OssLayer oss_layer(const Material& m) noexcept {
  return {m.sigma_a, m.sigma_s, m.g, m.d, m.eta_t, m.eta_b};
}

OssShading oss_shading(const Material& m) noexcept {
  return {m.rho_d, m.rho_ts, m.f_s, m.dL_min, m.L_all};
}

BrdfModel::BrdfModel(const Material& m) {
  validate(m);
  require_extinction(m);
  ward_ = ward_params(m);
  albedo_ = R_d_total(DipoleConstants::from(dipole_params(m))) * m.texture_color;
}

Vec3 BrdfModel::radiance(const ShadingPoint& s, const PointLight& light) const noexcept {
  const auto kernel = [&](const ShadingPoint& p, const PointLight& l) { return brdf_kernel(ward_, albedo_, p, l); };
  return exact_radiance(s, light, kernel, linear_in_L(kernel));
}

void BrdfModel::radiance(const ShadingBatch& b, const PointLight& light,
                         Vec3OutView out) const noexcept {
  const auto kernel = [&](const ShadingPoint& p, const PointLight& l) { return brdf_kernel(ward_, albedo_, p, l); };
  for_each_point(b, light, out, kernel, linear_in_L(kernel));
}

Vec3 BrdfModel::radiance_lit(const ShadingPoint& s, const SceneLights& lights) const noexcept {
  const TangentFrame tb = make_tangent_frame(safe_normalize(s.N, Vec3(0.0, 0.0, 1.0)), s.T);
  return light_loop(s, lights, [&](const Vec3& N, const Vec3& V, const Vec3& L, double NoL) {
    if (NoL <= 0.0) return Vec3(0.0);
    return NoL * (albedo_ * kInvPi + f_ward(ward_, N, tb, L, V));
  });
}

void BrdfModel::radiance_lit(const ShadingBatch& b, const SceneLights& lights,
                             Vec3OutView out) const noexcept {
  for_each_point_lit(*this, b, lights, out);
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

Vec3 BssrdfModel::radiance(const ShadingPoint& s, const PointLight& light) const noexcept {
  const auto kernel = [&](const ShadingPoint& p, const PointLight& l) {
    return bssrdf_kernel(dipole_, k_, fresnel_, p, l);
  };
  return exact_radiance(s, light, kernel, linear_in_L(kernel));
}

void BssrdfModel::radiance(const ShadingBatch& b, const PointLight& light,
                           Vec3OutView out) const noexcept {
  const auto kernel = [&](const ShadingPoint& p, const PointLight& l) {
    return bssrdf_kernel(dipole_, k_, fresnel_, p, l);
  };
  for_each_point(b, light, out, kernel, linear_in_L(kernel));
}

Vec3 BssrdfModel::radiance_lit(const ShadingPoint& s, const SceneLights& lights) const noexcept {
  const Vec3 N = safe_normalize(s.N, Vec3(0.0, 0.0, 1.0));
  const double NoV = glm::dot(N, safe_normalize(s.V, N));
  // Per point: the view-side Fresnel and the light-side mean 1 - Fdr.
  const Vec3 front = (1.0 - dipole_.Fdr) * fresnel_transmittance(NoV, dipole_.eta, fresnel_) *
                     R_d_total_ * kInvPi;
  const double t_mm = s.thickness > 0.0 ? s.thickness * mm_per_unit_ : 0.0;
  const Vec3 back = front * R_d_falloff(dipole_, t_mm);
  return light_loop(s, lights, [&](const Vec3&, const Vec3&, const Vec3&, double NoL) {
    return NoL > 0.0 ? NoL * front : -NoL * back;
  });
}

void BssrdfModel::radiance_lit(const ShadingBatch& b, const SceneLights& lights,
                               Vec3OutView out) const noexcept {
  for_each_point_lit(*this, b, lights, out);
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
  const OssExact kernel{ward_, shading_, f_d_, sigma_tr_, mm_per_unit_};
  return exact_radiance(s, light, kernel, kernel.split());
}

void OssModel::radiance(const ShadingBatch& b, const PointLight& light,
                        Vec3OutView out) const noexcept {
  const OssExact kernel{ward_, shading_, f_d_, sigma_tr_, mm_per_unit_};
  for_each_point(b, light, out, kernel, kernel.split());
}

Vec3 OssModel::radiance_lit(const ShadingPoint& s, const SceneLights& lights) const noexcept {
  const TangentFrame tb = make_tangent_frame(safe_normalize(s.N, Vec3(0.0, 0.0, 1.0)), s.T);
  const Vec3 diffuse = f_d_ * (shading_.rho_d * kInvPi);
  const Vec3 translucent = f_d_ * (20.0 * shading_.rho_ts * kInvPi) *
                           thickness_transmittance(sigma_tr_, s.thickness * mm_per_unit_);
  return light_loop(s, lights, [&](const Vec3& N, const Vec3& V, const Vec3& L, double NoL) {
    if (NoL <= 0.0) return -NoL * translucent;
    return NoL * (diffuse + shading_.f_s * f_ward(ward_, N, tb, L, V));
  });
}

void OssModel::radiance_lit(const ShadingBatch& b, const SceneLights& lights,
                            Vec3OutView out) const noexcept {
  for_each_point_lit(*this, b, lights, out);
}

void validate_extinction(const Material& m) { require_extinction(m); }

}  // namespace oss
