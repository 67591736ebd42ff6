// A shader library of many materials in one shader (generate_library(), see
// oss/glsl.h), and a named snippet (one material's copy of the model files,
// its names carrying its identifier), from the pieces of shader_parts.h.
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "library.h"
#include "ocio_transform.h"
#include "oss/glsl.h"
#include "oss/models.h"
#include "scene_lights.h"
#include "shader_parts.h"

namespace oss::glsl {
namespace parts {
namespace {

// ---- A shader library of many materials (generate_library) ----

// The switches of one material and the choices they are compared with.
SwitchValues switch_values(const Options& o) {
  SwitchValues v;
  for (Model m : kModels)
    for (Lighting l : {Lighting::exact, Lighting::scene}) {
      for (const auto& [macro, value] : shader_choices(m, l)) v.choices[macro] = value;
      for (const auto& [macro, value] : shader_switches(m, o.material, l)) v.names.insert(macro);
    }
  v.names.insert("OSS_WARD_ISOTROPIC");
  for (const auto& [macro, value] : shader_switches(o.model, o.material, lighting(o))) v.values[macro] = value;
  if (param_read(param_info("alpha_x"), o.model, mode_bit(lighting(o))))
    v.values["OSS_WARD_ISOTROPIC"] = ward_isotropic(o) ? 1 : 0;
  return v;
}

// Every name the shared part of a library declares or uses: the shared files'
// identifiers, the per-frame and light uniforms, main()'s selector.
const std::set<std::string>& shared_names() {
  static const std::set<std::string> kNames = [] {
    std::set<std::string> names = {
        "oss_model",          "oss_view_projection", "oss_normal_matrix",  "oss_camera_position",
        "oss_light_position", "oss_light_direction", "oss_light_distance", "oss_light_color",
        "oss_light_L",        "oss_light_count",     "oss_light_type",     "oss_light_power",
        "oss_light_spot",     "oss_light_shadow",    "oss_material",       "oss_frag_color",
        "OssFrame",           "OssLights",           "OssLibrary"};
    for (Model m : kModels)
      for (Lighting l : {Lighting::exact, Lighting::scene})
        for (std::string_view file : library_files(m, l))
          if (shared_file(file))
            for (const std::string& w : identifiers_of(library_code(file))) names.insert(w);
    return names;
  }();
  return kNames;
}

// One material of a library: its text (inputs and its copies of the model
// files) and every GLSL name it declares.
struct MaterialPart {
  std::string text;
  std::set<std::string> names;
  std::string node_function;
};

// `heading` names it in a comment (text safe in one); `binding` is the vk450
// uniform block's.
MaterialPart material_part(const Options& o, const std::string& id, const std::string& heading,
                           const std::string& binding, int* source) {
  MaterialPart part;
  const std::vector<ShaderInput> inputs = shader_inputs(o.model, o.material, o.uniforms && o.isotropic, lighting(o));
  const SwitchValues v = switch_values(o);
  std::string code;
  for (std::string_view file : library_files(o.model, lighting(o))) {
    if (shared_file(file)) continue;
    code += "#line 1 " + std::to_string((*source)++) + "  // " + std::string(file) + " for " + id + "\n";
    code += resolve_switches(model_file(o.model, file), v, file);
  }
  // oss_X -> oss_<id>_X, node_oss_X -> node_oss_X_<id>, for every name the
  // shared part does not own.
  std::map<std::string, std::string> rename;
  for (const std::string& w : identifiers_of(code)) {
    if (shared_names().count(w)) continue;
    if (w.compare(0, 9, "node_oss_") == 0)
      rename[w] = w + "_" + id;
    else if (w.compare(0, 4, "oss_") == 0)
      rename[w] = input_identifier(id, w.substr(4));
  }
  for (const auto& [from, to] : rename) part.names.insert(to);
  for (const auto& in : inputs) part.names.insert(input_identifier(id, in.name));
  part.names.insert(input_identifier(id, "alpha_y"));  // the --isotropic alias
  part.names.insert("OssMaterial_" + id);
  const bool thickness = uses_thickness(o);
  part.node_function = node_name(o, id, o.lights > 0 ? "_lit" : thickness ? "_thickness" : "");
  std::ostringstream s;
  s << "\n// ---- " << heading << " (model " << model_name(o.model) << (o.uniforms ? ", uniforms" : ", baked")
    << ") ----\n"
    << material_block(o, inputs, id, binding) << rename_identifiers(code, rename);
  part.text = s.str();
  return part;
}

// The options that the whole library shares, compared with the first material's.
void check_shared(const Options& first, const Options& o, std::size_t i) {
  auto differs = [&](const char* option) {
    throw std::invalid_argument(std::string(option) + " differs between material 1 ('" + sanitize_comment(first.name) +
                                "') and material " + std::to_string(i + 1) + " ('" + sanitize_comment(o.name) +
                                "'): a shader library has one " + option);
  };
  if (o.target != first.target) differs("target");
  if (o.precision != first.precision) differs("precision");
  if (o.lights != first.lights) differs("lights");
  if (o.lights == 0 && o.light != first.light) differs("light");
  if (o.thickness != first.thickness) differs("thickness");
  if (o.snippet != first.snippet) differs("snippet");
  const bool ocio_equal = o.ocio.has_value() == first.ocio.has_value() &&
                          (!o.ocio || (o.ocio->config_path == first.ocio->config_path &&
                                       o.ocio->view == first.ocio->view && o.ocio->display == first.ocio->display));
  if (!ocio_equal) differs("ocio");
}

std::string library_header(const Options& o, const std::vector<LibraryMaterial>& materials, const char* stage) {
  std::ostringstream s;
  s << "// Generated by oss-glsl (OSS Material): " << stage << ", a library of " << materials.size()
    << " materials, target " << target_name(o.target) << ", "
    << (o.lights > 0 ? "scene-lit, up to " + std::to_string(o.lights) + " lights"
                     : std::string(light_name(o.light)) + " light")
    << ", " << precision_name(o.precision) << ".\n";
  for (const auto& m : materials)
    s << "//   oss_material " << m.index << ": " << m.node_function << "  (" << sanitize_comment(m.name) << ")\n";
  s << "// Models: Lee, Kim, Chin 2014 (doi:10.1155/2014/846964); Ward 1992; Jensen et al. 2001.\n";
  return s.str();
}

std::string library_main(const Options& shared, const std::vector<Options>& opts,
                         const std::vector<LibraryMaterial>& materials, bool thickness,
                         const std::string& ocio_function) {
  const Target t = shared.target;
  std::ostringstream s;
  if (t == Target::vk450)
    s << "layout(std140, set = 0, binding = 3) uniform OssLibrary {\n  int oss_material;  // the material to "
         "shade\n};\n";
  else
    s << "uniform int oss_material;  // the material to shade (the header's list)\n";
  const std::string color = fragment_interface(s, t, thickness);
  s << "void main() {\n  vec3 radiance = vec3(0.0);  // an oss_material out of range: black\n";
  for (std::size_t i = 0; i < materials.size(); ++i) {
    const bool own = uses_thickness(opts[i]);
    s << "  " << (i == 0 ? "if" : "else if") << " (oss_material == " << materials[i].index << ") "
      << materials[i].node_function << kNodeGeometry;
    if (shared.lights > 0)
      s << (own ? "v_thickness" : "0.0") << ", radiance);\n";
    else
      s << (own ? "v_thickness, " : "") << key_light_arguments(shared.light)
        << ", oss_light_color, oss_light_L, radiance);\n";
  }
  write_color(s, color, ocio_function);
  return s.str();
}

}  // namespace

// A named snippet: the shared files as they are and the material's own copy
// of the model files, its switches resolved and all its names carrying its
// identifier (a library's material, material_part), so that the snippets of
// materials with different Ward variants, isotropy or L_all share one shader.
// (An unnamed snippet keeps the switches as macros: it is one material's.)
Shader named_snippet(const Options& o, const std::string& id) {
  int source = 3;  // #line source numbers: 1 common.glsl, 2 light.glsl or scene_light.glsl
  const MaterialPart part = material_part(o, id, "material " + id, "set = 0, binding = 1", &source);
  for (const std::string& name : part.names)
    if (shared_names().count(name))
      throw std::invalid_argument("--name '" + sanitize_comment(o.name) + "' gives the GLSL name '" + name +
                                  "', which the shared library declares: choose another name");
  const char* light_file = o.lights > 0 ? "scene_light.glsl" : "light.glsl";
  std::ostringstream f;
  f << header(o, "snippet") << snippet_guards(o, id) << prelude_common(o);
  if (o.lights > 0) f << scene_light_uniforms(o);  // the lit node functions read them
  f << "#line 1 1  // common.glsl\n"
    << library_file("common.glsl") << "#line 1 2  // " << light_file << "\n"
    << library_file(light_file) << part.text << "#line 1 " << source << "  // generated\n";
  Shader out;
  out.fragment = f.str();
  out.node_function = part.node_function;
  return out;
}

}  // namespace parts

Library generate_library(const std::vector<Options>& opts, OnClash on_clash) {
  using namespace parts;
  if (opts.empty()) throw std::invalid_argument("a shader library needs at least one material");
  const Options& first = opts[0];
  parts::check_lights(first.lights);
  Library out;
  std::map<std::string, std::size_t> owner;  // every per-material name -> its material
  std::vector<MaterialPart> parts;
  int source = 3;  // #line source numbers: 1 common.glsl, 2 light.glsl or scene_light.glsl
  bool thickness = false;
  for (std::size_t i = 0; i < opts.size(); ++i) {
    const Options& o = opts[i];
    check_shared(first, o, i);
    auto what = [&](std::size_t k) {
      return "material " + std::to_string(k + 1) + " ('" + sanitize_comment(opts[k].name) + "')";
    };
    if (o.isotropic && o.material.alpha_x != o.material.alpha_y)
      throw std::invalid_argument(
          what(i) + ": --isotropic needs alpha_x == alpha_y (got alpha_x = " + std::to_string(o.material.alpha_x) +
          ", alpha_y = " + std::to_string(o.material.alpha_y) + ")");
    const std::string base = sanitize_identifier(o.name);
    std::string id = base;
    for (int n = 2;; ++n) {
      int probe = source;
      const std::string heading = "Material " + std::to_string(i) + ": " +
                                  sanitize_comment(o.name.empty() ? "(unnamed)" : o.name) + " -> " + id;
      MaterialPart part = material_part(o, id, heading, "set = 1, binding = " + std::to_string(i), &probe);
      std::string clash;
      for (const std::string& name : part.names)
        if (owner.count(name) || shared_names().count(name)) {
          clash = name;
          break;
        }
      if (clash.empty()) {
        source = probe;
        for (const std::string& name : part.names) owner[name] = i;
        parts.push_back(std::move(part));
        break;
      }
      if (on_clash == OnClash::refuse) {
        const auto it = owner.find(clash);
        throw std::invalid_argument(
            (it == owner.end() ? what(i) + " and the shared library" : what(it->second) + " and " + what(i)) +
            " both give the GLSL name '" + clash + "' ('" + sanitize_comment(o.name) + "' becomes the identifier '" +
            id + "'): rename one, or let the generator number them (no --refuse-clashes)");
      }
      const std::string suffix = "_" + std::to_string(n);
      id = base.substr(0, 48 - suffix.size()) + suffix;
    }
    out.materials.push_back({o.name, id, o.model, parts.back().node_function, static_cast<int>(i)});
    thickness = thickness || uses_thickness(o);
  }
  const OcioShader ocio = ocio_transform(first);
  out.textures = ocio.textures;
  std::ostringstream f;
  if (!first.snippet) f << version_line(first.target);
  f << library_header(first, out.materials, first.snippet ? "snippet" : "fragment shader");
  if (is_es(first.target) && !first.snippet) {
    f << "precision " << precision_name(first.precision) << " float;\n";
    // ES 1.00's fragment ints default to mediump (ES 1.00 section 4.5.3), and
    // Mesa 22.3's llvmpipe then computes the float math that the branches on
    // oss_material and oss_light_count select in fp16 (measured: highp
    // outputs quantised to 4.9e-4 relative). The library's ints are highp where
    // the device has highp.
    f << "#ifdef GL_FRAGMENT_PRECISION_HIGH\nprecision highp int;\n#endif\n";
  }
  f << sampler_precisions(first, ocio);
  f << prelude_common(first);
  if (first.lights > 0) f << scene_light_uniforms(first);
  f << "#line 1 1  // common.glsl\n" << library_file("common.glsl");
  f << "#line 1 2  // " << (first.lights > 0 ? "scene_light.glsl" : "light.glsl") << "\n"
    << library_file(first.lights > 0 ? "scene_light.glsl" : "light.glsl");
  for (const MaterialPart& part : parts) f << part.text;
  f << "#line 1 " << source << "  // generated\n";
  out.reads_thickness = !first.snippet && thickness;
  if (!first.snippet) {
    // The vertex shader of a material that reads the thickness, if any does.
    Options vertex = first;
    for (const Options& o : opts)
      if (uses_thickness(o)) vertex.model = o.model;
    f << frame_uniforms(first, false);
    if (first.ocio) f << ocio.text;
    f << library_main(first, opts, out.materials, thickness, ocio.function);
    out.vertex = vertex_shader(vertex, library_header(first, out.materials, "vertex shader"));
  }
  out.fragment = f.str();
  return out;
}

}  // namespace oss::glsl
