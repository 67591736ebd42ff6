// The three reflectance models (see oss/models.h). The scalar and the batch
// entry points share one inline kernel per model, so the batch loops inline it.
#include "oss/models.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace oss {
namespace {

// The dipole divides by sigma_t' = sigma_a + sigma_s; each parameter may be 0
// on its own (Spectralon has sigma_a = 0) but not both in one channel.
void require_extinction(const Material& m) {
  static const char* kChannel[] = {"R", "G", "B"};
  for (int c = 0; c < 3; ++c)
    if (!(m.sigma_a[c] + m.sigma_s[c] > 0.0))
      throw std::invalid_argument(
          std::string("parameters 'sigma_a' + 'sigma_s' must be > 0 in every channel for the "
                      "dipole (channel ") +
          kChannel[c] + " is 0): expected sigma_a + sigma_s > 0 (mm^-1)");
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
  const double r = k * g.dist;  // the scaled distance, mm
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
  const double dL = g.dist * (mm_per_unit * 1e-3);  // metres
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

template <class Kernel>
void for_each_point(const ShadingBatch& b, Vec3OutView out, Kernel&& kernel) noexcept {
  for (std::size_t i = 0; i < b.n; ++i) out.set(i, kernel(b[i]));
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
  return brdf_kernel(ward_, albedo_, s, light);
}

void BrdfModel::radiance(const ShadingBatch& b, const PointLight& light,
                         Vec3OutView out) const noexcept {
  for_each_point(b, out, [&](const ShadingPoint& s) { return brdf_kernel(ward_, albedo_, s, light); });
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
  R_d_0_ = R_d(dipole_, 0.0);
  k_ = m.k;
  mm_per_unit_ = m.mm_per_unit;
  fresnel_ = m.fresnel;
}

Vec3 BssrdfModel::radiance(const ShadingPoint& s, const PointLight& light) const noexcept {
  return bssrdf_kernel(dipole_, k_, fresnel_, s, light);
}

void BssrdfModel::radiance(const ShadingBatch& b, const PointLight& light,
                           Vec3OutView out) const noexcept {
  for_each_point(b, out, [&](const ShadingPoint& s) {
    return bssrdf_kernel(dipole_, k_, fresnel_, s, light);
  });
}

Vec3 BssrdfModel::radiance_lit(const ShadingPoint& s, const SceneLights& lights) const noexcept {
  const Vec3 N = safe_normalize(s.N, Vec3(0.0, 0.0, 1.0));
  const double NoV = glm::dot(N, safe_normalize(s.V, N));
  // Per point: the view-side Fresnel and the light-side mean 1 - Fdr.
  const Vec3 front = (1.0 - dipole_.Fdr) * fresnel_transmittance(NoV, dipole_.eta, fresnel_) *
                     R_d_total_ * kInvPi;
  // R_d(0) > 0 wherever sigma_t' > 0 (checked at construction): d_r = z_r.
  const double t_mm = s.thickness > 0.0 ? s.thickness * mm_per_unit_ : 0.0;
  const Vec3 back = front * R_d(dipole_, t_mm) / R_d_0_;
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
  return oss_kernel(ward_, shading_, f_d_, sigma_tr_, mm_per_unit_, s, light);
}

void OssModel::radiance(const ShadingBatch& b, const PointLight& light,
                        Vec3OutView out) const noexcept {
  for_each_point(b, out, [&](const ShadingPoint& s) {
    return oss_kernel(ward_, shading_, f_d_, sigma_tr_, mm_per_unit_, s, light);
  });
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

}  // namespace oss
