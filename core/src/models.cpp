// The three reflectance models (see oss/models.h). The scalar and the batch
// entry points share one inline kernel per model, so the batch loops inline it.
#include "oss/models.h"

#include <cmath>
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
                       const ShadingPoint& s, const PointLight& light) noexcept {
  const Geometry g = geometry(s, light);
  const double NoL = glm::dot(g.N, g.L);
  // f_ward is 0 for NoL <= 0 already; skipping the frame there saves work.
  const double fw = NoL > 0.0 ? f_ward(ward, g.N, make_tangent_frame(g.N, s.T), g.L, g.V) : 0.0;
  return oss_radiance(fd, sh, NoL, g.dist, fw, light.color, light.L);
}

template <class Kernel>
void for_each_point(const ShadingBatch& b, Vec3OutView out, Kernel&& kernel) noexcept {
  for (std::size_t i = 0; i < b.n; ++i) {
    const ShadingPoint s{b.P[i], b.N[i], b.T[i], b.V[i]};
    out.set(i, kernel(s));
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

BssrdfModel::BssrdfModel(const Material& m) {
  validate(m);
  require_extinction(m);
  dipole_ = DipoleConstants::from(dipole_params(m));
  k_ = m.k;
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

OssModel::OssModel(const Material& m) {
  validate(m);
  ward_ = ward_params(m);
  shading_ = oss_shading(m);
  f_d_ = oss::f_d(oss_layer(m));
}

Vec3 OssModel::radiance(const ShadingPoint& s, const PointLight& light) const noexcept {
  return oss_kernel(ward_, shading_, f_d_, s, light);
}

void OssModel::radiance(const ShadingBatch& b, const PointLight& light,
                        Vec3OutView out) const noexcept {
  for_each_point(b, out, [&](const ShadingPoint& s) {
    return oss_kernel(ward_, shading_, f_d_, s, light);
  });
}

}  // namespace oss
