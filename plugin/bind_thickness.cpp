// The thickness bake (core/include/oss/thickness.h) on numpy arrays.
#include <pybind11/numpy.h>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "bindings.h"
#include "convert.h"
#include "oss/thickness.h"

namespace oss::py_bind {
namespace {

// An (n, 3) array of real numbers as float64 rows; `what` names the argument.
std::vector<glm::dvec3> to_rows(const char* what, const py::handle& obj) {
  const DoubleArray a = to_real_array(what, obj, "an (n, 3) array of numbers");
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw py::value_error(std::string(what) + ": expected shape (n, 3), got " + shape_of(a));
  std::vector<glm::dvec3> rows(static_cast<std::size_t>(a.shape(0)));
  const double* p = a.data();
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i] = {p[3 * i], p[3 * i + 1], p[3 * i + 2]};
  return rows;
}

// An (m, 3) array of integers (any integer dtype; floats are refused, not
// truncated) as vertex-index triples.
std::vector<std::array<std::uint32_t, 3>> to_triangles(const py::handle& obj) {
  py::array raw;
  if (!PyUnicode_Check(obj.ptr()) && !PyBytes_Check(obj.ptr())) raw = py::array::ensure(obj);  // null if it fails
  if (raw && raw.size() == 0) return {};  // the core says "mesh has no triangles"
  if (!raw || (raw.dtype().kind() != 'i' && raw.dtype().kind() != 'u'))
    throw py::value_error("triangles: expected an (m, 3) array of integers (vertex indices), got " +
                          (raw ? "dtype " + escaped(py::str(raw.dtype()).cast<std::string>()) : type_name(obj)));
  if (raw.ndim() != 2 || raw.shape(1) != 3)
    throw py::value_error("triangles: expected shape (m, 3), got " + shape_of(raw));
  using Array = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;
  const Array a = Array::ensure(raw);
  std::vector<std::array<std::uint32_t, 3>> tris(static_cast<std::size_t>(a.shape(0)));
  const std::int64_t* p = a.data();
  for (std::size_t t = 0; t < tris.size(); ++t)
    for (std::size_t k = 0; k < 3; ++k) {
      const std::int64_t v = p[3 * t + k];
      if (v < 0 || v > std::numeric_limits<std::uint32_t>::max())
        throw py::value_error("triangles[" + std::to_string(t) + "][" + std::to_string(k) + "] = " + std::to_string(v) +
                              " is out of range: expected 0 <= index < the number of vertices");
      tris[t][k] = static_cast<std::uint32_t>(v);
    }
  return tris;
}

ThicknessOptions options_of(const py::handle& cone_angle, const py::handle& rays, const py::handle& max_distance,
                            const py::handle& seed) {
  ThicknessOptions o;
  o.cone_angle = to_real("cone_angle", cone_angle);
  o.rays = to_int("rays", rays, "1 <= rays <= " + std::to_string(kThicknessMaxRays));
  o.max_distance = to_real("max_distance", max_distance);
  o.seed = to_uint64("seed", seed);
  validate(o);
  return o;
}

}  // namespace

void bind_thickness(py::module_& m) {
  using namespace pybind11::literals;
  const ThicknessOptions defaults;
  def(
      m, "bake_thickness",
      [](const ArrayLike& vertices, const ArrayLike& triangles, const ArrayLike& origins, const ArrayLike& normals,
         const Number& cone_angle, const Integer& rays, const Number& max_distance, const Integer& seed) {
        const ThicknessOptions o = options_of(cone_angle, rays, max_distance, seed);
        const auto v = to_rows("vertices", vertices);
        const auto t = to_triangles(triangles);
        const auto p = to_rows("origins", origins);
        const auto n = to_rows("normals", normals);
        std::vector<double> result;
        {
          py::gil_scoped_release release;  // pure C++ from here; Blender's other Python threads may run
          result = bake_thickness(v, t, p, n, o);
        }
        py::array_t<double> out(static_cast<py::ssize_t>(result.size()));
        std::copy(result.begin(), result.end(), out.mutable_data());
        return out;
      },
      "vertices"_a, "triangles"_a, "origins"_a, "normals"_a, "cone_angle"_a = defaults.cone_angle,
      "rays"_a = defaults.rays, "max_distance"_a = defaults.max_distance, "seed"_a = defaults.seed,
      "Local thickness (scene units) at each origin: the mean distance, over `rays` rays in a cone of half angle\n"
      "`cone_angle` degrees around -normal, to where each ray exits the closed mesh (vertices (n, 3) float,\n"
      "triangles (m, 3) int, counter-clockwise from outside). Rays that exit nowhere within max_distance\n"
      "(0: the bounding-box diagonal) are ignored; an origin none of whose rays exits gets max_distance.\n"
      "Returns an (len(origins),) float64 array. Deterministic for a seed. See core/include/oss/thickness.h.");
  def(
      m, "validate_thickness_options",
      [](const Number& cone_angle, const Integer& rays, const Number& max_distance, const Integer& seed) {
        options_of(cone_angle, rays, max_distance, seed);
      },
      "cone_angle"_a = defaults.cone_angle, "rays"_a = defaults.rays, "max_distance"_a = defaults.max_distance,
      "seed"_a = defaults.seed,
      "Raises ValueError (naming the option and its range) if bake_thickness would refuse these options.");
}

}  // namespace oss::py_bind
