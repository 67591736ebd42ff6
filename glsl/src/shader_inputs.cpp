// The inputs each model's shader reads, derived from the core.
#include <cctype>
#include <stdexcept>

#include "library.h"
#include "oss/glsl.h"
#include "oss/model_info.h"
#include "oss/models.h"

namespace oss::glsl {
namespace {

// The table parameters a node function reads per pixel: the Float and Color
// rows of the model and mode whose uniform (oss_<name>) the library's code
// names (glsl/shaders/node_*.glsl and what they include), in table order. The
// rest reach the shader through the derived constants below, or as switches.
std::vector<std::string_view> pixel_params(Model m, Lighting l) {
  std::vector<std::string_view> out;
  for (const ParamInfo& p : param_table()) {
    if (!param_read(p, m, mode_bit(l))) continue;
    if (p.type != ParamType::Float && p.type != ParamType::Color) continue;
    if (library_reads(m, l, input_identifier("", p.name))) out.push_back(p.name);
  }
  return out;
}

// OSS_WARD_VARIANT from "ward_variant".
std::string macro_name(std::string_view name) {
  std::string macro = "OSS_";
  for (char c : name) macro += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return macro;
}

ShaderInput from_table(const Material& m, std::string_view name) {
  const ParamInfo& p = param_info(name);
  const ParamValue v = get_param(m, name);
  ShaderInput in{
      std::string(name), p.type == ParamType::Color ? 3 : 1, Vec3(0.0), std::string(p.unit), std::string(p.doc), false};
  in.value = in.components == 3 ? std::get<Vec3>(v) : Vec3(std::get<double>(v), 0.0, 0.0);
  return in;
}

ShaderInput derived(std::string name, const Vec3& v, std::string unit, std::string doc) {
  return {std::move(name), 3, v, std::move(unit), std::move(doc), true};
}

ShaderInput derived(std::string name, double v, std::string unit, std::string doc) {
  return {std::move(name), 1, Vec3(v, 0.0, 0.0), std::move(unit), std::move(doc), true};
}

}  // namespace

std::vector<ShaderInput> shader_inputs(Model model, const Material& m, bool isotropic, Lighting lighting) {
  const bool scene = lighting == Lighting::scene;
  std::vector<ShaderInput> out;
  switch (model) {
    case Model::brdf: {
      const BrdfModel b(m);  // validates
      out.push_back(
          derived("albedo", b.albedo(), "", "Lambert albedo R_d(alpha') * texture_color (Jensen 2001, eq. 6)"));
      break;
    }
    case Model::bssrdf: {
      const BssrdfModel b(m);
      const DipoleConstants& c = b.constants();
      out.push_back(derived("alpha", c.alpha, "", "reduced albedo alpha' = sigma_s'/sigma_t' (paper eq. 3)"));
      out.push_back(derived("sigma_tr", c.sigma_tr, "mm^-1",
                            "effective transport coefficient sqrt(3 sigma_a sigma_t') (paper eq. 3)"));
      out.push_back(derived("z_r", c.z_r, "mm", "real source depth 1/sigma_t' (paper eq. 4)"));
      out.push_back(derived("z_v", c.z_v, "mm", "virtual source height z_r + 4 A D (paper eq. 4)"));
      if (scene) {
        out.push_back(
            derived("Fdr_eta", c.Fdr, "", "diffuse Fresnel reflectance Fdr(eta) of the dipole (paper eq. 4)"));
        out.push_back(
            derived("R_d_total", R_d_total(c), "", "total diffuse reflectance R_d of the dipole (MODELS.md, Model 2)"));
        DipoleConstants unit = c;
        unit.alpha = Vec3(1.0);  // the falloff R_d(r)/R_d(0): alpha' cancels (core R_d_falloff)
        out.push_back(
            derived("R_d_0", R_d(unit, 0.0), "mm^-2", "dipole profile R_d(r = 0) for alpha' = 1 (paper eq. 3)"));
      }
      break;
    }
    case Model::oss: {
      const OssModel o(m);
      out.push_back(derived("f_d", o.f_d(), "", "subsurface colour f_d (paper eq. 5, reading A)"));
      out.push_back(derived("sigma_tr", o.sigma_tr(), "mm^-1",
                            "thickness attenuation sqrt(3 sigma_a sigma_t') (core thickness_transmittance)"));
      break;
    }
  }
  for (std::string_view name : pixel_params(model, lighting))
    if (!(isotropic && name == "alpha_y")) out.push_back(from_table(m, name));
  return out;
}

std::vector<std::pair<std::string, int>> shader_switches(Model model, const Material& m, Lighting lighting) {
  std::vector<std::pair<std::string, int>> out;
  for (const ParamInfo& p : param_table()) {
    if (!param_read(p, model, mode_bit(lighting))) continue;
    if (p.type != ParamType::Enum && p.type != ParamType::Bool) continue;
    const std::string macro = macro_name(p.name);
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

std::vector<std::pair<std::string, int>> shader_choices(Model model, Lighting lighting) {
  std::vector<std::pair<std::string, int>> out;
  for (const ParamInfo& p : param_table()) {
    if (!param_read(p, model, mode_bit(lighting)) || p.type != ParamType::Enum) continue;
    const auto choices = param_choices(p);
    for (std::size_t i = 0; i < choices.size(); ++i)
      out.emplace_back(macro_name(p.name) + "_" + macro_name(choices[i]).substr(4), static_cast<int>(i));
  }
  return out;
}

bool reads_thickness(Model model, Lighting lighting) noexcept { return model_info(model).reads_thickness(lighting); }

}  // namespace oss::glsl
