// The parameter table, the presets, Material (its properties generated from
// the table) and the three models with numpy batch evaluation.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "bindings.h"
#include "convert.h"
#include "oss/model_info.h"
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
  d["label"] = std::string(p.label);     // UTF-8, what the UI shows
  d["unit_label"] = unit_label(p.unit);  // "mm⁻¹" for "mm^-1"
  d["group"] = std::string(p.group);     // its panel (param_groups())
  if (p.type == ParamType::Color)
    d["default"] = to_tuple(p.default_value);
  else if (p.type == ParamType::Enum)
    d["default"] = std::string(param_choices(p)[static_cast<std::size_t>(p.default_value.x)]);
  else if (p.type == ParamType::Bool)
    d["default"] = p.default_value.x != 0.0;
  else
    d["default"] = p.default_value.x;
  d["min"] = p.min;
  d["max"] = p.max;
  d["min_exclusive"] = p.min_exclusive;
  py::list choices;
  for (auto c : param_choices(p)) choices.append(std::string(c));
  d["choices"] = choices;
  py::list models;
  for (Model m : kModels)
    if (p.models & model_bit(m)) models.append(std::string(model_name(m)));
  d["models"] = models;
  py::list modes;
  if (p.modes & kModeExact) modes.append("exact");
  if (p.modes & kModeScene) modes.append("scene");
  d["modes"] = modes;
  // The models that read it in each mode (param_read: a row's scene-only models).
  py::dict read_by;
  for (const auto& [key, mode] : {std::pair<const char*, unsigned>{"exact", kModeExact}, {"scene", kModeScene}}) {
    py::list names;
    for (Model model : kModels)
      if (param_read(p, model, mode)) names.append(std::string(model_name(model)));
    read_by[key] = names;
  }
  d["read_by"] = read_by;
  d["doc"] = std::string(p.doc);
  d["follows"] = p.follows.empty() ? py::object(py::none()) : py::str(std::string(p.follows));
  return d;
}

py::dict material_dict(const Material& m) {
  py::dict d;
  for (const auto& p : param_table()) d[py::str(std::string(p.name))] = from_param_value(p, get_param(m, p.name));
  return d;
}

// The key light of a radiance call; the core says what is wrong with it
// (radiance() would give 0 for such a light).
PointLight light_from(const py::handle& position, const py::handle& color, const py::handle& L) {
  const PointLight light{to_vec3("light_position", position), to_vec3("light_color", color), to_real("L", L)};
  const std::string problem = point_light_problem(light);
  if (!problem.empty()) throw py::value_error(problem);
  return light;
}

// A thickness the models take: finite and >= 0 (scene units). Written so
// that NaN fails.
bool thickness_ok(double t) noexcept { return t >= 0.0 && t <= std::numeric_limits<double>::max(); }

// Shading points from numpy arrays: P, N, T, V of shape (n, 3) or (3,)
// (broadcast), an optional thickness of shape (n,), (1,) or a number; the
// arrays stay alive as long as the object. P and T must be finite, N and V
// directions (the models would otherwise take their fallbacks); T may be zero
// or parallel to N: make_tangent_frame (oss/ward.h) then builds a frame
// around N, as documented there. Shapes, dtypes and broadcast values are
// checked here, the rows of (n, 3) / (n,) arrays in evaluate() (first_bad()).
struct Points {
  PointArray arrays[4];
  DoubleArray thickness;
  std::vector<double> thickness_broadcast;
  bool thickness_per_point = false;
  ShadingBatch batch;
  bool single = true;

  Points(const py::handle& P, const py::handle& N, const py::handle& T, const py::handle& V,
         const py::handle& thickness_obj)
      : arrays{to_points("P", P, RowCheck::finite), to_points("N", N, RowCheck::direction),
               to_points("T", T, RowCheck::finite), to_points("V", V, RowCheck::direction)} {
    std::size_t n = 1;
    const PointArray* first = nullptr;  // the first (n, 3) array
    for (const PointArray& a : arrays) {
      if (a.single) continue;
      if (first && a.n != n)
        throw py::value_error(a.what + " has " + std::to_string(a.n) + " points, but " + first->what + " has " +
                              std::to_string(n) + ": expected the same number of rows, or (3,)");
      n = a.n;
      first = &a;
      single = false;
    }
    batch = ShadingBatch{n, arrays[0].view, arrays[1].view, arrays[2].view, arrays[3].view, nullptr};
    if (thickness_obj.is_none()) return;
    thickness = to_real_array("thickness", thickness_obj, "a number or an (n,) array of real numbers");
    if (thickness.ndim() > 1)
      throw py::value_error("thickness: expected a number or an array of shape (n,), got shape " + shape_of(thickness));
    const auto m = thickness.ndim() == 0 ? 1 : static_cast<std::size_t>(thickness.shape(0));
    if (m == n) {
      batch.thickness = thickness.data();
      thickness_per_point = true;
    } else if (m == 1) {
      if (!thickness_ok(thickness.data()[0])) raise_thickness(0, thickness.ndim() == 0);
      thickness_broadcast.assign(n, thickness.data()[0]);
      batch.thickness = thickness_broadcast.data();
    } else {
      throw py::value_error("thickness has " + std::to_string(m) + " values for " + std::to_string(n) + " points");
    }
  }

  // The first point in [begin, end) with a bad row in any array, or end
  // (each array is scanned up to the first bad row found so far).
  // No Python calls: runs without the GIL.
  std::size_t first_bad(std::size_t begin, std::size_t end) const noexcept {
    for (const PointArray& a : arrays)
      if (!a.single) end = a.first_bad(begin, end);
    if (thickness_per_point)
      for (std::size_t i = begin; i < end; ++i)
        if (!thickness_ok(batch.thickness[i])) return i;
    return end;
  }

  // The ValueError of point i, which first_bad() found.
  [[noreturn]] void raise_row(std::size_t i) const {
    for (const PointArray& a : arrays)
      if (!a.single && !a.row_ok(i)) a.raise_row(i);
    raise_thickness(i, thickness.ndim() == 0);
  }

  [[noreturn]] void raise_thickness(std::size_t i, bool scalar) const {
    throw py::value_error(std::string("thickness") + (scalar ? "" : "[" + std::to_string(i) + "]") + " = " +
                          fmt_real(thickness.data()[i]) + ": expected a finite thickness >= 0 (scene units)");
  }

  // Points [begin, end) as a batch of their own.
  ShadingBatch chunk(std::size_t begin, std::size_t end) const noexcept {
    ShadingBatch c = batch;
    c.n = end - begin;
    for (Vec3View* v : {&c.P, &c.N, &c.T, &c.V}) v->data += static_cast<std::ptrdiff_t>(begin) * v->point_stride;
    if (c.thickness) c.thickness += begin;
    return c;
  }

  py::array_t<double> output() const {
    return single ? py::array_t<double>(3) : py::array_t<double>({static_cast<py::ssize_t>(batch.n), py::ssize_t{3}});
  }
};

// Runs eval(chunk, first point) over the points in chunks, without the GIL,
// and checks each chunk's rows right after it was evaluated, while they are
// in cache: a separate pass over the arrays would wait for memory that the
// models' loops read while they compute (a third of a BRDF batch's time). A
// bad row stops the loop and raises its ValueError; the models never fail on
// one (they take their fallbacks), and the output is dropped.
template <class Eval>
void evaluate(const Points& points, Eval&& eval) {
  constexpr std::size_t kChunk = 1024;  // 96 KiB of P, N, T, V: in L2
  const std::size_t n = points.batch.n;
  std::size_t bad = n;
  {
    py::gil_scoped_release release;
    for (std::size_t begin = 0; begin < n; begin += kChunk) {
      const std::size_t end = std::min(n, begin + kChunk);
      eval(points.chunk(begin, end), begin);
      const std::size_t first = points.first_bad(begin, end);
      if (first != end) {
        bad = first;
        break;
      }
    }
  }
  if (bad != n) points.raise_row(bad);
}

// The visibility of m lights at n points, point-major: (n, m) or (m,) for
// every point, each in [0, 1]; empty for None (all visible).
std::vector<double> visibility_of(const py::handle& obj, std::size_t n, std::size_t m) {
  if (obj.is_none()) return {};
  const std::string shapes = "(" + std::to_string(n) + ", " + std::to_string(m) + ") or (" + std::to_string(m) + ",)";
  const DoubleArray a = to_real_array("visibility", obj, "an array of real numbers of shape " + shapes);
  std::vector<double> vis;
  if (a.ndim() == 1 && static_cast<std::size_t>(a.shape(0)) == m) {
    for (std::size_t i = 0; i < n; ++i) vis.insert(vis.end(), a.data(), a.data() + m);
  } else if (a.ndim() == 2 && static_cast<std::size_t>(a.shape(0)) == n && static_cast<std::size_t>(a.shape(1)) == m) {
    vis.assign(a.data(), a.data() + n * m);
  } else {
    throw py::value_error("visibility: expected shape " + shapes + ", one value per point and light, got " +
                          shape_of(a));
  }
  const std::size_t rows = a.ndim() == 1 ? 1 : n;
  for (std::size_t i = 0; i < rows; ++i)
    for (std::size_t j = 0; j < m; ++j) {
      const double v = vis[i * m + j];
      if (!(v >= 0.0 && v <= 1.0))  // NaN fails
        throw py::value_error("visibility[" + (a.ndim() == 1 ? "" : std::to_string(i) + ", ") + std::to_string(j) +
                              "] = " + fmt_real(v) + ": expected 0 <= visibility <= 1");
    }
  return vis;
}

// Evaluates a model for one point light over numpy arrays; returns (n, 3), or
// (3,) when all of P, N, T, V are (3,).
template <class ModelT>
py::array_t<double> radiance(const ModelT& model, const ArrayLike& P, const ArrayLike& N, const ArrayLike& T,
                             const ArrayLike& V, const Vector& light_position, const Vector& light_color,
                             const Number& L, const ArrayOrNone& thickness) {
  const Points points(P, N, T, V, thickness);
  const PointLight light = light_from(light_position, light_color, L);
  py::array_t<double> out = points.output();
  double* o = out.mutable_data();
  evaluate(points, [&](const ShadingBatch& chunk, std::size_t first) {
    model.radiance(chunk, light, Vec3OutView{o + 3 * first, 3, 1});
  });
  return out;
}

// The scene-lit mode: a list of oss.Light, a visibility of shape (n, lights)
// (or (lights,) for every point; None: all visible) and a thickness.
template <class ModelT>
py::array_t<double> radiance_lit(const ModelT& model, const ArrayLike& P, const ArrayLike& N, const ArrayLike& T,
                                 const ArrayLike& V, const LightList& lights_obj, const ArrayOrNone& visibility,
                                 const ArrayOrNone& thickness, const Flag& skip_invalid_obj) {
  const std::vector<Light> lights = to_lights("lights", lights_obj);
  const bool skip_invalid = to_bool("skip_invalid", skip_invalid_obj);
  if (!skip_invalid)
    for (std::size_t j = 0; j < lights.size(); ++j) validate_light(lights[j], "lights[" + std::to_string(j) + "]");
  const Points points(P, N, T, V, thickness);
  const std::size_t n = points.batch.n, m = lights.size();
  const std::vector<double> vis = visibility_of(visibility, n, m);
  py::array_t<double> out = points.output();
  double* o = out.mutable_data();
  evaluate(points, [&](const ShadingBatch& chunk, std::size_t first) {
    const SceneLights scene{lights.data(), m, vis.empty() ? nullptr : vis.data() + first * m};
    model.radiance_lit(chunk, scene, Vec3OutView{o + 3 * first, 3, 1});
  });
  return out;
}

// The ambient entry: E_front and E_back of shape (n, 3) or (3,) (the same for
// every point), finite and >= 0, beside the shading points and thickness.
template <class ModelT>
py::array_t<double> radiance_ambient(const ModelT& model, const ArrayLike& P, const ArrayLike& N, const ArrayLike& T,
                                     const ArrayLike& V, const ArrayLike& E_front_obj, const ArrayLike& E_back_obj,
                                     const ArrayOrNone& thickness) {
  const Points points(P, N, T, V, thickness);
  const std::size_t n = points.batch.n;
  const PointArray E_front = to_points("E_front", E_front_obj, RowCheck::irradiance);
  const PointArray E_back = to_points("E_back", E_back_obj, RowCheck::irradiance);
  for (const PointArray* E : {&E_front, &E_back}) {
    if (E->single) continue;
    if (E->n != n || points.single)
      throw py::value_error(E->what + " has " + std::to_string(E->n) + " rows for " + std::to_string(n) +
                            (points.single ? " point (P, N, T, V all of shape (3,))" : " points") +
                            ": expected one row per point, or shape (3,)");
    const std::size_t bad = E->first_bad(0, n);
    if (bad != n) E->raise_row(bad);
  }
  py::array_t<double> out = points.output();
  double* o = out.mutable_data();
  evaluate(points, [&](const ShadingBatch& chunk, std::size_t first) {
    const auto rows = [&](const PointArray& E) {
      Vec3View v = E.view;
      v.data += static_cast<std::ptrdiff_t>(first) * v.point_stride;  // stride 0 for (3,)
      return v;
    };
    model.radiance_ambient(chunk, rows(E_front), rows(E_back), Vec3OutView{o + 3 * first, 3, 1});
  });
  return out;
}

// One model class as the Python class ModelT::kClassName, with its
// docstring ModelT::kClassDoc, its constructor and the radiance entry points.
template <class ModelT>
py::class_<ModelT> bind_model(py::module_& m) {
  using namespace pybind11::literals;
  const std::string name(ModelT::kClassName), doc(ModelT::kClassDoc);
  py::class_<ModelT> cls(m, name.c_str(), doc.c_str());
  def_init(
      cls, [](const MaterialArg& material) { return ModelT(to_material("material", material)); }, "material"_a);
  def(cls, "radiance", &radiance<ModelT>, "P"_a, "N"_a, "T"_a, "V"_a, "light_position"_a,
      "light_color"_a = py::make_tuple(1.0, 1.0, 1.0), "L"_a = 1.0, "thickness"_a = py::none(),
      "The exact mode: outgoing radiance for one point light at arrays of shading points "
      "(P in scene units; N, T, V of shape (n, 3) or (3,); thickness in scene units, (n,)). "
      "P, T finite; N, V non-zero directions; T may be zero or parallel to N (a frame around N is "
      "built then, oss/ward.h make_tangent_frame); thickness finite and >= 0. Returns (n, 3).");
  def(cls, "radiance_lit", &radiance_lit<ModelT>, "P"_a, "N"_a, "T"_a, "V"_a, "lights"_a, "visibility"_a = py::none(),
      "thickness"_a = py::none(), "skip_invalid"_a = false,
      "The scene-lit mode: the sum over `lights` (oss.Light) of visibility * E * f. "
      "visibility: (n, lights) or (lights,) in [0, 1]; thickness: (n,) scene units, finite and >= 0. "
      "A NaN or negative light raises ValueError, or is skipped with skip_invalid=True.");
  def(cls, "radiance_ambient", &radiance_ambient<ModelT>, "P"_a, "N"_a, "T"_a, "V"_a, "E_front"_a, "E_back"_a,
      "thickness"_a = py::none(),
      "The ambient entry: the scene-lit form's diffuse terms (no Ward lobe) under hemisphere irradiance, "
      "front * E_front + back * E_back. E_front: the irradiance from the hemisphere around N, E_back: from the "
      "one around -N (W m^-2; pi L each for a uniform ambient radiance L), (n, 3) or (3,), finite and >= 0; "
      "thickness: (n,) scene units, finite and >= 0. Returns (n, 3).");
  return cls;
}

// A model class's read-only properties beyond the entry points: none but
// those given here.
template <class ModelT>
void bind_properties(py::class_<ModelT>) {}

void bind_properties(py::class_<BrdfModel> cls) {
  cls.def_property_readonly("albedo", [](const BrdfModel& s) { return to_tuple(s.albedo()); });
}

void bind_properties(py::class_<BssrdfModel> cls) { cls.def_property_readonly("k", &BssrdfModel::k); }

void bind_properties(py::class_<OssModel> cls) {
  cls.def_property_readonly("f_d", [](const OssModel& s) { return to_tuple(s.f_d()); });
}

// Every model class of the list, in its order (oss/models.h, ModelTypes).
template <class... M>
void bind_model_classes(py::module_& m, ModelList<M...>) {
  (bind_properties(bind_model<M>(m)), ...);
}

// "'brdf', 'bssrdf' or 'oss'": the registry's names, for a docstring.
std::string quoted_model_names() {
  const std::vector<ModelInfo>& table = model_table();
  std::string out;
  for (std::size_t i = 0; i < table.size(); ++i)
    out += (i == 0 ? "" : i + 1 == table.size() ? " or " : ", ") + ("'" + std::string(table[i].name) + "'");
  return out;
}

}  // namespace

void bind_models(py::module_& m) {
  using namespace pybind11::literals;

  py::list groups;
  for (auto g : param_groups()) groups.append(std::string(g));
  m.attr("PARAM_GROUPS") = py::tuple(groups);  // the table's "group"s, in the order the UI shows them
  def(
      m, "param_table",
      [] {
        py::list out;
        for (const auto& p : param_table()) out.append(info_dict(p));
        return out;
      },
      "The parameter table: name, type, unit, default, min, max, choices, models, doc.");
  def(
      m, "presets",
      [] {
        py::list out;
        for (const auto& p : presets()) {
          py::dict d;
          d["name"] = std::string(p.name);
          d["description"] = p.description;
          d["paper"] = p.paper.empty() ? py::object(py::none()) : py::object(py::str(std::string(p.paper)));
          d["calibration"] =
              p.calibration.empty() ? py::object(py::none()) : py::object(py::str(std::string(p.calibration)));
          py::dict values;
          for (const auto& [name, value] : p.values) values[py::str(name)] = from_param_value(param_info(name), value);
          d["values"] = values;
          out.append(d);
        }
        return out;
      },
      "The measured presets: name, description, the values they set, paper (a calibrated preset's twin "
      "with the paper's values, else None) and calibration (its record, else None).");
  // The model registry (oss/model_info.h): MODEL_INFO, one dict per model,
  // and MODELS, their names, in the order of the core's Model enum.
  py::list names, info;
  for (const ModelInfo& row : model_table()) {
    names.append(std::string(row.name));
    py::dict d;
    d["name"] = std::string(row.name);
    d["title"] = std::string(row.title);
    d["description"] = std::string(row.description);
    d["reads_thickness"] = py::dict("scene"_a = row.thickness_scene, "exact"_a = row.thickness_exact);
    d["texture_input"] = row.texture_input;
    d["menu_position"] = row.menu_position;
    auto strings = [](const std::vector<std::string_view>& v) {
      py::list out;
      for (auto s : v) out.append(std::string(s));
      return py::tuple(out);
    };
    d["default_free"] = py::dict("scene"_a = strings(row.free_scene), "exact"_a = strings(row.free_exact));
    d["glsl_files"] = py::dict("scene"_a = strings(row.glsl_scene), "exact"_a = strings(row.glsl_exact));
    info.append(d);
  }
  m.attr("MODELS") = py::tuple(names);
  m.attr("MODEL_INFO") = py::tuple(info);

  py::class_<Material> mat(m, "Material",
                           "Material parameters, validated against the parameter table. "
                           "Material(preset=None, **params); preset: a preset name (see presets()).");
  mat.def(
      py::init([](const TextOrNone& preset, const py::kwargs& kwargs) { return material_from_kwargs(preset, kwargs); }),
      "preset"_a = py::none());
  Signature init = signature_of("preset"_a = py::none());
  init.any_keywords = true;
  def_init_rejects(mat, init);
  def(mat, "to_dict", &material_dict);
  def(
      mat, "get",
      [](const Material& self, const Text& name) {
        const std::string param = to_name("name", name);
        return from_param_value(param_info(param), get_param(self, param));
      },
      "name"_a);
  def(
      mat, "set",
      [](Material& self, const Text& name, const ParamArg& value) {
        const std::string param = to_name("name", name);
        set_param(self, param, to_param_value(param, value));
      },
      "name"_a, "value"_a);
  def(mat, "__repr__",
      [](const Material& self) { return "oss.Material(**" + std::string(py::repr(material_dict(self))) + ")"; });
  // One Python property per table row.
  for (const auto& p : param_table()) {
    const std::string name(p.name);
    mat.def_property(
        name.c_str(),
        [name](const Material& self) { return from_param_value(param_info(name), get_param(self, name)); },
        [name](Material& self, const ParamArg& value) { set_param(self, name, to_param_value(name, value)); },
        std::string(p.doc).c_str());
  }

  bind_model_classes(m, ModelTypes{});

  const std::string make_model_doc = "The model named " + quoted_model_names() + " for a material.";
  def(
      m, "make_model",
      [](const Text& model, const MaterialArg& material) -> py::object {
        const std::string name = to_name("model", model);
        const Material& optics = to_material("material", material);
        return visit_model(model_from_name(name), optics, [](auto&& built) { return py::cast(std::move(built)); });
      },
      "model"_a, "material"_a, make_model_doc.c_str());
}

}  // namespace oss::py_bind
