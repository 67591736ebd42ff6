// The fitting engine (core/include/oss/fit.h) on numpy arrays: oss.fit,
// oss.fit_errors (RMSE on held-out data) and oss.fit_parameters (the free
// names). Arguments are converted as plugin/convert.h says, each error one
// line naming the argument; the fit runs without the GIL, on `threads`
// threads. In a build without Ceres Solver, oss.FIT_AVAILABLE is False and
// oss.fit raises RuntimeError saying so.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <limits>
#include <string>
#include <vector>

#include "bindings.h"
#include "convert.h"
#include "oss/fit.h"

namespace oss::py_bind {
namespace {

// Argument types of this file (see convert.h: any object is accepted, the
// conversions name the argument; the names show in the docstrings).
class LightsOrNone : public py::object {
 public:
  PYBIND11_OBJECT_DEFAULT(LightsOrNone, object, any_object)
};
class NamesOrNone : public py::object {
 public:
  PYBIND11_OBJECT_DEFAULT(NamesOrNone, object, any_object)
};
class VectorOrNone : public py::object {
 public:
  PYBIND11_OBJECT_DEFAULT(VectorOrNone, object, any_object)
};

}  // namespace
}  // namespace oss::py_bind

namespace pybind11::detail {
template <>
struct handle_type_name<oss::py_bind::LightsOrNone> {
  static constexpr auto name = const_name("list[oss.Light] | None");
};
template <>
struct handle_type_name<oss::py_bind::NamesOrNone> {
  static constexpr auto name = const_name("list[str] | None");
};
template <>
struct handle_type_name<oss::py_bind::VectorOrNone> {
  static constexpr auto name = const_name("tuple[float, float, float] | None");
};
}  // namespace pybind11::detail

namespace oss::py_bind {
namespace {

// A thickness the models take: finite and >= 0 (scene units); NaN fails.
bool thickness_ok(double t) noexcept { return t >= 0.0 && t <= std::numeric_limits<double>::max(); }

// The data of a fit from numpy arrays, kept alive while `data` is used: the
// points (P, T finite; N, V directions; (n, 3) or (3,) for every point),
// the target (n, 3), and the lights of the mode.
struct Arrays {
  PointArray points[4];
  DoubleArray target;
  DoubleArray thickness;
  std::vector<double> thickness_values;
  std::vector<Light> lights;
  std::vector<double> visibility;
  PointArray world[2];  // E_front, E_back: (n, 3) or (3,); absent: no world light
  FitData data;

  Arrays(const py::handle& P, const py::handle& N, const py::handle& T, const py::handle& V,
         const py::handle& target_obj, const std::string& mode_name, const py::handle& lights_obj,
         const py::handle& visibility_obj, const py::handle& thickness_obj, const py::handle& light_position,
         const py::handle& light_color, const py::handle& L, const py::handle& E_front, const py::handle& E_back)
      : points{to_points("P", P, RowCheck::finite), to_points("N", N, RowCheck::direction),
               to_points("T", T, RowCheck::finite), to_points("V", V, RowCheck::direction)} {
    data.mode = mode_from_name(mode_name);
    // The target fixes n; (n, 3) point arrays must agree with it.
    target = to_real_array("target", target_obj, "an (n, 3) array of real numbers (linear RGB)");
    if (target.ndim() != 2 || target.shape(1) != 3 || target.shape(0) < 1)
      throw py::value_error("target: expected shape (n, 3) with n >= 1, got " + shape_of(target));
    const auto n = static_cast<std::size_t>(target.shape(0));
    for (const PointArray& a : points) check_rows(a, n, "points", "the same number of rows, or (3,)");
    const double* t = target.data();
    for (std::size_t i = 0; i < n; ++i)
      if (!(t[3 * i] * 0.0 + t[3 * i + 1] * 0.0 + t[3 * i + 2] * 0.0 == 0.0))  // NaN or Inf
        throw py::value_error("target[" + std::to_string(i) +
                              "] = " + fmt_vec3({t[3 * i], t[3 * i + 1], t[3 * i + 2]}) + ": expected finite numbers");
    data.points = ShadingBatch{n, points[0].view, points[1].view, points[2].view, points[3].view, nullptr};
    data.target = t;
    read_thickness(thickness_obj, n);

    // The mode's own lights; the other mode's arguments are errors, not ignored.
    if (data.mode == FitMode::exact) {
      if (!lights_obj.is_none()) throw py::value_error("lights: not read in the exact mode (light_position is)");
      if (!E_front.is_none() || !E_back.is_none())
        throw py::value_error("E_front, E_back: not read in the exact mode (one point light, no world light)");
      if (!visibility_obj.is_none())
        throw py::value_error("visibility: not read in the exact mode (one point light, no shadows)");
      if (light_position.is_none())
        throw py::value_error("light_position: missing: the exact mode needs the key light's position");
      data.light =
          PointLight{to_vec3("light_position", light_position), to_vec3("light_color", light_color), to_real("L", L)};
      const std::string problem = point_light_problem(data.light);
      if (!problem.empty()) throw py::value_error(problem);
      return;
    }
    if (!light_position.is_none()) throw py::value_error("light_position: not read in the scene-lit mode (lights are)");
    if (!is_default_colour(light_color))
      throw py::value_error("light_color: not read in the scene-lit mode (each oss.Light has its colour)");
    if (!(is_real_number(L) && to_real("L", L) == 1.0))
      throw py::value_error("L: not read in the scene-lit mode (each oss.Light has its power)");
    if (lights_obj.is_none()) throw py::value_error("lights: missing: the scene-lit mode needs a list of oss.Light");
    lights = to_lights("lights", lights_obj);
    if (lights.empty()) throw py::value_error("lights: empty: the scene-lit mode needs at least one oss.Light");
    for (std::size_t j = 0; j < lights.size(); ++j) validate_light(lights[j], "lights[" + std::to_string(j) + "]");
    read_visibility(visibility_obj, n, lights.size());
    data.lights = SceneLights{lights.data(), lights.size(), visibility.empty() ? nullptr : visibility.data()};
    read_world(E_front, E_back, n);
  }

  // The world's irradiance (FitData::E_front, E_back): both or neither.
  void read_world(const py::handle& E_front, const py::handle& E_back, std::size_t n) {
    if (E_front.is_none() && E_back.is_none()) return;
    if (E_front.is_none() || E_back.is_none())
      throw py::value_error(std::string(E_front.is_none() ? "E_front" : "E_back") +
                            ": missing: the world's light takes E_front and E_back together");
    world[0] = to_points("E_front", E_front, RowCheck::irradiance);
    world[1] = to_points("E_back", E_back, RowCheck::irradiance);
    for (const PointArray& E : world) check_rows(E, n, "rows", "one row per point, or shape (3,)");
    data.E_front = world[0].view;
    data.E_back = world[1].view;
  }

  // An (n, 3) array's row count (the target's n) and every row's check; a
  // (3,) array is one row for every point.
  static void check_rows(const PointArray& a, std::size_t n, const char* noun, const char* expected) {
    if (a.single) return;
    if (a.n != n)
      throw py::value_error(a.what + " has " + std::to_string(a.n) + " " + noun + ", but target has " +
                            std::to_string(n) + ": expected " + expected);
    const std::size_t bad = a.first_bad(0, n);
    if (bad != n) a.raise_row(bad);
  }

  static bool is_default_colour(const py::handle& obj) {
    if (!PySequence_Check(obj.ptr()) && !py::isinstance<py::array>(obj)) return false;
    try {
      return to_vec3("light_color", obj) == Vec3(1.0);
    } catch (const py::error_already_set&) {
      return false;
    } catch (const py::value_error&) {
      return false;
    }
  }

  // None, a number for every point, or (n,): finite and >= 0.
  void read_thickness(const py::handle& obj, std::size_t n) {
    if (obj.is_none()) return;
    thickness = to_real_array("thickness", obj, "a number or an (n,) array of real numbers");
    const std::size_t m = thickness.ndim() == 0 ? 1 : static_cast<std::size_t>(thickness.shape(0));
    if (thickness.ndim() > 1 || (m != n && m != 1))
      throw py::value_error("thickness: expected a number or an array of shape (" + std::to_string(n) +
                            ",), got shape " + shape_of(thickness));
    const double* t = thickness.data();
    for (std::size_t i = 0; i < m; ++i)
      if (!thickness_ok(t[i]))
        throw py::value_error(std::string("thickness") + (thickness.ndim() == 0 ? "" : "[" + std::to_string(i) + "]") +
                              " = " + fmt_real(t[i]) + ": expected a finite thickness >= 0 (scene units)");
    thickness_values.assign(t, t + m);
    if (m == 1) thickness_values.assign(n, t[0]);
    data.points.thickness = thickness_values.data();
  }

  // None (all visible), (m,) for every point or (n, m), each in [0, 1].
  void read_visibility(const py::handle& obj, std::size_t n, std::size_t m) {
    if (obj.is_none()) return;
    const std::string shapes = "(" + std::to_string(n) + ", " + std::to_string(m) + ") or (" + std::to_string(m) + ",)";
    const DoubleArray a = to_real_array("visibility", obj, "an array of real numbers of shape " + shapes);
    const bool per_point =
        a.ndim() == 2 && static_cast<std::size_t>(a.shape(0)) == n && static_cast<std::size_t>(a.shape(1)) == m;
    if (!per_point && !(a.ndim() == 1 && static_cast<std::size_t>(a.shape(0)) == m))
      throw py::value_error("visibility: expected shape " + shapes + ", one value per point and light, got " +
                            shape_of(a));
    const std::size_t rows = per_point ? n : 1;
    for (std::size_t i = 0; i < rows; ++i)
      for (std::size_t j = 0; j < m; ++j) {
        const double v = a.data()[i * m + j];
        if (!(v >= 0.0 && v <= 1.0))  // NaN fails
          throw py::value_error("visibility[" + (per_point ? std::to_string(i) + ", " : std::string()) +
                                std::to_string(j) + "] = " + fmt_real(v) + ": expected 0 <= visibility <= 1");
      }
    if (per_point) {
      visibility.assign(a.data(), a.data() + n * m);
    } else {
      visibility.reserve(n * m);
      for (std::size_t i = 0; i < n; ++i) visibility.insert(visibility.end(), a.data(), a.data() + m);
    }
  }
};

std::vector<std::string> to_names(const py::handle& obj) {
  if (obj.is_none()) return {};
  if (!(PyList_Check(obj.ptr()) || PyTuple_Check(obj.ptr())))
    type_error("free", "a list of parameter names (str) or None", obj);
  const auto seq = py::reinterpret_borrow<py::sequence>(obj);
  if (py::len(seq) == 0)
    throw py::value_error("free: empty: expected parameter names, or None for the model's default set");
  std::vector<std::string> names;
  for (std::size_t i = 0; i < py::len(seq); ++i) names.push_back(to_name("free[" + std::to_string(i) + "]", seq[i]));
  return names;
}

py::object value_object(const ParamValue& v) {
  if (auto* c = std::get_if<Vec3>(&v)) return to_tuple(*c);
  return py::float_(std::get<double>(v));
}

py::dict values_dict(const ParamList& list) {
  py::dict d;
  for (const auto& [name, value] : list) d[py::str(name)] = value_object(value);
  return d;
}

py::dict errors_dict(const FitErrors& e) {
  py::dict d;
  d["linear"] = e.rmse_linear;
  d["display"] = e.rmse_display;
  d["pixels"] = e.pixels;
  return d;
}

int to_count(const char* what, const py::handle& obj, int min) {
  const int v = to_int(what, obj, std::string(what) + " >= " + std::to_string(min));
  if (v < min)
    throw py::value_error(std::string(what) + " = " + std::to_string(v) + " is out of range: expected " + what +
                          " >= " + std::to_string(min));
  return v;
}

py::dict fit(const Text& model_obj, const MaterialArg& material_obj, const ArrayLike& P, const ArrayLike& N,
             const ArrayLike& T, const ArrayLike& V, const ArrayLike& target, const LightsOrNone& lights,
             const ArrayOrNone& visibility, const ArrayOrNone& thickness, const NamesOrNone& free, const Text& mode,
             const VectorOrNone& light_position, const Vector& light_color, const Number& L, const Text& loss,
             const Number& loss_scale, const Number& exposure, const Number& gain, const Integer& max_iterations,
             const Integer& threads, const Integer& block_size, const Number& function_tolerance,
             const Number& parameter_tolerance, const Number& gradient_tolerance, const Flag& verbose,
             const ArrayOrNone& E_front, const ArrayOrNone& E_back) {
  const Model model = model_from_name(to_name("model", model_obj));
  const Material& material = to_material("material", material_obj);
  FitOptions o;
  o.free = to_names(free);
  o.loss = fit_loss_from_name(to_name("loss", loss));
  o.loss_scale = to_real("loss_scale", loss_scale);
  o.exposure = to_real("exposure", exposure);
  o.gain = to_real("gain", gain);
  o.max_iterations = to_count("max_iterations", max_iterations, 0);
  o.threads = to_count("threads", threads, 0);
  o.block_size = static_cast<std::size_t>(to_count("block_size", block_size, 1));
  o.function_tolerance = to_real("function_tolerance", function_tolerance);
  o.parameter_tolerance = to_real("parameter_tolerance", parameter_tolerance);
  o.gradient_tolerance = to_real("gradient_tolerance", gradient_tolerance);
  o.verbose = to_bool("verbose", verbose);
  const Arrays arrays(P, N, T, V, target, to_name("mode", mode), lights, visibility, thickness, light_position,
                      light_color, L, E_front, E_back);
  FitResult r;
  {
    py::gil_scoped_release release;
    r = oss::fit(model, material, arrays.data, o);
  }
  using namespace pybind11::literals;
  return py::dict(
      "model"_a = std::string(model_name(model)), "mode"_a = std::string(mode_name(arrays.data.mode)),
      "material"_a = py::cast(r.material), "free"_a = py::cast(r.free), "values"_a = values_dict(r.values),
      "start"_a = values_dict(r.start), "gain"_a = r.gain, "cost"_a = r.final_cost, "initial_cost"_a = r.initial_cost,
      "iterations"_a = r.iterations, "successful_steps"_a = r.successful_steps, "seconds"_a = r.seconds,
      "converged"_a = r.converged, "termination"_a = r.termination, "rmse"_a = errors_dict(r.train),
      "unknowns"_a = r.unknowns, "threads"_a = r.threads,
      "timing"_a =
          py::dict("residual_evaluations"_a = r.residual_evaluations, "residual_seconds"_a = r.residual_seconds,
                   "jacobian_evaluations"_a = r.jacobian_evaluations, "jacobian_seconds"_a = r.jacobian_seconds,
                   "residual_blocks"_a = r.residual_blocks));
}

py::dict fit_errors(const Text& model_obj, const MaterialArg& material_obj, const ArrayLike& P, const ArrayLike& N,
                    const ArrayLike& T, const ArrayLike& V, const ArrayLike& target, const LightsOrNone& lights,
                    const ArrayOrNone& visibility, const ArrayOrNone& thickness, const Text& mode,
                    const VectorOrNone& light_position, const Vector& light_color, const Number& L,
                    const Number& gain_obj, const Number& exposure_obj, const Integer& threads_obj,
                    const ArrayOrNone& E_front, const ArrayOrNone& E_back) {
  const Model model = model_from_name(to_name("model", model_obj));
  const Material& material = to_material("material", material_obj);
  const double gain = to_real("gain", gain_obj);
  const double exposure = to_real("exposure", exposure_obj);
  const int threads = to_count("threads", threads_obj, 0);
  const Arrays arrays(P, N, T, V, target, to_name("mode", mode), lights, visibility, thickness, light_position,
                      light_color, L, E_front, E_back);
  FitErrors e;
  {
    py::gil_scoped_release release;
    e = oss::fit_errors(model, material, arrays.data, gain, exposure, threads);
  }
  return errors_dict(e);
}

}  // namespace

void bind_fit(py::module_& m) {
  using namespace pybind11::literals;
  m.attr("FIT_AVAILABLE") = fit_available();
  const auto white = py::make_tuple(1.0, 1.0, 1.0);
  def(m, "fit", &fit, "model"_a, "material"_a, "P"_a, "N"_a, "T"_a, "V"_a, "target"_a, "lights"_a = py::none(),
      "visibility"_a = py::none(), "thickness"_a = py::none(), "free"_a = py::none(), "mode"_a = "scene",
      "light_position"_a = py::none(), "light_color"_a = white, "L"_a = 1.0, "loss"_a = "huber", "loss_scale"_a = 0.05,
      "exposure"_a = 1.0, "gain"_a = 1.0, "max_iterations"_a = 100, "threads"_a = 0, "block_size"_a = 4096,
      "function_tolerance"_a = 1e-8, "parameter_tolerance"_a = 1e-8, "gradient_tolerance"_a = 1e-10,
      "verbose"_a = false, "E_front"_a = py::none(), "E_back"_a = py::none(),
      "Fits a model's free coefficients to target radiance with Levenberg-Marquardt (Ceres Solver; "
      "core/include/oss/fit.h). model: 'oss', 'brdf' or 'bssrdf'; material: the start (oss.Material); P, N, T, "
      "V: the shading points, (n, 3) or (3,); target: (n, 3) linear RGB. mode 'scene': lights (list of "
      "oss.Light), visibility ((n, lights) or (lights,)), thickness ((n,), scene units), and the world's "
      "light E_front, E_back ((n, 3) or (3,), W/m^2: the irradiance of the hemispheres around N and -N, "
      "through each model's radiance_ambient; None: no world light); mode 'exact': "
      "light_position, light_color, L. free: parameter names (None: the model's default set, "
      "fit_parameters()). The residual is display-referred (sRGB curve of exposure * radiance, clamped) and "
      "robust (loss 'huber', 'cauchy' or 'none', of scale loss_scale in display units). gain: the bssrdf's "
      "output scale (its start where free). Returns a dict: material (the fitted oss.Material), values and "
      "start (each free name's value), gain, cost, initial_cost, iterations, successful_steps, seconds, "
      "converged, termination, rmse (linear, display, pixels: the training error), unknowns, threads, timing.");
  def(m, "fit_errors", &fit_errors, "model"_a, "material"_a, "P"_a, "N"_a, "T"_a, "V"_a, "target"_a,
      "lights"_a = py::none(), "visibility"_a = py::none(), "thickness"_a = py::none(), "mode"_a = "scene",
      "light_position"_a = py::none(), "light_color"_a = white, "L"_a = 1.0, "gain"_a = 1.0, "exposure"_a = 1.0,
      "threads"_a = 0, "E_front"_a = py::none(), "E_back"_a = py::none(),
      "The errors of a material against a target (held-out data), with the arguments of fit(): a dict of "
      "linear (RMSE of gain * radiance - target), display (RMSE after the sRGB curve of exposure * value, "
      "clamped) and pixels.");
  def(
      m, "fit_parameters",
      [](const Text& model, const Text& mode) {
        const Model mdl = model_from_name(to_name("model", model));
        const FitMode fm = mode_from_name(to_name("mode", mode));
        py::dict d;
        d["default"] = py::cast(default_free(mdl, fm));
        d["fittable"] = py::cast(fittable(mdl, fm));
        return d;
      },
      "model"_a, "mode"_a = "scene",
      "The free parameters of fit() for a model in a mode: 'default' (the default set) and 'fittable' (every "
      "name fit() accepts: the table's number and colour rows the model reads there, then alpha, "
      "texture_scale, gain where they apply).");
}

}  // namespace oss::py_bind
