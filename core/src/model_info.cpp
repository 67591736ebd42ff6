// The model registry's rows (oss/model_info.h).
#include "oss/model_info.h"

#include <string>

namespace oss {
namespace {
// The one light loop of the scene-lit mode, last in every model's scene-lit
// files (glsl/shaders/node_lit_loop.glsl).
constexpr std::string_view kLightLoop = "node_lit_loop.glsl";
}  // namespace

const std::vector<ModelInfo>& model_table() {
  static const std::vector<ModelInfo> table = {
      {Model::brdf, "brdf", "BRDF", "Ward specular + Lambert with the dipole's total diffuse reflectance",
       /*thickness_exact=*/false, /*thickness_scene=*/false, /*texture_input=*/true, /*menu_position=*/2,
       /*free_scene=*/{"rho_s", "alpha", "texture_scale"}, /*free_exact=*/{"rho_s", "alpha", "texture_scale"},
       /*glsl_exact=*/{"common.glsl", "ward.glsl", "light.glsl", "node_brdf.glsl"},
       /*glsl_scene=*/{"common.glsl", "ward.glsl", "scene_light.glsl", "node_brdf_lit.glsl", kLightLoop}},
      {Model::bssrdf, "bssrdf", "Scaled BSSRDF", "Jensen 2001 dipole with the scaled light distance",
       /*thickness_exact=*/false, /*thickness_scene=*/true, /*texture_input=*/false, /*menu_position=*/1,
       /*free_scene=*/{"mm_per_unit", "gain"}, /*free_exact=*/{"k", "gain"},
       /*glsl_exact=*/{"common.glsl", "dipole.glsl", "light.glsl", "node_bssrdf.glsl"},
       /*glsl_scene=*/{"common.glsl", "dipole.glsl", "scene_light.glsl", "node_bssrdf_lit.glsl", kLightLoop}},
      {Model::oss, "oss", "OSS", "The paper's subsurface model (eqs. 5 and 6)",
       /*thickness_exact=*/true, /*thickness_scene=*/true, /*texture_input=*/false, /*menu_position=*/0,
       /*free_scene=*/{"rho_d", "rho_ts", "rho_s", "f_s", "d", "alpha_x", "alpha_y"},
       /*free_exact=*/{"rho_d", "rho_ts", "rho_s", "f_s", "d", "alpha_x", "alpha_y"},
       /*glsl_exact=*/{"common.glsl", "ward.glsl", "oss.glsl", "light.glsl", "node_oss.glsl"},
       /*glsl_scene=*/{"common.glsl", "ward.glsl", "oss.glsl", "scene_light.glsl", "node_oss_lit.glsl", kLightLoop}},
  };
  return table;
}

const ModelInfo& model_info(Model m) noexcept { return model_table()[static_cast<std::size_t>(m)]; }

std::string model_names_text() {
  std::string out;
  for (const ModelInfo& row : model_table()) out += (out.empty() ? "" : ", ") + std::string(row.name);
  return out;
}

}  // namespace oss
