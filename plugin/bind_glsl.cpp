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

}  // namespace

void bind_glsl(py::module_& m) {
  using namespace pybind11::literals;
  def(
      m, "generate_glsl",
      [](const Text& model, const MaterialArg& material, const Text& target, const Flag& uniforms,
         const Flag& isotropic, const Text& light, const Integer& lights, const Flag& thickness,
         const Text& precision, const Flag& snippet, const Text& name,
         const TextOrNone& ocio_view, const TextOrNone& ocio_config) {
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
          o.ocio = glsl::OcioOptions{ocio_config.is_none() ? std::string(glsl::kBlenderOcioConfig)
                                                           : to_plain_text("ocio_config", ocio_config),
                                     to_plain_text("ocio_view", ocio_view), ""};
        else if (!ocio_config.is_none())
          to_plain_text("ocio_config", ocio_config);  // checked, though unused without a view
        glsl::Shader s;
        {
          py::gil_scoped_release release;
          s = glsl::generate(o);
        }
        py::dict d;
        d["vertex"] = s.vertex;
        d["fragment"] = s.fragment;
        d["node_function"] = s.node_function;
        d["reads_thickness"] = s.reads_thickness;
        py::list textures;
        for (const auto& t : s.textures) {
          py::dict td;
          td["sampler"] = t.sampler;
          td["width"] = t.width;
          td["height"] = t.height;
          td["depth"] = t.depth;
          td["channels"] = t.channels;
          td["interpolation"] = t.linear ? "linear" : "nearest";
          td["values"] = py::bytes(reinterpret_cast<const char*>(t.values.data()), t.values.size() * sizeof(float));
          textures.append(td);
        }
        d["textures"] = textures;
        return d;
      },
      "model"_a, "material"_a, "target"_a = "gles300", "uniforms"_a = false, "isotropic"_a = false,
      "light"_a = "point", "lights"_a = 0, "thickness"_a = true,
      "precision"_a = "highp", "snippet"_a = false, "name"_a = "", "ocio_view"_a = py::none(),
      "ocio_config"_a = py::none(),
      "GLSL for a model and material (see oss-glsl --help): a dict with 'vertex', 'fragment', "
      "'node_function', 'reads_thickness' (the a_thickness attribute) and the OCIO 'textures'. "
      "lights=0: the exact mode's one key light (`light`); lights=N (1..16): the scene-lit mode, "
      "a loop over up to N engine lights. thickness=False: no a_thickness attribute (thickness 0, "
      "the paper's form).");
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
