// oss-glsl: exports the OSS Material models as GLSL for a target.
//   oss-glsl --model oss --target gles300 --preset skin1 -o skin.frag
// writes skin.frag and skin.vert (a forward pass with one light; with
// --lights N, a light loop over up to N scene lights). See --help.
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "library_file.h"
#include "oss/glsl.h"
#include "oss/message_text.h"
#include "oss/model_info.h"
#include "oss/output_files.h"
#include "oss/preset_file.h"
#include "oss/presets.h"
#include "oss/threejs.h"

namespace {

using namespace oss;

using glsl::kBlenderOcioConfig;

const char* kUsage = R"(usage: oss-glsl [options]
Exports a reflectance model of OSS Material as GLSL.

  --model M          MODELS (default oss)
  --target T         gles100 | gles300 | glsl330 | vk450 (default gles300), or threejs:
                     an ES module whose createMaterial() returns a THREE.ShaderMaterial lit
                     by three.js's own lights (docs/threejs.md); -o PATH.js or PATH.mjs
  --preset NAME      a measured material (see --list-presets); default: the table defaults
  --preset-file FILE a fitted preset file (JSON, README "Preset files"): its model and its
                     values; --model, if given, must be the file's model; --param sets
                     values on top of the file's
  --param NAME=VALUE set a parameter (repeatable); VALUE is a number, r,g,b, or a choice
  --uniforms         material inputs as uniforms (default: baked constants)
  --isotropic        with --uniforms: one roughness uniform (alpha_x = alpha_y), no
                     tangent frame (baked equal roughnesses are isotropic anyway)
  --light L          point | directional (default point): the exact mode's one key light
  --lights N         the scene-lit mode: a loop over the engine's lights (point, spot,
                     sun; uniform arrays of size OSS_MAX_LIGHTS = N, 1..16), with a
                     shadow factor per light and the thickness attribute a_thickness
  --no-thickness     no a_thickness attribute: thickness 0, the paper's form (OSS; the
                     scaled BSSRDF with --lights), for engines without a thickness bake
  --precision P      highp | mediump (default highp)
  --snippet          the node functions only (node_oss_<model>), for a shader library
                     or Blender's GPU module
  --name NAME        material name, made into identifiers (node_oss_<model>_<name>); named
                     --snippet outputs of one target, precision and lighting can share a
                     shader (a clash stops its compile with an #error), else use --library
  --ocio-view VIEW   append OpenColorIO's display/view transform (e.g. Standard)
  --ocio-config FILE the OCIO config (default: Blender's, printed below)
  --ocio-display D   the display (default: the config's default display); needs --ocio-view
  -o PATH            write the fragment shader (or snippet) to PATH and the vertex
                     shader beside it (PATH with .frag replaced by .vert); default stdout
  --library FILE     a shader library of many materials: FILE (at most 64 MiB) lists one
                     per line as material options (--name, --model, --preset, --preset-file,
                     --param, --uniforms, --isotropic); the command line gives the rest
  --refuse-clashes   with --library: names that give the same identifiers are an
                     error (default: the later material's identifier gets _2, _3, ...)
  --list-uniforms    print the material inputs, their GLSL names and values, and exit
  --list-presets     print the presets and exit
  --list-params      print the parameter table and exit
  -h, --help         this text
)";

// One line on stderr; status 2 for bad input, 1 for a failed write. Bytes
// that are not UTF-8 (a Latin-1 file's, quoted by the preset file reader)
// are shown as \xNN, as the Python module shows them.
[[noreturn]] void fail(const std::string& msg, int status = 2) {
  std::fprintf(stderr, "oss-glsl: error: %s\n", escape_non_utf8(msg).c_str());
  std::_Exit(status);  // not exit(): stdout's buffer, if it is what failed, is not flushed again
}

// Flushes stdout; a failed write (a full disk, a closed pipe) is an error with its errno.
int flush_stdout() {
  if (std::fflush(stdout) != 0 || std::ferror(stdout))
    fail(std::string("cannot write to stdout: ") + std::strerror(errno), 1);
  return 0;
}

// --lights N: a whole number 1..kMaxLights.
int parse_lights(const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const long n = std::strtol(text.c_str(), &end, 10);
  const bool whole = !text.empty() && end == text.c_str() + text.size() && errno == 0;
  if (!whole || n < 1 || n > glsl::kMaxLights)
    fail("--lights " + text + ": expected a whole number of lights, 1.." + std::to_string(glsl::kMaxLights) +
         " (the size of the light arrays)");
  return static_cast<int>(n);
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() > tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

std::string vertex_path(const std::string& frag) {
  const std::string ext = ".frag";
  if (frag.size() > ext.size() && frag.compare(frag.size() - ext.size(), ext.size(), ext) == 0)
    return frag.substr(0, frag.size() - ext.size()) + ".vert";
  return frag + ".vert";
}

std::string json_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 32) continue;
    out += c;
  }
  return out;
}

void list_uniforms(const glsl::Options& o) {
  const std::string id = o.name.empty() ? "" : glsl::sanitize_identifier(o.name);
  const glsl::Lighting lighting = o.lights > 0 ? glsl::Lighting::scene : glsl::Lighting::exact;
  for (const auto& in : glsl::shader_inputs(o.model, o.material, o.uniforms && o.isotropic, lighting)) {
    std::printf("%-24s %-5s", glsl::input_identifier(id, in.name).c_str(), in.components == 1 ? "float" : "vec3");
    if (in.components == 1)
      std::printf(" %.9g", in.value.x);
    else
      std::printf(" %.9g %.9g %.9g", in.value.x, in.value.y, in.value.z);
    std::printf("  # %s%s%s\n", in.derived ? "derived: " : "", in.doc.c_str(),
                in.unit.empty() ? "" : (", " + in.unit).c_str());
  }
}

// The OCIO lookup textures beside -o PATH: raw little-endian float32 files and a JSON manifest.
void add_texture_files(std::vector<std::pair<std::string, std::string>>& files, const std::string& output,
                       const std::vector<glsl::OcioTexture>& textures) {
  if (textures.empty()) return;
  std::ostringstream manifest;
  manifest << "{\n  \"textures\": [\n";
  for (std::size_t t = 0; t < textures.size(); ++t) {
    const auto& tex = textures[t];
    const std::string file = output + "." + tex.sampler + ".f32";
    files.push_back(
        {file, std::string(reinterpret_cast<const char*>(tex.values.data()), tex.values.size() * sizeof(float))});
    manifest << "    {\"sampler\": \"" << json_escape(tex.sampler) << "\", \"width\": " << tex.width
             << ", \"height\": " << tex.height << ", \"depth\": " << tex.depth << ", \"channels\": " << tex.channels
             << ", \"interpolation\": \"" << (tex.linear ? "linear" : "nearest") << "\", \"file\": \""
             << json_escape(file.substr(file.find_last_of('/') + 1)) << "\"}" << (t + 1 < textures.size() ? "," : "")
             << "\n";
  }
  manifest << "  ]\n}\n";
  files.push_back({output + ".textures.json", manifest.str()});
}

// Writes the generated shaders, of one material or a library alike: without
// -o PATH to stdout (the vertex shader first, unless a snippet); with it, the
// fragment shader (or snippet) to PATH, the vertex shader and the OCIO lookup
// textures beside it, all or none (write_file_set).
int write_shaders(const std::string& output, bool snippet, const std::string& vertex, const std::string& fragment,
                  const std::vector<glsl::OcioTexture>& textures) {
  if (output.empty()) {
    if (!textures.empty()) fail("the OCIO view needs lookup textures, which are written beside -o PATH; give -o");
    write_all(STDOUT_FILENO, (snippet ? "" : vertex + "// ---- fragment shader ----\n") + fragment, "stdout");
    return 0;
  }
  std::vector<std::pair<std::string, std::string>> files = {{output, fragment}};
  if (!snippet) files.push_back({vertex_path(output), vertex});
  add_texture_files(files, output, textures);
  write_file_set(files);
  return 0;
}

// oss-glsl --library FILE: one shader of every material of the list.
int write_library(const glsl::Options& shared, const std::string& list, bool refuse, const std::string& output) {
  const std::vector<glsl::Options> materials = glsl::read_library_file(list, shared);
  const glsl::Library lib = glsl::generate_library(materials, refuse ? glsl::OnClash::refuse : glsl::OnClash::rename);
  return write_shaders(output, shared.snippet, lib.vertex, lib.fragment, lib.textures);
}

int run(int argc, char** argv) {
  glsl::Options o;
  std::string preset, preset_file, output, ocio_config, ocio_view, ocio_display;
  ParamList params;
  bool want_uniform_list = false, light_given = false, model_given = false;
  bool threejs = false;  // --target threejs
  std::string library;
  bool refuse_clashes = false;
  // An option's value; an empty one is an error naming the option and what it
  // expects (only --name takes '': no name).
  auto value_of = [&](int& i, const char* expected = nullptr) -> std::string {
    if (i + 1 >= argc) fail(std::string(argv[i]) + " needs a value");
    const std::string value = argv[++i];
    if (value.empty() && expected) fail(std::string(argv[i - 1]) + " '': expected " + expected);
    return value;
  };
  const std::string model_choices = "one of: " + model_names_text();
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::string usage = kUsage;  // the model registry's names (oss/model_info.h) for MODELS
      std::string names;
      for (const ModelInfo& row : model_table()) names += (names.empty() ? "" : " | ") + std::string(row.name);
      usage.replace(usage.find("MODELS"), 6, names);
      std::fputs(usage.c_str(), stdout);
      std::printf("\nBlender's OCIO config: %s\n", kBlenderOcioConfig);
      return 0;
    }
    if (a == "--model") {
      o.model = model_from_name(value_of(i, model_choices.c_str()));
      model_given = true;
    } else if (a == "--target") {
      const std::string t = value_of(i, "gles100, gles300, glsl330, vk450 or threejs");
      threejs = t == "threejs";  // GLSL ES 3.00 inside a three.js module
      o.target = threejs ? glsl::Target::gles300 : glsl::target_from_name(t);
    } else if (a == "--preset")
      preset = value_of(i, "a preset name (see --list-presets)");
    else if (a == "--preset-file")
      preset_file = value_of(i, "the path of a preset file");
    else if (a == "--param") {
      const std::string kv = value_of(i, "NAME=VALUE");
      const auto eq = kv.find('=');
      if (eq == std::string::npos || eq == 0) fail("--param " + kv + ": expected NAME=VALUE");
      const std::string name = kv.substr(0, eq);
      params.emplace_back(name, glsl::parse_param_value(kv.substr(eq + 1), "--param " + kv));  // main() reports a throw
    } else if (a == "--uniforms")
      o.uniforms = true;
    else if (a == "--isotropic")
      o.isotropic = true;
    else if (a == "--light") {
      o.light = glsl::light_from_name(value_of(i, "point or directional"));
      light_given = true;
    } else if (a == "--lights")
      o.lights = parse_lights(value_of(i, "a whole number of lights, 1..16"));
    else if (a == "--no-thickness")
      o.thickness = false;
    else if (a == "--precision")
      o.precision = glsl::precision_from_name(value_of(i, "highp or mediump"));
    else if (a == "--snippet")
      o.snippet = true;
    else if (a == "--name")
      o.name = value_of(i);
    else if (a == "--ocio-config")
      ocio_config = value_of(i, "the path of an OCIO config");
    else if (a == "--ocio-view")
      ocio_view = value_of(i, "a view of the OCIO config (e.g. Standard)");
    else if (a == "--ocio-display")
      ocio_display = value_of(i, "a display of the OCIO config (e.g. sRGB)");
    else if (a == "-o" || a == "--output")
      output = value_of(i, "the path of the output file (leave -o out for stdout)");
    else if (a == "--list-uniforms")
      want_uniform_list = true;
    else if (a == "--library")
      library = value_of(i, "the path of a list of materials, one per line");
    else if (a == "--refuse-clashes")
      refuse_clashes = true;
    else if (a == "--list-presets") {
      for (const auto& p : presets())
        std::printf("%-18s %s\n", std::string(p.name).c_str(), std::string(p.description).c_str());
      return 0;
    } else if (a == "--list-params") {
      for (const auto& p : param_table())
        std::printf("%-14s [%g, %g] %s %s (\"%s\", %s)\n", std::string(p.name).c_str(), p.min, p.max,
                    std::string(p.unit).c_str(), std::string(p.doc).c_str(), std::string(p.label).c_str(),
                    std::string(p.group).c_str());
      return 0;
    } else
      fail("unknown option '" + a + "' (see --help)");
  }
  if (light_given && o.lights > 0)
    fail("--light chooses the exact mode's one key light; with --lights the engine's lights set their types");
  if (!ocio_config.empty() && ocio_view.empty()) fail("--ocio-config needs --ocio-view (e.g. Standard)");
  if (!ocio_display.empty() && ocio_view.empty()) fail("--ocio-display needs --ocio-view (e.g. Standard)");
  if (!ocio_view.empty())
    o.ocio = glsl::OcioOptions{ocio_config.empty() ? kBlenderOcioConfig : ocio_config, ocio_view, ocio_display};
  if (threejs && !library.empty())
    fail("--target threejs writes one material's module; --library is for the GLSL targets");
  if (threejs && want_uniform_list)
    fail("--list-uniforms lists the GLSL targets' inputs; a three.js module lists its own (material.oss.inputs)");
  if (threejs && !output.empty() && !ends_with(output, ".js") && !ends_with(output, ".mjs"))
    fail("-o '" + output +
         "': --target threejs writes one ES module (JavaScript, no .vert beside it): expected a "
         "path ending in .js or .mjs");
  if (!library.empty()) {
    if (!preset.empty() || !preset_file.empty() || !params.empty() || model_given || !o.name.empty())
      fail("--library FILE gives the materials: put --model, --preset, --preset-file, --param and --name in its lines");
    if (want_uniform_list) fail("--list-uniforms lists one material; not with --library");
    return write_library(o, library, refuse_clashes, output);
  }
  if (refuse_clashes) fail("--refuse-clashes applies to --library");
  if (preset_file.empty()) {
    o.material = make_material(preset, params);
  } else {
    // The file's model and material (its own base preset included), then --param.
    if (!preset.empty())
      fail("--preset and --preset-file both give the material: use one (a preset file names its own base_preset)");
    const PresetFile file = read_preset_file(preset_file);  // one line naming the file and the key
    if (model_given && o.model != file.model)
      fail("--model " + std::string(model_name(o.model)) + " disagrees with the preset file's model '" +
           std::string(model_name(file.model)) + "': leave --model out or give the file's model");
    o.model = file.model;
    o.material = file.material;
    for (const auto& [name, value] : params) set_param(o.material, name, value);
  }
  if (want_uniform_list) {
    list_uniforms(o);
    return 0;
  }
  if (threejs) {
    const std::string module = glsl::threejs_module(o);
    if (output.empty())
      write_all(STDOUT_FILENO, module, "stdout");
    else
      write_file_set({{output, module}});
    return 0;
  }
  const glsl::Shader shader = glsl::generate(o);
  return write_shaders(output, o.snippet, shader.vertex, shader.fragment, shader.textures);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    run(argc, argv);
    return flush_stdout();
  } catch (const OutputError& e) {
    fail(e.what(), 1);
  } catch (const std::exception& e) {
    fail(e.what());
  }
}
