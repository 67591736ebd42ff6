// The OSS model (oss/models.h): paper eqs. (5) and (6), its exact mode
// through OssBlock (kernels.h) and its split (OssExact).
#include "kernels.h"
#include "oss/model_info.h"

namespace oss {
namespace {

using namespace models_detail;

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

}  // namespace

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

OSS_MODEL_BATCH_ENTRY_POINTS(OssModel)

// The ambient entry: radiance_lit's diffuse terms, f_d rho_d / pi NoL+ and
// f_d 20 rho_ts / pi exp(-sigma_tr t_mm) (-NoL)+, with the cosine-weighted
// light replaced by E_front and E_back; no Ward lobe (oss/models.h).
Vec3 OssModel::radiance_ambient(const ShadingPoint& s, const Vec3& E_front, const Vec3& E_back) const noexcept {
  return ambient_of(*this, s, E_front, E_back);
}

std::vector<DerivedConstant> OssModel::shader_constants(Mode) const {
  return {{"f_d", 3, f_d_, "", "subsurface colour f_d (paper eq. 5, reading A)"},
          {"sigma_tr", 3, sigma_tr_, "mm^-1",
           "thickness attenuation sqrt(3 sigma_a sigma_t') (core thickness_transmittance)"}};
}

// The registry's row (oss/model_info.h).
const ModelInfo& OssModel::info() {
  static const ModelInfo row{
      Model::oss,
      "oss",
      "OSS",
      "The paper's subsurface model (eqs. 5 and 6)",
      /*thickness_exact=*/true,
      /*thickness_scene=*/true,
      /*texture_input=*/false,
      /*menu_position=*/0,
      /*free_scene=*/{"rho_d", "rho_ts", "rho_s", "f_s", "d", "alpha_x", "alpha_y"},
      /*free_exact=*/{"rho_d", "rho_ts", "rho_s", "f_s", "d", "alpha_x", "alpha_y"},
      /*glsl_exact=*/{"common.glsl", "ward.glsl", "oss.glsl", "light.glsl", "node_oss.glsl"},
      /*glsl_scene=*/{"common.glsl", "ward.glsl", "oss.glsl", "scene_light.glsl", "node_oss_lit.glsl", kLightLoopGlsl},
      // dL_min and L_all belong to eq. (6)'s one key light, which the scene-lit mode replaces.
      /*reads_exact=*/
      {"sigma_a", "sigma_s", "eta_t", "eta_b", "g", "d", "alpha_x", "alpha_y", "rho_s", "ward_variant", "rho_d",
       "rho_ts", "f_s", "dL_min", "L_all", "mm_per_unit"},
      /*reads_scene=*/
      {"sigma_a", "sigma_s", "eta_t", "eta_b", "g", "d", "alpha_x", "alpha_y", "rho_s", "ward_variant", "rho_d",
       "rho_ts", "f_s", "mm_per_unit"}};
  return row;
}

}  // namespace oss
