// The BRDF model (oss/models.h): Ward's lobe and a Lambert term of the
// dipole's total diffuse reflectance, through OssBlock's BRDF form (kernels.h).
#include "kernels.h"
#include "oss/model_info.h"

namespace oss {

using namespace models_detail;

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

OSS_MODEL_BATCH_ENTRY_POINTS(BrdfModel)

// The ambient entry: radiance_lit's Lambert term albedo / pi NoL+ with NoL+ E
// -> E_front; no far side, no Ward lobe (oss/models.h).
Vec3 BrdfModel::radiance_ambient(const ShadingPoint&, const Vec3& E_front, const Vec3&) const noexcept {
  return ambient_sum(albedo_ * kInvPi, Vec3(0.0), E_front, Vec3(0.0));
}

std::vector<DerivedConstant> BrdfModel::shader_constants(Mode) const {
  return {{"albedo", 3, albedo_, "", "Lambert albedo R_d(alpha') * texture_color (Jensen 2001, eq. 6)"}};
}

// The registry's row (oss/model_info.h).
const ModelInfo& BrdfModel::info() {
  static const ModelInfo row{
      Model::brdf,
      "brdf",
      "BRDF",
      "Ward specular + Lambert with the dipole's total diffuse reflectance",
      /*thickness_exact=*/false,
      /*thickness_scene=*/false,
      /*texture_input=*/true,
      /*menu_position=*/2,
      /*free_scene=*/{"rho_s", "alpha", "texture_scale"},
      /*free_exact=*/{"rho_s", "alpha", "texture_scale"},
      /*glsl_exact=*/{"common.glsl", "ward.glsl", "light.glsl", "node_brdf.glsl"},
      /*glsl_scene=*/{"common.glsl", "ward.glsl", "scene_light.glsl", "node_brdf_lit.glsl", kLightLoopGlsl},
      /*reads_exact=*/{"sigma_a", "sigma_s", "eta", "alpha_x", "alpha_y", "rho_s", "ward_variant", "texture_color"},
      /*reads_scene=*/{"sigma_a", "sigma_s", "eta", "alpha_x", "alpha_y", "rho_s", "ward_variant", "texture_color"}};
  return row;
}

}  // namespace oss
