// Assembles the shader library into one material's shader for each target
// (generate(), see oss/glsl.h), from the pieces that shader_parts.h declares
// and generate_library() (generator_library.cpp) shares.
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "library.h"
#include "ocio_transform.h"
#include "oss/enum_names.h"
#include "oss/glsl.h"
#include "oss/models.h"
#include "scene_lights.h"
#include "shader_parts.h"

namespace oss::glsl {
namespace parts {

Lighting lighting(const Options& o) { return o.lights > 0 ? Lighting::scene : Lighting::exact; }

// Whether the forward pass reads the a_thickness attribute.
bool uses_thickness(const Options& o) { return o.thickness && reads_thickness(o.model, lighting(o)); }

// A float literal that round-trips the float32 value and is a GLSL float
// (never an int literal: "1" becomes "1.0").
// A value that float cannot hold (past 3.4e38) is refused: "inf" is no
// GLSL, and the core's ranges keep every input and constant inside float.
std::string float_literal(double v, std::string_view what = "a constant") {
  const float f = static_cast<float>(v);
  if (!std::isfinite(f))
    throw std::invalid_argument(std::string(what) + " = " + std::to_string(v) +
                                " does not fit a GLSL float (|x| <= 3.4e38)");
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(f));
  std::string s = buf;
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

std::string value_literal(const ShaderInput& in) {
  const std::string what = "shader input '" + in.name + "'";
  if (in.components == 1) return float_literal(in.value.x, what);
  return "vec3(" + float_literal(in.value.x, what) + ", " + float_literal(in.value.y, what) + ", " +
         float_literal(in.value.z, what) + ")";
}

std::string glsl_type(const ShaderInput& in) { return in.components == 1 ? "float" : "vec3"; }

// Replaces whole identifiers of `text` by the map (used to insert the
// material's identifier into its node function and inputs).
std::string rename_identifiers(std::string_view text, const std::map<std::string, std::string>& map) {
  if (map.empty()) return std::string(text);
  std::string out;
  out.reserve(text.size() + 64);
  auto is_start = [](char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; };
  auto is_part = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  for (std::size_t i = 0; i < text.size();) {
    if (is_start(text[i]) && (i == 0 || !is_part(text[i - 1]))) {
      std::size_t j = i;
      while (j < text.size() && is_part(text[j])) ++j;
      const std::string word(text.substr(i, j - i));
      const auto it = map.find(word);
      out += it == map.end() ? word : it->second;
      i = j;
    } else {
      out += text[i++];
    }
  }
  return out;
}

bool is_es(Target t) { return t == Target::gles100 || t == Target::gles300; }

constexpr EnumName<Target> kVersionLines[] = {{Target::gles100, "#version 100\n"},
                                              {Target::gles300, "#version 300 es\n"},
                                              {Target::glsl330, "#version 330 core\n"},
                                              {Target::vk450, "#version 450\n"}};

std::string version_line(Target t) { return std::string(name_in(kVersionLines, t)); }

// The defines every library file expects (see the "Expects" line atop each),
// but the material's switches (prelude below).
std::string prelude_common(const Options& o) {
  std::ostringstream s;
  if (is_es(o.target)) {
    // OSS_HIGHP: positions and distances keep full precision even in a
    // mediump shader, where the device has highp in fragment shaders.
    s << "#ifdef GL_FRAGMENT_PRECISION_HIGH\n#define OSS_HIGHP highp\n#define OSS_HIGHP_MIN_LEN2 1e-30\n"
      << "#else\n#define OSS_HIGHP mediump\n#define OSS_HIGHP_MIN_LEN2 1e-4\n#endif\n";
  } else {
    s << "#define OSS_HIGHP\n#define OSS_HIGHP_MIN_LEN2 1e-30\n";
  }
  if (o.precision == Precision::highp) {
    s << "#define OSS_MIN_LEN2 1e-30  // fp32: 1/sqrt stays finite above this\n"
      << "#define OSS_WARD_MIN_COS " << float_literal(kWardMinCos) << "  // the core's kWardMinCos\n"
      << "#define OSS_R_D_MAX_R 1e18  // mm: the dipole's r^2 stays below float's 3.4e38\n";
  } else {
    // README "Half precision": each bound keeps every fp16 intermediate of
    // the library's mediump paths (#ifdef OSS_MEDIUMP) at most 65504, and
    // the emulation in tests/glsl/mediump_emulation.h checks it.
    s << "// mediump (fp16: largest 65504, smallest normal 6.1e-5) bounds:\n"
      << "#define OSS_MEDIUMP 1\n"
      << "#define OSS_MEDIUMP_MAX 16384.0  // products are capped here (oss_mul_capped), 4x below 65504\n"
      << "#define OSS_MIN_LEN2 1e-4  // 1/sqrt(1e-4) = 100 is representable\n"
      << "#define OSS_MIN_LEN 1e-2  // the same, on the largest component (oss_safe_normalize's range reduction)\n"
      << "#define OSS_WARD_MIN_COS 1e-3  // 1/NoL, 1/NoV <= 1000 and 1/(h.n) <= 500 (ward.glsl takes them one at a "
         "time)\n"
      << "#define OSS_WARD_MIN_ALPHA 1e-2  // alpha_x alpha_y >= 1e-4: rho_s/(pi ax ay) <= 3183\n"
      << "#define OSS_WARD_MAX 16384.0  // the Ward peak, below 65504\n"
      << "#define OSS_EXP_ARG_MAX 17.0  // exp(-17) = 4e-8: below fp16's smallest subnormal, 0 anyway\n"
      << "#define OSS_INV_D_MAX 200.0  // 1/d^2 <= 40000 < 65504 (dipole depths below 0.005 mm)\n"
      << "#define OSS_R_D_MAX_R 200.0  // mm: r^2 <= 40000; R_d(200 mm) of the presets is below fp16's smallest "
         "subnormal\n"
      << "#define OSS_DL_LOW 0.025  // m: dL^2.5 >= 9.9e-5 stays a normal fp16 (20 rho_ts / dL^2.5 > 2000 there)\n"
      << "#define OSS_DL_HIGH 50.0  // m: dL^2.5 <= 17678 < 65504 (the term is below 1.2e-4 there)\n"
      << "#define OSS_TRANSLUCENCY_MAX 16384.0  // 20 rho_ts / dL^2.5, below 65504\n";
  }
  if (o.lights > 0)
    s << scene_light_defines(o);
  else
    s << "#define OSS_LIGHT_DIRECTIONAL " << (o.light == LightType::directional ? 1 : 0) << "\n";
  return s.str();
}

// Whether the Ward term goes without a tangent frame (ward.glsl): baked equal
// roughnesses always, uniform ones when asked for (one roughness uniform).
bool ward_isotropic(const Options& o) {
  return o.material.alpha_x == o.material.alpha_y && (!o.uniforms || o.isotropic);
}

std::string prelude(const Options& o) {
  std::ostringstream s;
  s << prelude_common(o);
  // Equal roughnesses need no tangent frame (ward.glsl): baked ones always,
  // uniform ones when asked for (one roughness uniform).
  if (param_read(param_info("alpha_x"), o.model, mode_bit(lighting(o)))) {
    s << "#define OSS_WARD_ISOTROPIC " << (ward_isotropic(o) ? 1 : 0) << "\n";
  }
  for (const auto& [macro, value] : shader_choices(o.model, lighting(o)))
    s << "#define " << macro << " " << value << "\n";
  for (const auto& [macro, value] : shader_switches(o.model, o.material, lighting(o)))
    s << "#define " << macro << " " << value << "\n";
  return s.str();
}

// With --isotropic uniforms there is one roughness uniform: alpha_y names
// alpha_x, in the models that read the roughness.
std::string one_roughness_alias(const Options& o, const std::string& id) {
  if (!(o.uniforms && o.isotropic) || !param_read(param_info("alpha_x"), o.model, mode_bit(lighting(o)))) return "";
  return "#define " + input_identifier(id, "alpha_y") + " " + input_identifier(id, "alpha_x") +
         "  // --isotropic: one roughness\n";
}

// A mediump shader's baked constants are fp16 (its default precision): one
// past 65504 would be inf, so it is refused (an f_d of 277,618 comes from
// sigma_s = 1e4 mm^-1 over d = 100 mm). Uniforms are the engine's to keep in
// range. The shader's own bounds keep every other intermediate in range
// (README "Half precision").
void check_fp16(const std::vector<ShaderInput>& inputs, const std::string& id) {
  constexpr double kHalfMax = 65504.0;
  for (const auto& in : inputs)
    for (int c = 0; c < in.components; ++c)
      if (!(std::abs(in.value[c]) <= kHalfMax)) {
        char value[40];
        std::snprintf(value, sizeof value, "%.6g", in.value[c]);
        throw std::invalid_argument("--precision mediump: the baked constant " + input_identifier(id, in.name) +
                                    (in.components == 3 ? std::string(".") + "rgb"[c] : std::string()) + " = " + value +
                                    " (" + in.doc +
                                    ") is past fp16's largest value 65504: export it "
                                    "--precision highp, with --uniforms (in range), or with values in range");
      }
}

// The material inputs: baked constants, plain uniforms, or (vk450) a block.
std::string material_block(const Options& o, const std::vector<ShaderInput>& inputs, const std::string& id,
                           const std::string& binding) {
  std::ostringstream s;
  s << "// Material inputs (" << (o.uniforms ? "uniforms" : "baked constants") << "):\n";
  if (o.uniforms && o.target == Target::vk450) {
    s << "layout(std140, " << binding << ") uniform OssMaterial" << (id.empty() ? "" : "_" + id) << " {\n";
    for (const auto& in : inputs)
      s << "  " << glsl_type(in) << " " << input_identifier(id, in.name) << ";  // " << in.doc << "\n";
    s << "};\n" << one_roughness_alias(o, id);
    return s.str();
  }
  if (!o.uniforms && o.precision == Precision::mediump) check_fp16(inputs, id);
  for (const auto& in : inputs) {
    if (o.uniforms)
      s << "uniform " << glsl_type(in) << " " << input_identifier(id, in.name) << ";";
    else
      s << "const " << glsl_type(in) << " " << input_identifier(id, in.name) << " = " << value_literal(in) << ";";
    s << "  // " << in.doc << (in.unit.empty() ? "" : ", " + in.unit) << "\n";
  }
  s << one_roughness_alias(o, id);
  return s.str();
}

std::string header(const Options& o, const char* stage) {
  std::ostringstream s;
  s << "// Generated by oss-glsl (OSS Material): " << stage << ", model " << model_name(o.model) << ", target "
    << target_name(o.target) << ", "
    << (o.lights > 0 ? "scene-lit, up to " + std::to_string(o.lights) + " lights"
                     : std::string(light_name(o.light)) + " light")
    << ", " << precision_name(o.precision) << (o.uniforms ? ", uniforms" : ", baked") << ".\n";
  if (!o.name.empty()) s << "// Material: " << sanitize_comment(o.name) << "\n";
  s << "// Models: Lee, Kim, Chin 2014 (doi:10.1155/2014/846964); Ward 1992; Jensen et al. 2001.\n";
  return s.str();
}

// The per-frame uniforms (transforms, camera, the exact mode's key light). In
// vk450, a std140 block. (The scene-lit mode's lights: scene_light_uniforms.)
std::string frame_uniforms(const Options& o, bool vertex) {
  const bool dir = o.light == LightType::directional;
  std::vector<std::pair<std::string, std::string>> u = {{"mat4", "oss_model"},
                                                        {"mat4", "oss_view_projection"},
                                                        {"mat3", "oss_normal_matrix"},
                                                        {"vec3", "oss_camera_position"}};
  if (o.lights == 0) {
    if (dir) {
      u.push_back({"vec3", "oss_light_direction"});
      u.push_back({"float", "oss_light_distance"});
    } else {
      u.push_back({"vec3", "oss_light_position"});
    }
    u.push_back({"vec3", "oss_light_color"});
    u.push_back({"float", "oss_light_L"});
  }
  std::ostringstream s;
  if (o.target == Target::vk450) {
    s << "layout(std140, set = 0, binding = 0) uniform OssFrame {\n";
    for (const auto& [type, name] : u) s << "  " << type << " " << name << ";\n";
    s << "};\n";
    return s.str();
  }
  for (const auto& [type, name] : u) {
    const bool needed = vertex ? name == "oss_model" || name == "oss_view_projection" || name == "oss_normal_matrix"
                               : !(name == "oss_model" || name == "oss_view_projection" || name == "oss_normal_matrix");
    if (!needed) continue;
    const bool position = name == "oss_camera_position" || name == "oss_light_position" || name == "oss_light_distance";
    s << "uniform " << (position && !vertex ? "OSS_HIGHP " : "") << type << " " << name << ";\n";
  }
  return s.str();
}

// Stage interface qualifiers per target.
std::string stage_in(Target t, bool vertex, int location) {
  switch (t) {
    case Target::gles100:
      return vertex ? "attribute" : "varying";
    case Target::vk450:
      return "layout(location = " + std::to_string(location) + ") in";
    default:
      return "in";
  }
}

std::string stage_out(Target t, int location) {
  switch (t) {
    case Target::gles100:
      return "varying";
    case Target::vk450:
      return "layout(location = " + std::to_string(location) + ") out";
    default:
      return "out";
  }
}

std::string vertex_shader(const Options& o, const std::string& head) {
  std::ostringstream s;
  s << version_line(o.target) << (head.empty() ? header(o, "vertex shader") : head);
  if (is_es(o.target)) s << "precision highp float;\n";
  s << frame_uniforms(o, true);
  const Target t = o.target;
  s << stage_in(t, true, 0) << " vec3 a_position;  // object space\n"
    << stage_in(t, true, 1) << " vec3 a_normal;\n"
    << stage_in(t, true, 2) << " vec4 a_tangent;  // xyz tangent; w (handedness) is not needed\n"
    << stage_in(t, true, 3) << " vec2 a_uv;\n";
  const bool thickness = uses_thickness(o);
  if (thickness)
    s << stage_in(t, true, 4) << " float a_thickness;  // scene units (the thickness bake); "
      << (t == Target::vk450 ? "bind one (0.0 everywhere: the paper's form)\n"
                             : "unbound: GL's generic attribute, 0 (the paper's form)\n");
  s << stage_out(t, 0) << " vec3 v_position;  // world space\n"
    << stage_out(t, 1) << " vec3 v_normal;\n"
    << stage_out(t, 2) << " vec3 v_tangent;\n"
    << stage_out(t, 3) << " vec2 v_uv;\n";
  if (thickness) s << stage_out(t, 4) << " float v_thickness;\n";
  s << "void main() {\n"
    << "  vec4 world = oss_model * vec4(a_position, 1.0);\n"
    << "  v_position = world.xyz;\n"
    << "  v_normal = oss_normal_matrix * a_normal;\n"
    << "  v_tangent = (oss_model * vec4(a_tangent.xyz, 0.0)).xyz;\n"
    << "  v_uv = a_uv;\n";
  if (thickness) s << "  v_thickness = a_thickness;\n";
  s << "  gl_Position = oss_view_projection * world;\n"
    << "}\n";
  return s.str();
}

// The node functions: node_oss_<model> (exact; OSS also node_oss_oss_thickness
// and its helper node_oss_oss_terms) and node_oss_<model>_lit (scene-lit, with
// its per-point node_oss_<model>_lit_point, per-light node_oss_<model>_light
// and ambient node_oss_<model>_ambient),
// each followed by "_<id>" for a named material. `kind` is "", "_terms",
// "_thickness", "_lit", "_lit_point", "_light" or "_ambient".
std::string node_name(const Options& o, const std::string& id, std::string_view kind) {
  return "node_oss_" + std::string(model_name(o.model)) + std::string(kind) + (id.empty() ? "" : "_" + id);
}

// The library and the node function, renamed for the material identifier.
std::string library(const Options& o, const std::string& id, std::string* node_function) {
  std::map<std::string, std::string> rename;
  if (!id.empty()) {
    for (std::string_view kind : {"", "_terms", "_thickness", "_lit", "_lit_point", "_light", "_ambient"})
      rename[node_name(o, "", kind)] = node_name(o, id, kind);
    // Every input name the node files use (alpha_y too when --isotropic aliases it).
    for (Lighting l : {Lighting::exact, Lighting::scene})
      for (const auto& in : shader_inputs(o.model, o.material, false, l))
        rename[input_identifier("", in.name)] = input_identifier(id, in.name);
  }
  *node_function = node_name(o, id, o.lights > 0 ? "_lit" : "");
  std::ostringstream s;
  int source = 1;
  for (std::string_view file : library_files(o.model, lighting(o))) {
    s << "#line 1 " << source++ << "  // " << file << "\n";
    const bool material_specific = file.substr(0, 5) == "node_";
    s << (material_specific ? rename_identifiers(model_file(o.model, file), rename) : model_file(o.model, file));
  }
  s << "#line 1 " << source << "  // generated\n";
  return s.str();
}

// The fragment shader's inputs (the vertex shader's outputs; v_thickness
// where `thickness`) and its colour output; returns the output's name
// (gles100 has no out variables: gl_FragColor).
std::string fragment_interface(std::ostream& s, Target t, bool thickness) {
  s << stage_in(t, false, 0) << " OSS_HIGHP vec3 v_position;\n"
    << stage_in(t, false, 1) << " vec3 v_normal;\n"
    << stage_in(t, false, 2) << " vec3 v_tangent;\n"
    << stage_in(t, false, 3) << " vec2 v_uv;\n";
  if (thickness) s << stage_in(t, false, 4) << " float v_thickness;  // scene units\n";
  if (t == Target::gles100) return "gl_FragColor";
  s << stage_out(t, 0) << " vec4 oss_frag_color;\n";
  return "oss_frag_color";
}

// A node function call's first arguments, up to the thickness: the
// interpolated geometry and the view vector.
const char* const kNodeGeometry = "(v_position, v_normal, v_tangent, oss_camera_position - v_position, ";

// The exact mode's key light as node function arguments.
const char* key_light_arguments(LightType light) {
  return light == LightType::directional ? "oss_light_direction, oss_light_distance" : "oss_light_position";
}

// The end of main(): the radiance to the colour output `color`, through the
// OCIO display/view function where there is one, and main()'s closing brace.
void write_color(std::ostream& s, const std::string& color, const std::string& ocio_function) {
  if (ocio_function.empty())
    s << "  " << color << " = vec4(radiance, 1.0);  // linear, scene-referred\n";
  else
    s << "  " << color << " = " << ocio_function << "(vec4(radiance, 1.0));  // OCIO display/view\n";
  s << "}\n";
}

std::string fragment_main(const Options& o, const std::string& id, const std::string& ocio_function) {
  std::ostringstream s;
  const bool thickness = uses_thickness(o);
  const std::string color = fragment_interface(s, o.target, thickness);
  s << "void main() {\n"
    << "  vec3 radiance;\n";
  if (o.lights > 0) {
    s << "  " << node_name(o, id, "_lit") << kNodeGeometry << (thickness ? "v_thickness" : "0.0") << ", radiance);\n";
  } else {
    // The exact OSS reads the thickness through node_oss_oss_thickness.
    s << "  " << node_name(o, id, thickness ? "_thickness" : "") << kNodeGeometry << (thickness ? "v_thickness, " : "")
      << key_light_arguments(o.light) << ", oss_light_color, oss_light_L, radiance);\n";
  }
  write_color(s, color, ocio_function);
  return s.str();
}

// lights: 0 (the exact mode) or 1..kMaxLights, else the one error of both generators.
void check_lights(int lights) {
  if (lights < 0 || lights > kMaxLights)
    throw std::invalid_argument("lights = " + std::to_string(lights) +
                                " is out of range: expected 0 (the exact "
                                "mode's one key light) or 1.." +
                                std::to_string(kMaxLights) + " (OSS_MAX_LIGHTS)");
}

// ---- Snippets (--snippet) ----

// Several snippets may share one shader (README: --name). Their shared part
// (prelude_common and the shared files, include-guarded) is the same text
// when they share the target, precision and lighting, which the preprocessor
// takes twice; each material's own names carry its identifier. These guards
// stop the compile with an #error saying what to do where a second snippet
// breaks that: a different target, precision or lighting, or a material
// identifier given twice (one --name twice, look-alike names, two unnamed
// snippets).
std::string snippet_guards(const Options& o, const std::string& id) {
  // One number for all that the shared part depends on.
  const int mediump = o.precision == Precision::mediump ? 1 : 0;
  const int directional = o.lights == 0 && o.light == LightType::directional ? 1 : 0;
  const int shared = ((static_cast<int>(o.target) * 2 + mediump) * (kMaxLights + 1) + o.lights) * 2 + directional;
  const std::string self = id.empty() ? "OSS_SNIPPET_UNNAMED" : "OSS_SNIPPET_" + id;
  std::ostringstream s;
  s << "#if defined(OSS_SNIPPET_SHARED) && OSS_SNIPPET_SHARED != " << shared << "\n"
    << "#error oss-glsl snippets of different targets, precisions or lights in one shader: export them alike, "
       "or as one shader with oss-glsl --library\n"
    << "#endif\n"
    << "#define OSS_SNIPPET_SHARED " << shared << "  // this snippet's target, precision and lights\n"
    << "#ifdef " << self << "\n"
    << "#error two oss-glsl snippets of the material " << (id.empty() ? "without a name" : id)
    << " in one shader: give each material its own --name, or use oss-glsl --library\n"
    << "#endif\n"
    << "#define " << self << "\n";
  return s.str();
}

// The OCIO display/view transform of Options::ocio (none without it); only a
// full shader has a place for it.
OcioShader ocio_transform(const Options& o) {
  if (!o.ocio) return {};
  if (o.snippet)
    throw std::invalid_argument(
        "--ocio-view applies to a full shader (its colour output), not to --snippet "
        "(node functions that return linear radiance)");
  return ocio_shader(*o.ocio, o.target);
}

// GLSL ES 3.00 gives sampler3D no default precision (ES 3.00 section 4.5.4),
// and sampler2D defaults to lowp in both ES versions, too coarse for OCIO's
// lookup tables: their samplers get the shader's precision. (ES 1.00 refuses
// 3D LUTs in ocio_shader.)
std::string sampler_precisions(const Options& o, const OcioShader& ocio) {
  std::string s;
  if (!is_es(o.target) || o.snippet || !o.ocio) return s;
  if (ocio.text.find("sampler2D") != std::string::npos)
    s += "precision " + std::string(precision_name(o.precision)) + " sampler2D;\n";
  if (o.target == Target::gles300 && ocio.text.find("sampler3D") != std::string::npos)
    s += "precision " + std::string(precision_name(o.precision)) + " sampler3D;\n";
  return s;
}

}  // namespace parts

Shader generate(const Options& o) {
  using namespace parts;
  parts::check_lights(o.lights);
  if (o.isotropic && o.material.alpha_x != o.material.alpha_y)
    throw std::invalid_argument(
        "--isotropic needs alpha_x == alpha_y (got alpha_x = " + std::to_string(o.material.alpha_x) +
        ", alpha_y = " + std::to_string(o.material.alpha_y) + ")");
  const bool one_roughness = o.uniforms && o.isotropic;
  const std::vector<ShaderInput> inputs = shader_inputs(o.model, o.material, one_roughness, lighting(o));  // validates
  const std::string id = o.name.empty() ? std::string() : sanitize_identifier(o.name);
  Shader out;
  const OcioShader ocio = ocio_transform(o);
  if (o.snippet && !id.empty()) return named_snippet(o, id);
  out.textures = ocio.textures;
  std::ostringstream f;
  if (!o.snippet) f << version_line(o.target);
  f << header(o, o.snippet ? "snippet" : "fragment shader");
  if (o.snippet) f << snippet_guards(o, id);
  if (is_es(o.target) && !o.snippet) f << "precision " << precision_name(o.precision) << " float;\n";
  f << sampler_precisions(o, ocio);
  f << prelude(o) << material_block(o, inputs, id);
  if (o.lights > 0) f << scene_light_uniforms(o);  // the lit node functions read them
  f << library(o, id, &out.node_function);
  out.reads_thickness = !o.snippet && uses_thickness(o);
  if (!o.snippet) {
    f << frame_uniforms(o, false);
    if (o.ocio) f << ocio.text;
    f << fragment_main(o, id, ocio.function);
    out.vertex = vertex_shader(o);
  }
  out.fragment = f.str();
  return out;
}

}  // namespace oss::glsl
