#include "convert.h"

#include <cmath>
#include <stdexcept>

namespace oss::py_bind {

Vec3 to_vec3(std::string_view what, const py::handle& obj) {
  if (py::isinstance<py::str>(obj) || (!py::isinstance<py::sequence>(obj) && !py::isinstance<py::array>(obj)))
    throw py::value_error(std::string(what) + ": expected a sequence of 3 numbers");
  const py::sequence seq = py::reinterpret_borrow<py::sequence>(obj);
  if (py::len(seq) != 3)
    throw py::value_error(std::string(what) + ": expected 3 numbers, got " +
                          std::to_string(py::len(seq)));
  Vec3 v;
  for (int i = 0; i < 3; ++i) {
    try {
      v[i] = seq[static_cast<std::size_t>(i)].cast<double>();
    } catch (const py::cast_error&) {
      throw py::value_error(std::string(what) + ": element " + std::to_string(i) +
                            " is not a number");
    }
  }
  return v;
}

py::tuple to_tuple(const Vec3& v) { return py::make_tuple(v.x, v.y, v.z); }

ParamValue to_param_value(std::string_view name, const py::handle& obj) {
  if (py::isinstance<py::str>(obj)) return obj.cast<std::string>();
  if (py::isinstance<py::bool_>(obj)) return obj.cast<bool>() ? 1.0 : 0.0;
  if (py::isinstance<py::sequence>(obj) || py::isinstance<py::array>(obj)) {
    if (py::isinstance<py::array>(obj) && py::reinterpret_borrow<py::array>(obj).ndim() == 0)
      return obj.cast<double>();
    return to_vec3("parameter '" + std::string(name) + "'", obj);
  }
  try {
    return obj.cast<double>();
  } catch (const py::cast_error&) {
    throw py::value_error("parameter '" + std::string(name) +
                          "': expected a number, a colour (r, g, b) or a choice name, got " +
                          std::string(py::str(py::type::of(obj).attr("__name__"))));
  }
}

py::object from_param_value(const ParamInfo& info, const ParamValue& v) {
  if (auto* c = std::get_if<Vec3>(&v)) return to_tuple(*c);
  if (auto* s = std::get_if<std::string>(&v)) return py::str(*s);
  const double x = std::get<double>(v);
  if (info.type == ParamType::Bool) return py::bool_(x != 0.0);
  return py::float_(x);
}

Material material_from_kwargs(const std::string& preset, const py::kwargs& kwargs) {
  ParamList list;
  for (const auto& [key, value] : kwargs) {
    const std::string name = key.cast<std::string>();
    list.emplace_back(name, to_param_value(name, value));
  }
  return make_material(preset, list);
}

PointArray to_points(std::string_view what, const py::handle& obj) {
  PointArray out;
  try {
    out.array = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  } catch (const py::error_already_set&) {
    out.array = {};
  }
  if (!out.array) throw py::value_error(std::string(what) + ": expected an array of numbers");
  const auto& a = out.array;
  if (a.ndim() == 1 && a.shape(0) == 3) {
    out.single = true;
    out.n = 1;
    out.view = {a.data(), 0, 1};  // point stride 0: the same vector for every point
  } else if (a.ndim() == 2 && a.shape(1) == 3) {
    out.n = static_cast<std::size_t>(a.shape(0));
    out.view = {a.data(), 3, 1};
  } else {
    std::string shape = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(a.shape(i));
    throw py::value_error(std::string(what) + ": expected shape (n, 3) or (3,), got " + shape +
                          (a.ndim() == 1 ? ",)" : ")"));
  }
  return out;
}

}  // namespace oss::py_bind
