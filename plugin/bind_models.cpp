// The parameter table, the presets, Material (its properties generated from
// the table) and the three models with numpy batch evaluation.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <vector>

#include "bindings.h"
#include "convert.h"
#include "oss/models.h"
#include "oss/presets.h"

namespace oss::py_bind {
namespace {

py::dict info_dict(const ParamInfo& p) {
  static const char* kType[] = {"float", "color", "enum", "bool"};
  py::dict d;
  d["name"] = std::string(p.name);
  d["type"] = kType[static_cast<int>(p.type)];
  d["unit"] = std::string(p.unit);
  if (p.type == ParamType::Color) d["default"] = to_tuple(p.default_value);
  else if (p.type == ParamType::Enum)
    d["default"] = std::string(param_choices(p)[static_cast<std::size_t>(p.default_value.x)]);
  else if (p.type == ParamType::Bool) d["default"] = p.default_value.x != 0.0;
  else d["default"] = p.default_value.x;
  d["min"] = p.min;
  d["max"] = p.max;
  d["min_exclusive"] = p.min_exclusive;
  py::list choices;
  for (auto c : param_choices(p)) choices.append(std::string(c));
  d["choices"] = choices;
  py::list models;
  for (Model m : {Model::brdf, Model::bssrdf, Model::oss})
    if (p.models & model_bit(m)) models.append(std::string(model_name(m)));
  d["models"] = models;
  py::list modes;
  if (p.modes & kModeExact) modes.append("exact");
  if (p.modes & kModeScene) modes.append("scene");
  d["modes"] = modes;
  d["doc"] = std::string(p.doc);
  d["follows"] = p.follows.empty() ? py::object(py::none()) : py::str(std::string(p.follows));
  return d;
}

py::dict material_dict(const Material& m) {
  py::dict d;
  for (const auto& p : param_table()) d[py::str(std::string(p.name))] = from_param_value(p, get_param(m, p.name));
  return d;
}

// The light of a radiance call, checked: a NaN or negative light would make
// the models' output NaN or negative.
PointLight light_from(const py::handle& position, const py::handle& color, double L) {
  PointLight light{to_vec3("light_position", position), to_vec3("light_color", color), L};
  for (int c = 0; c < 3; ++c) {
    if (!std::isfinite(light.position[c]))
      throw py::value_error("light_position must be finite");
    if (!(light.color[c] >= 0.0) || !std::isfinite(light.color[c]))
      throw py::value_error("light_color must be finite and >= 0 in every channel");
  }
  if (!(L >= 0.0) || !std::isfinite(L))
    throw py::value_error("L (light intensity) = " + std::to_string(L) + ": expected 0 <= L < inf");
  return light;
}

// Shading points from numpy arrays: P, N, T, V of shape (n, 3) or (3,)
// (broadcast), an optional thickness of shape (n,), (1,) or a number; the
// arrays stay alive as long as the object.
struct Points {
  PointArray arrays[4];
  py::array_t<double, py::array::c_style | py::array::forcecast> thickness;
  std::vector<double> thickness_broadcast;
  ShadingBatch batch;
  bool single = true;

  Points(const py::handle& P, const py::handle& N, const py::handle& T, const py::handle& V,
         const py::handle& thickness_obj)
      : arrays{to_points("P", P), to_points("N", N), to_points("T", T), to_points("V", V)} {
    static const char* kNames[] = {"P", "N", "T", "V"};
    std::size_t n = 1;
    for (int i = 0; i < 4; ++i) {
      if (arrays[i].single) continue;
      if (!single && arrays[i].n != n)
        throw py::value_error(std::string(kNames[i]) + " has " + std::to_string(arrays[i].n) +
                              " points, but an earlier array has " + std::to_string(n));
      n = arrays[i].n;
      single = false;
    }
    batch = ShadingBatch{n, arrays[0].view, arrays[1].view, arrays[2].view, arrays[3].view, nullptr};
    if (thickness_obj.is_none()) return;
    thickness = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(thickness_obj);
    if (!thickness || thickness.ndim() > 1)
      throw py::value_error("thickness: expected a number or an array of shape (n,)");
    const auto m = thickness.ndim() == 0 ? 1 : static_cast<std::size_t>(thickness.shape(0));
    if (m == n) {
      batch.thickness = thickness.data();
    } else if (m == 1) {
      thickness_broadcast.assign(n, thickness.data()[0]);
      batch.thickness = thickness_broadcast.data();
    } else {
      throw py::value_error("thickness has " + std::to_string(m) + " values for " + std::to_string(n) +
                            " points");
    }
  }

  py::array_t<double> output() const {
    return single ? py::array_t<double>(3)
                  : py::array_t<double>({static_cast<py::ssize_t>(batch.n), py::ssize_t{3}});
  }
};

// Evaluates a model for one point light over numpy arrays; returns (n, 3), or
// (3,) when all of P, N, T, V are (3,).
template <class ModelT>
py::array_t<double> radiance(const ModelT& model, const py::handle& P, const py::handle& N,
                             const py::handle& T, const py::handle& V,
                             const py::handle& light_position, const py::handle& light_color,
                             double L, const py::handle& thickness) {
  const PointLight light = light_from(light_position, light_color, L);
  const Points points(P, N, T, V, thickness);
  py::array_t<double> out = points.output();
  {
    py::gil_scoped_release release;
    model.radiance(points.batch, light, Vec3OutView{out.mutable_data(), 3, 1});
  }
  return out;
}

// The scene-lit mode: a list of oss.Light, a visibility of shape (n, lights)
// (or (lights,) for every point; None: all visible) and a thickness.
template <class ModelT>
py::array_t<double> radiance_lit(const ModelT& model, const py::handle& P, const py::handle& N,
                                 const py::handle& T, const py::handle& V,
                                 const std::vector<Light>& lights, const py::handle& visibility,
                                 const py::handle& thickness, bool skip_invalid) {
  if (!skip_invalid)
    for (std::size_t j = 0; j < lights.size(); ++j)
      validate_light(lights[j], "lights[" + std::to_string(j) + "]");
  const Points points(P, N, T, V, thickness);
  const std::size_t n = points.batch.n, m = lights.size();
  std::vector<double> vis;
  if (!visibility.is_none()) {
    auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(visibility);
    if (!a) throw py::value_error("visibility: expected an array of numbers");
    if (a.ndim() == 1 && static_cast<std::size_t>(a.shape(0)) == m) {
      for (std::size_t i = 0; i < n; ++i) vis.insert(vis.end(), a.data(), a.data() + m);
    } else if (a.ndim() == 2 && static_cast<std::size_t>(a.shape(0)) == n &&
               static_cast<std::size_t>(a.shape(1)) == m) {
      vis.assign(a.data(), a.data() + n * m);
    } else {
      throw py::value_error("visibility: expected shape (" + std::to_string(n) + ", " + std::to_string(m) +
                            ") or (" + std::to_string(m) + ",), one value per point and light");
    }
  }
  const SceneLights scene{lights.data(), m, vis.empty() ? nullptr : vis.data()};
  py::array_t<double> out = points.output();
  {
    py::gil_scoped_release release;
    model.radiance_lit(points.batch, scene, Vec3OutView{out.mutable_data(), 3, 1});
  }
  return out;
}

template <class ModelT>
py::class_<ModelT> bind_model(py::module_& m, const char* name, const char* doc) {
  using namespace pybind11::literals;
  py::class_<ModelT> cls(m, name, doc);
  cls.def(py::init<const Material&>(), "material"_a)
      .def("radiance", &radiance<ModelT>, "P"_a, "N"_a, "T"_a, "V"_a, "light_position"_a,
           "light_color"_a = py::make_tuple(1.0, 1.0, 1.0), "L"_a = 1.0, "thickness"_a = py::none(),
           "The exact mode: outgoing radiance for one point light at arrays of shading points "
           "(P in scene units; N, T, V of shape (n, 3) or (3,); thickness in scene units, (n,)). "
           "Returns (n, 3).")
      .def("radiance_lit", &radiance_lit<ModelT>, "P"_a, "N"_a, "T"_a, "V"_a, "lights"_a,
           "visibility"_a = py::none(), "thickness"_a = py::none(), "skip_invalid"_a = false,
           "The scene-lit mode: the sum over `lights` (oss.Light) of visibility * E * f. "
           "visibility: (n, lights) or (lights,) in [0, 1]; thickness: (n,) scene units. "
           "A NaN or negative light raises ValueError, or is skipped with skip_invalid=True.");
  return cls;
}

}  // namespace

void bind_models(py::module_& m) {
  using namespace pybind11::literals;

  m.def("param_table", [] {
    py::list out;
    for (const auto& p : param_table()) out.append(info_dict(p));
    return out;
  }, "The parameter table: name, type, unit, default, min, max, choices, models, doc.");
  m.def("presets", [] {
    py::list out;
    for (const auto& p : presets()) {
      py::dict d;
      d["name"] = std::string(p.name);
      d["description"] = std::string(p.description);
      py::dict values;
      for (const auto& [name, value] : p.values)
        values[py::str(name)] = from_param_value(param_info(name), value);
      d["values"] = values;
      out.append(d);
    }
    return out;
  }, "The measured presets: name, description and the values they set.");
  m.attr("MODELS") = py::make_tuple("brdf", "bssrdf", "oss");

  py::class_<Material> mat(m, "Material",
                           "Material parameters, validated against the parameter table. "
                           "Material(preset=None, **params).");
  mat.def(py::init([](const py::object& preset, const py::kwargs& kwargs) {
            return material_from_kwargs(preset.is_none() ? "" : preset.cast<std::string>(), kwargs);
          }),
          "preset"_a = py::none())
      .def("to_dict", &material_dict)
      .def("get", [](const Material& self, const std::string& name) {
        return from_param_value(param_info(name), get_param(self, name));
      }, "name"_a)
      .def("set", [](Material& self, const std::string& name, const py::handle& value) {
        set_param(self, name, to_param_value(name, value));
      }, "name"_a, "value"_a)
      .def("__repr__", [](const Material& self) {
        return "oss.Material(**" + std::string(py::repr(material_dict(self))) + ")";
      });
  // One Python property per table row.
  for (const auto& p : param_table()) {
    const std::string name(p.name);
    mat.def_property(
        name.c_str(),
        [name](const Material& self) { return from_param_value(param_info(name), get_param(self, name)); },
        [name](Material& self, const py::handle& value) { set_param(self, name, to_param_value(name, value)); },
        std::string(p.doc).c_str());
  }

  bind_model<BrdfModel>(m, "BrdfModel", "The paper's BRDF comparison model: Ward + Lambert(R_d albedo).")
      .def_property_readonly("albedo", [](const BrdfModel& s) { return to_tuple(s.albedo()); });
  bind_model<BssrdfModel>(m, "BssrdfModel", "The scaled Jensen dipole BSSRDF, paper eqs. (2)-(4).")
      .def_property_readonly("k", &BssrdfModel::k);
  bind_model<OssModel>(m, "OssModel", "The OSS model, paper eqs. (5) and (6).")
      .def_property_readonly("f_d", [](const OssModel& s) { return to_tuple(s.f_d()); });

  m.def("make_model", [](const std::string& model, const Material& material) -> py::object {
    switch (model_from_name(model)) {
      case Model::brdf: return py::cast(BrdfModel(material));
      case Model::bssrdf: return py::cast(BssrdfModel(material));
      case Model::oss: break;
    }
    return py::cast(OssModel(material));
  }, "model"_a, "material"_a, "The model named 'brdf', 'bssrdf' or 'oss' for a material.");
}

}  // namespace oss::py_bind
