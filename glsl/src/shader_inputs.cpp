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
// names (glsl/shaders/<model>/node_*.glsl and what they include), in table
// order. The rest reach the shader through the model's derived constants
// (shader_constants, oss/models.h), or as switches.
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

}  // namespace

std::vector<ShaderInput> shader_inputs(Model model, const Material& m, bool isotropic, Lighting lighting) {
  std::vector<ShaderInput> out = visit_model(model, m, [&](const auto& built) {  // validates
    std::vector<ShaderInput> derived;
    for (const DerivedConstant& c : built.shader_constants(lighting))
      derived.push_back({std::string(c.name), c.components, c.value, std::string(c.unit), std::string(c.doc), true});
    return derived;
  });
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
