// The inputs each model's shader reads, derived from the core.
#include <cctype>
#include <stdexcept>

#include "oss/glsl.h"
#include "oss/models.h"

namespace oss::glsl {
namespace {

// The table parameters each node function reads per pixel (glsl/shaders/node_*.glsl).
std::vector<std::string_view> pixel_params(Model m) {
  switch (m) {
    case Model::brdf: return {"alpha_x", "alpha_y", "rho_s"};
    case Model::bssrdf: return {"eta", "k"};
    case Model::oss: break;
  }
  return {"alpha_x", "alpha_y", "rho_s", "rho_d", "rho_ts", "f_s", "dL_min"};
}

ShaderInput from_table(const Material& m, std::string_view name) {
  const ParamInfo& p = param_info(name);
  const ParamValue v = get_param(m, name);
  ShaderInput in{std::string(name), p.type == ParamType::Color ? 3 : 1, Vec3(0.0),
                 std::string(p.unit), std::string(p.doc), false};
  in.value = in.components == 3 ? std::get<Vec3>(v) : Vec3(std::get<double>(v), 0.0, 0.0);
  return in;
}

ShaderInput derived(std::string name, const Vec3& v, std::string unit, std::string doc) {
  return {std::move(name), 3, v, std::move(unit), std::move(doc), true};
}

}  // namespace

std::vector<ShaderInput> shader_inputs(Model model, const Material& m, bool isotropic) {
  std::vector<ShaderInput> out;
  switch (model) {
    case Model::brdf: {
      const BrdfModel b(m);  // validates
      out.push_back(derived("albedo", b.albedo(), "", "Lambert albedo R_d(alpha') * texture_color (Jensen 2001, eq. 6)"));
      break;
    }
    case Model::bssrdf: {
      const BssrdfModel b(m);
      const DipoleConstants& c = b.constants();
      out.push_back(derived("alpha", c.alpha, "", "reduced albedo alpha' = sigma_s'/sigma_t' (paper eq. 3)"));
      out.push_back(derived("sigma_tr", c.sigma_tr, "mm^-1", "effective transport coefficient sqrt(3 sigma_a sigma_t') (paper eq. 3)"));
      out.push_back(derived("z_r", c.z_r, "mm", "real source depth 1/sigma_t' (paper eq. 4)"));
      out.push_back(derived("z_v", c.z_v, "mm", "virtual source height z_r + 4 A D (paper eq. 4)"));
      break;
    }
    case Model::oss: {
      const OssModel o(m);
      out.push_back(derived("f_d", o.f_d(), "", "subsurface colour f_d (paper eq. 5, reading A)"));
      break;
    }
  }
  for (std::string_view name : pixel_params(model))
    if (!(isotropic && name == "alpha_y")) out.push_back(from_table(m, name));
  return out;
}

std::vector<std::pair<std::string, int>> shader_switches(Model model, const Material& m) {
  std::vector<std::pair<std::string, int>> out;
  for (const ParamInfo& p : param_table()) {
    if (!(p.models & model_bit(model))) continue;
    if (p.type != ParamType::Enum && p.type != ParamType::Bool) continue;
    std::string macro = "OSS_";
    for (char c : p.name) macro += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    const ParamValue v = get_param(m, p.name);
    int value = 0;
    if (p.type == ParamType::Bool) {
      value = std::get<double>(v) != 0.0;
    } else {
      const auto choices = param_choices(p);
      for (std::size_t i = 0; i < choices.size(); ++i)
        if (choices[i] == std::get<std::string>(v)) value = static_cast<int>(i);
    }
    out.emplace_back(macro, value);
  }
  return out;
}

}  // namespace oss::glsl
