// The GLSL generator (oss::glsl) for Python: the add-on's "Export GLSL" and
// scripts call it with the same options as the oss-glsl tool.
#include <pybind11/stl.h>

#include "bindings.h"
#include "convert.h"
#include "oss/glsl.h"

namespace oss::py_bind {
namespace {

// The light counts of the generator (oss/glsl.h Options::lights).
std::string lights_range() {
  return "0 (the exact mode's one key light) or 1.." + std::to_string(glsl::kMaxLights) + " (OSS_MAX_LIGHTS)";
}

// Runs a generator call with the GIL released: it is pure C++, and the
// caller's other Python threads may run meanwhile.
template <class Generate>
auto without_gil(const Generate& generate) {
  py::gil_scoped_release release;
  return generate();
}

// The dict that generate_glsl and generate_glsl_library return, begun with
// the shaders ('vertex', 'fragment'); each adds its own keys after them.
py::dict shaders_dict(const std::string& vertex, const std::string& fragment) {
  py::dict d;
  d["vertex"] = vertex;
  d["fragment"] = fragment;
  return d;
}

// generate_glsl_library's materials: a list or tuple of dicts with 'model' and
// 'material', and optionally 'name', 'uniforms', 'isotropic' (no other key).
std::vector<glsl::Options> to_library(const py::handle& materials, const glsl::Options& shared) {
  if (!py::isinstance<py::list>(materials) && !py::isinstance<py::tuple>(materials))
    throw py::type_error("materials: expected a list of dicts (model, material, name, uniforms, isotropic), got " +
                         type_name(materials));
  std::vector<glsl::Options> out;
  std::size_t i = 0;
  for (const py::handle item : materials) {
    const std::string what = "materials[" + std::to_string(i++) + "]";
    if (!py::isinstance<py::dict>(item))
      throw py::type_error(what + ": expected a dict with 'model' and 'material', got " + type_name(item));
    const py::dict d = py::reinterpret_borrow<py::dict>(item);
    for (const auto& [key, value] : d) {
      const std::string k = py::isinstance<py::str>(key) ? key.cast<std::string>() : std::string();
      if (k != "model" && k != "material" && k != "name" && k != "uniforms" && k != "isotropic")
        throw py::value_error(what + ": unknown key " + escaped(py::str(py::repr(key)).cast<std::string>()) +
                              ": expected model, material, name, uniforms, isotropic");
    }
    if (!d.contains("model") || !d.contains("material"))
      throw py::value_error(what + ": needs the keys 'model' and 'material'");
    glsl::Options o = shared;
    const std::string model = to_name(what + "['model']", d["model"]);
    try {
      o.model = model_from_name(model);
    } catch (const std::invalid_argument& e) {
      throw py::value_error(what + "['model']: " + e.what());
    }
    o.material = to_material(what + "['material']", d["material"]);
    if (d.contains("name")) o.name = to_text(what + "['name']", d["name"]);
    if (d.contains("uniforms")) o.uniforms = to_bool(what + "['uniforms']", d["uniforms"]);
    if (d.contains("isotropic")) o.isotropic = to_bool(what + "['isotropic']", d["isotropic"]);
    out.push_back(std::move(o));
  }
  if (out.empty()) throw py::value_error("materials: a shader library needs at least one material");
  return out;
}

}  // namespace

void bind_glsl(py::module_& m) {
  using namespace pybind11::literals;
  def(
      m, "generate_glsl",
      [](const Text& model, const MaterialArg& material, const Text& target, const Flag& uniforms,
         const Flag& isotropic, const Text& light, const Integer& lights, const Flag& thickness, const Text& precision,
         const Flag& snippet, const Text& name, const TextOrNone& ocio_view, const TextOrNone& ocio_config) {
        glsl::Options o;
        o.model = model_from_name(to_name("model", model));
        o.material = to_material("material", material);
        o.target = glsl::target_from_name(to_name("target", target));
        o.uniforms = to_bool("uniforms", uniforms);
        o.isotropic = to_bool("isotropic", isotropic);
        o.light = glsl::light_from_name(to_name("light", light));
        o.lights = to_int("lights", lights, lights_range());  // generate() checks the range
        o.thickness = to_bool("thickness", thickness);
        o.precision = glsl::precision_from_name(to_name("precision", precision));
        o.snippet = to_bool("snippet", snippet);
        o.name = to_text("name", name);  // sanitised into identifiers by the generator
        if (!ocio_view.is_none())
          o.ocio = glsl::OcioOptions{
              ocio_config.is_none() ? std::string(glsl::kBlenderOcioConfig) : to_plain_text("ocio_config", ocio_config),
              to_plain_text("ocio_view", ocio_view), ""};
        else if (!ocio_config.is_none())
          to_plain_text("ocio_config", ocio_config);  // checked, though unused without a view
        const glsl::Shader s = without_gil([&] { return glsl::generate(o); });
        py::dict d = shaders_dict(s.vertex, s.fragment);
        d["node_function"] = s.node_function;
        d["reads_thickness"] = s.reads_thickness;
        py::list textures;
        for (const auto& t : s.textures) {
          textures.append(py::dict(
              "sampler"_a = t.sampler, "width"_a = t.width, "height"_a = t.height, "depth"_a = t.depth,
              "channels"_a = t.channels, "interpolation"_a = t.linear ? "linear" : "nearest",
              "values"_a = py::bytes(reinterpret_cast<const char*>(t.values.data()), t.values.size() * sizeof(float))));
        }
        d["textures"] = textures;
        return d;
      },
      "model"_a, "material"_a, "target"_a = "gles300", "uniforms"_a = false, "isotropic"_a = false, "light"_a = "point",
      "lights"_a = 0, "thickness"_a = true, "precision"_a = "highp", "snippet"_a = false, "name"_a = "",
      "ocio_view"_a = py::none(), "ocio_config"_a = py::none(),
      "GLSL for a model and material (see oss-glsl --help): a dict with 'vertex', 'fragment', "
      "'node_function', 'reads_thickness' (the a_thickness attribute) and the OCIO 'textures'. "
      "lights=0: the exact mode's one key light (`light`); lights=N (1..16): the scene-lit mode, "
      "a loop over up to N engine lights. thickness=False: no a_thickness attribute (thickness 0, "
      "the paper's form).");
  def(
      m, "generate_glsl_library",
      [](const py::object& materials, const Text& target, const Text& light, const Integer& lights,
         const Flag& thickness, const Text& precision, const Flag& snippet, const Flag& refuse_clashes) {
        glsl::Options shared;
        shared.target = glsl::target_from_name(to_name("target", target));
        shared.light = glsl::light_from_name(to_name("light", light));
        shared.lights = to_int("lights", lights, lights_range());  // generate_library() checks the range
        shared.thickness = to_bool("thickness", thickness);
        shared.precision = glsl::precision_from_name(to_name("precision", precision));
        shared.snippet = to_bool("snippet", snippet);
        const bool refuse = to_bool("refuse_clashes", refuse_clashes);
        const std::vector<glsl::Options> list = to_library(materials, shared);
        const glsl::Library lib = without_gil(
            [&] { return glsl::generate_library(list, refuse ? glsl::OnClash::refuse : glsl::OnClash::rename); });
        py::dict d = shaders_dict(lib.vertex, lib.fragment);
        d["reads_thickness"] = lib.reads_thickness;
        py::list mats;
        for (const auto& e : lib.materials) {
          mats.append(py::dict("name"_a = e.name, "identifier"_a = e.identifier,
                               "model"_a = std::string(model_name(e.model)), "node_function"_a = e.node_function,
                               "index"_a = e.index));
        }
        d["materials"] = mats;
        return d;
      },
      "materials"_a, "target"_a = "gles300", "light"_a = "point", "lights"_a = 0, "thickness"_a = true,
      "precision"_a = "highp", "snippet"_a = false, "refuse_clashes"_a = false,
      "One GLSL shader of many materials (oss-glsl --library): materials is a list of dicts with "
      "'model', 'material' and optionally 'name', 'uniforms', 'isotropic'; the rest is shared. A dict "
      "with 'vertex', 'fragment', 'reads_thickness' and 'materials' (per material: 'name', 'identifier', "
      "'model', 'node_function', 'index', the value of the oss_material uniform that shades it). Names "
      "that give the same GLSL names are numbered (_2, _3, ...), or refused with refuse_clashes=True.");
  def(
      m, "shader_inputs",
      [](const Text& model, const MaterialArg& material, const Integer& lights_obj) {
        const Model mdl = model_from_name(to_name("model", model));
        const Material& mat = to_material("material", material);
        const int lights = to_int("lights", lights_obj, lights_range());
        if (lights < 0 || lights > glsl::kMaxLights)
          throw py::value_error("lights = " + std::to_string(lights) + " is out of range: expected " + lights_range());
        py::list out;
        const glsl::Lighting lighting = lights > 0 ? glsl::Lighting::scene : glsl::Lighting::exact;
        for (const auto& in : glsl::shader_inputs(mdl, mat, false, lighting)) {
          py::dict d;
          d["name"] = in.name;
          d["glsl_name"] = glsl::input_identifier("", in.name);
          d["value"] = in.components == 1 ? py::object(py::float_(in.value.x)) : py::object(to_tuple(in.value));
          d["unit"] = in.unit;
          d["doc"] = in.doc;
          d["derived"] = in.derived;
          out.append(d);
        }
        return out;
      },
      "model"_a, "material"_a, "lights"_a = 0,
      "The inputs a model's shader reads, with this material's values (lights > 0: those of the "
      "scene-lit mode).");
}

}  // namespace oss::py_bind
