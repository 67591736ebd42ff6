// The GLSL generator (oss::glsl) for Python: the add-on's "Export GLSL" and
// scripts call it with the same options as the oss-glsl tool.
#include <pybind11/stl.h>

#include "bindings.h"
#include "convert.h"
#include "oss/glsl.h"

namespace oss::py_bind {

void bind_glsl(py::module_& m) {
  using namespace pybind11::literals;
  m.def(
      "generate_glsl",
      [](const std::string& model, const Material& material, const std::string& target, bool uniforms,
         bool isotropic, const std::string& light, int lights, bool thickness, const std::string& precision, bool snippet,
         const std::string& name, const py::object& ocio_view, const py::object& ocio_config) {
        glsl::Options o;
        o.model = model_from_name(model);
        o.material = material;
        o.target = glsl::target_from_name(target);
        o.uniforms = uniforms;
        o.isotropic = isotropic;
        o.light = glsl::light_from_name(light);
        o.lights = lights;  // generate() checks the range
        o.thickness = thickness;
        o.precision = glsl::precision_from_name(precision);
        o.snippet = snippet;
        o.name = name;
        if (!ocio_view.is_none())
          o.ocio = glsl::OcioOptions{ocio_config.is_none() ? std::string(glsl::kBlenderOcioConfig)
                                                           : ocio_config.cast<std::string>(),
                                     ocio_view.cast<std::string>(), ""};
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
  m.def(
      "shader_inputs",
      [](const std::string& model, const Material& material, int lights) {
        py::list out;
        const glsl::Lighting lighting = lights > 0 ? glsl::Lighting::scene : glsl::Lighting::exact;
        for (const auto& in : glsl::shader_inputs(model_from_name(model), material, false, lighting)) {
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
