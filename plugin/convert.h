// Conversions between Python objects and the core's types.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>

#include "oss/models.h"
#include "oss/params.h"

namespace oss::py_bind {

namespace py = pybind11;

// A Python number, bool, string or 3-sequence as a parameter value; errors
// (ValueError) name the parameter.
ParamValue to_param_value(std::string_view name, const py::handle& obj);
// A parameter value as a Python object (float, (r, g, b) tuple, str; Bool -> bool).
py::object from_param_value(const ParamInfo& info, const ParamValue& v);

// Builds a material from an optional preset and keyword arguments.
Material material_from_kwargs(const std::string& preset, const py::kwargs& kwargs);

// A 3-vector from a Python 3-sequence; `what` names the argument in errors.
Vec3 to_vec3(std::string_view what, const py::handle& obj);
py::tuple to_tuple(const Vec3& v);

// A float64 array of shape (n, 3) or (3,) (broadcast to every point), kept
// alive while the view is used.
struct PointArray {
  py::array_t<double, py::array::c_style | py::array::forcecast> array;
  Vec3View view;
  std::size_t n = 1;
  bool single = false;
};
PointArray to_points(std::string_view what, const py::handle& obj);

}  // namespace oss::py_bind
