// Conversions between Python objects and the core's types (see convert.h).
#include "convert.h"

#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "oss/format.h"
#include "oss/presets.h"

namespace oss::py_bind {
namespace {

// Python types looked up once and kept for the life of the process (never
// released: a static py::object would be released after the interpreter).
py::handle python_type(const char* module, const char* name) {
  return py::object(py::module_::import(module).attr(name)).release();
}

py::handle numbers_real() {
  static const py::handle t = python_type("numbers", "Real");
  return t;
}

py::handle numbers_integral() {
  static const py::handle t = python_type("numbers", "Integral");
  return t;
}

py::handle numpy_bool() {
  static const py::handle t = python_type("numpy", "bool_");
  return t;
}

bool is_instance(py::handle obj, py::handle type) {
  const int r = PyObject_IsInstance(obj.ptr(), type.ptr());
  if (r < 0) throw py::error_already_set();
  return r == 1;
}

bool is_bool(py::handle obj) { return PyBool_Check(obj.ptr()) || is_instance(obj, numpy_bool()); }

bool is_text(py::handle obj) {
  return PyUnicode_Check(obj.ptr()) || PyBytes_Check(obj.ptr()) || PyByteArray_Check(obj.ptr());
}

// A 0-d numpy array of real numbers (np.array(1.5)) counts as a number.
bool is_real_scalar_array(py::handle obj) {
  if (!py::isinstance<py::array>(obj)) return false;
  const auto a = py::reinterpret_borrow<py::array>(obj);
  const char kind = a.dtype().kind();
  return a.ndim() == 0 && (kind == 'i' || kind == 'u' || kind == 'f');
}

bool is_integer(py::handle obj) {
  if (is_bool(obj)) return false;
  return PyLong_Check(obj.ptr()) || is_instance(obj, numbers_integral());
}

// str(obj), escaped and cut to a length a message can show.
std::string shown(py::handle obj) {
  std::string s;
  try {
    s = escaped(py::str(obj).cast<std::string>());
  } catch (const py::error_already_set&) {  // an int of more digits than Python converts
    return "(a " + type_name(obj) + " too long to show)";
  }
  if (s.size() > 60) s = s.substr(0, 40) + "..." + s.substr(s.size() - 10);
  return s;
}

[[noreturn]] void value_error(const std::string& msg) { throw py::value_error(msg); }

std::string row_name(std::string_view what, std::size_t i, bool single) {
  return single ? std::string(what) : std::string(what) + "[" + std::to_string(i) + "]";
}

std::string utf8(std::string_view what, py::handle obj) {
  Py_ssize_t size = 0;
  const char* data = PyUnicode_AsUTF8AndSize(obj.ptr(), &size);
  if (!data) {
    PyErr_Clear();
    value_error(std::string(what) + ": not encodable as UTF-8 (a lone surrogate?)");
  }
  return std::string(data, static_cast<std::size_t>(size));
}

}  // namespace

// --- messages ------------------------------------------------------------

std::string type_name(py::handle obj) {
  const py::handle type = py::type::handle_of(obj);
  const std::string name = py::str(type.attr("__qualname__")).cast<std::string>();
  const std::string module = py::str(type.attr("__module__")).cast<std::string>();
  return module == "builtins" ? name : module + "." + name;
}

std::string fmt_real(double v) { return oss::fmt(v); }

std::string fmt_vec3(const Vec3& v) { return oss::fmt(v); }

std::string escaped(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    char buf[8];
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c < 0x20 || c == 0x7f) {
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else if (c == 0xc2 && i + 1 < s.size() && static_cast<unsigned char>(s[i + 1]) == 0x85) {
      out += "\\x85";  // U+0085, a line break to str.splitlines()
      ++i;
    } else if (c == 0xe2 && i + 2 < s.size() && static_cast<unsigned char>(s[i + 1]) == 0x80 &&
               (static_cast<unsigned char>(s[i + 2]) == 0xa8 || static_cast<unsigned char>(s[i + 2]) == 0xa9)) {
      out += static_cast<unsigned char>(s[i + 2]) == 0xa8 ? "\\u2028" : "\\u2029";  // line, paragraph separators
      i += 2;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

void type_error(std::string_view what, std::string_view expected, py::handle obj) {
  throw py::type_error(std::string(what) + ": expected " + std::string(expected) + ", got " + type_name(obj));
}

// --- scalars -------------------------------------------------------------

bool is_real_number(py::handle obj) {
  if (PyBool_Check(obj.ptr())) return false;
  if (PyFloat_Check(obj.ptr()) || PyLong_Check(obj.ptr())) return true;
  if (is_real_scalar_array(obj)) return true;
  return !is_instance(obj, numpy_bool()) && is_instance(obj, numbers_real());
}

double to_real(std::string_view what, py::handle obj) {
  if (!is_real_number(obj)) type_error(what, "a real number", obj);
  const double v = PyFloat_AsDouble(obj.ptr());
  if (v == -1.0 && PyErr_Occurred()) {
    PyErr_Clear();
    value_error(std::string(what) + " = " + shown(obj) + " is out of range: expected a number that fits a double");
  }
  return v;
}

double to_distance(std::string_view what, py::handle obj, std::string_view unit) {
  const double v = to_real(what, obj);
  if (!(v >= 0.0))  // NaN fails
    value_error(std::string(what) + " = " + fmt_real(v) + ": expected a distance " + std::string(what) + " >= 0 (" +
                std::string(unit) + ")");
  return v;
}

double to_cosine(std::string_view what, py::handle obj) {
  const double v = to_real(what, obj);
  if (!(v >= -1.0 && v <= 1.0))  // NaN fails
    value_error(std::string(what) + " = " + fmt_real(v) + ": expected a cosine, -1 <= " + std::string(what) + " <= 1");
  return v;
}

bool to_bool(std::string_view what, py::handle obj) {
  if (!is_bool(obj)) type_error(what, "True or False", obj);
  return PyObject_IsTrue(obj.ptr()) == 1;
}

int to_int(std::string_view what, py::handle obj, std::string_view range) {
  if (!is_integer(obj)) type_error(what, "an integer", obj);
  const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(obj.ptr()));
  if (!index) throw py::error_already_set();
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
  if (overflow || v < INT_MIN || v > INT_MAX)
    value_error(std::string(what) + " = " + shown(index) + " is out of range: expected " + std::string(range));
  return static_cast<int>(v);
}

std::uint64_t to_uint64(std::string_view what, py::handle obj) {
  if (!is_integer(obj)) type_error(what, "an integer", obj);
  const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(obj.ptr()));
  if (!index) throw py::error_already_set();
  const unsigned long long v = PyLong_AsUnsignedLongLong(index.ptr());
  if (v == static_cast<unsigned long long>(-1) && PyErr_Occurred()) {  // negative or >= 2**64
    PyErr_Clear();
    value_error(std::string(what) + " = " + shown(index) +
                " is out of range: expected an integer 0 <= " + std::string(what) + " < 2**64");
  }
  return v;
}

std::string to_text(std::string_view what, py::handle obj) {
  if (!PyUnicode_Check(obj.ptr())) type_error(what, "a str", obj);
  return utf8(what, obj);
}

std::string to_name(std::string_view what, py::handle obj) { return escaped(to_text(what, obj)); }

std::string to_plain_text(std::string_view what, py::handle obj) {
  std::string s = to_text(what, obj);
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f)
      value_error(std::string(what) + " = '" + escaped(s) + "': expected text without control characters");
  }
  return s;
}

std::string to_path(std::string_view what, const py::handle& obj) {
  if (!PyUnicode_Check(obj.ptr()) && py::hasattr(obj, "__fspath__")) {
    const py::object path = py::module_::import("os").attr("fspath")(obj);
    if (!PyUnicode_Check(path.ptr())) type_error(what, "a str or os.PathLike of str", path);
    return to_plain_text(what, path);
  }
  if (!PyUnicode_Check(obj.ptr())) type_error(what, "a str or os.PathLike", obj);
  return to_plain_text(what, obj);
}

const Material& to_material(std::string_view what, py::handle obj) {
  if (!py::isinstance<Material>(obj)) type_error(what, "an oss.Material", obj);
  return obj.cast<const Material&>();
}

std::vector<Light> to_lights(std::string_view what, py::handle obj) {
  if (is_text(obj) || !(PyList_Check(obj.ptr()) || PyTuple_Check(obj.ptr())))
    type_error(what, "a list of oss.Light", obj);
  const auto seq = py::reinterpret_borrow<py::sequence>(obj);
  std::vector<Light> out;
  out.reserve(py::len(seq));
  for (std::size_t j = 0; j < py::len(seq); ++j) {
    const py::object item = seq[j];
    if (!py::isinstance<Light>(item))
      type_error(std::string(what) + "[" + std::to_string(j) + "]", "an oss.Light", item);
    out.push_back(item.cast<const Light&>());
  }
  return out;
}

// --- parameters ----------------------------------------------------------

ParamValue to_param_value(std::string_view name, const py::handle& obj) {
  const ParamInfo& info = param_info(name);  // an unknown name: the core's message
  const std::string who = "parameter '" + std::string(name) + "'";
  if (PyUnicode_Check(obj.ptr())) return to_name(who, obj);  // a choice; the core says what it takes
  if (is_bool(obj)) {
    if (info.type == ParamType::Bool) return PyObject_IsTrue(obj.ptr()) == 1 ? 1.0 : 0.0;
  } else if (is_real_number(obj)) {
    return to_real(who, obj);
  } else if (!is_text(obj) && (py::isinstance<py::array>(obj) || PySequence_Check(obj.ptr()))) {
    return to_vec3(who, obj);
  }
  switch (info.type) {
    case ParamType::Float:
      type_error(who, "a real number", obj);
    case ParamType::Color:
      type_error(who, "a colour (r, g, b) or a real number", obj);
    case ParamType::Enum:
      type_error(who, "a choice name (str) or index", obj);
    case ParamType::Bool:
      break;
  }
  type_error(who, "True or False", obj);
}

py::object from_param_value(const ParamInfo& info, const ParamValue& v) {
  if (auto* c = std::get_if<Vec3>(&v)) return to_tuple(*c);
  if (auto* s = std::get_if<std::string>(&v)) return py::str(*s);
  const double x = std::get<double>(v);
  if (info.type == ParamType::Bool) return py::bool_(x != 0.0);
  return py::float_(x);
}

double param_real(std::string_view name, const py::handle& obj) {
  Material scratch;
  set_param(scratch, name, to_param_value(name, obj));
  return std::get<double>(get_param(scratch, name));
}

Material material_from_kwargs(const py::handle& preset, const py::kwargs& kwargs) {
  std::string name;
  if (!preset.is_none()) {
    if (!PyUnicode_Check(preset.ptr())) type_error("preset", "a preset name (str) or None", preset);
    name = to_name("preset", preset);
    if (name.empty()) find_preset(name);  // '' is no preset name: the core's message lists them
  }
  ParamList list;
  for (const auto& [key, value] : kwargs) {
    const std::string param = to_name("keyword", key);
    list.emplace_back(param, to_param_value(param, value));
  }
  return make_material(name, list);
}

// --- vectors and arrays --------------------------------------------------

std::string shape_of(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

DoubleArray to_real_array(std::string_view what, const py::handle& obj, std::string_view expected) {
  const std::string head = std::string(what) + ": expected " + std::string(expected) + ", got ";
  py::array raw;
  if (py::isinstance<py::array>(obj)) {
    raw = py::reinterpret_borrow<py::array>(obj);
  } else {
    if (is_text(obj) || obj.is_none() || is_bool(obj)) value_error(head + type_name(obj));
    raw = py::array::ensure(obj);  // numpy's conversion; a null array (error cleared) if it fails
    if (!raw) value_error(head + type_name(obj) + " (not an array)");
  }
  const char kind = raw.dtype().kind();
  if (kind != 'i' && kind != 'u' && kind != 'f')
    value_error(head + (py::isinstance<py::array>(obj) ? std::string("an array") : type_name(obj)) + " of dtype " +
                escaped(py::str(raw.dtype()).cast<std::string>()));
  DoubleArray out = DoubleArray::ensure(raw);
  if (!out) value_error(head + type_name(obj) + " (not convertible to float64)");
  return out;
}

Vec3 to_vec3(std::string_view what, const py::handle& obj) {
  const std::string expected = "a sequence of 3 real numbers";
  if (py::isinstance<py::array>(obj)) {
    const DoubleArray a = to_real_array(what, obj, "a sequence of 3 real numbers");
    if (a.ndim() != 1 || a.shape(0) != 3)
      value_error(std::string(what) + ": expected 3 numbers, got an array of shape " + shape_of(a));
    return {a.data()[0], a.data()[1], a.data()[2]};
  }
  if (is_text(obj) || !PySequence_Check(obj.ptr()) || PyDict_Check(obj.ptr()))
    value_error(std::string(what) + ": expected " + expected + ", got " + type_name(obj));
  const auto seq = py::reinterpret_borrow<py::sequence>(obj);
  const std::size_t n = py::len(seq);
  if (n != 3) value_error(std::string(what) + ": expected 3 numbers, got " + std::to_string(n));
  Vec3 v;
  for (std::size_t i = 0; i < 3; ++i) {
    const py::object item = seq[i];
    if (!is_real_number(item))
      value_error(std::string(what) + ": element " + std::to_string(i) + " is a " + type_name(item) +
                  ", expected a real number");
    v[static_cast<int>(i)] = to_real(what, item);
  }
  return v;
}

Vec3 to_finite_vec3(std::string_view what, const py::handle& obj) {
  const Vec3 v = to_vec3(what, obj);
  if (!all_finite(v)) value_error(std::string(what) + " = " + fmt_vec3(v) + ": expected finite numbers");
  return v;
}

namespace {

// The models normalise with safe_normalize(); where it would take its
// fallback (a zero vector, or a squared length that under- or overflows),
// a finite vector gives no direction. A squared length in (1e-200, 1e200) is
// well inside what it normalises (checked once, below), so most rows skip
// its square root and divisions: a tenth of the batch's time otherwise.
bool normalizes(const Vec3& v) { return all_finite(v) && safe_normalize(v, Vec3(0.0)) != Vec3(0.0); }

bool is_direction(const Vec3& v) {
  const double len2 = glm::dot(v, v);  // NaN for a NaN component: not in the range
  if (len2 > 1e-200 && len2 < 1e200) return true;
  return normalizes(v);
}

// The range above holds while safe_normalize() takes every squared length
// from 1e-200 to 1e200 (it cuts at 1e-300 and at overflow): checked when the
// module loads, so that a change of the core's cut cannot pass unseen.
const bool kDirectionRangeChecked = [] {
  if (!normalizes(Vec3(1.0000001e-100, 0.0, 0.0)) || !normalizes(Vec3(0.9999999e100, 0.0, 0.0)))
    throw std::logic_error("safe_normalize() refuses squared lengths in (1e-200, 1e200): update plugin/convert.cpp");
  return true;
}();

}  // namespace

std::string direction_problem(const Vec3& v) {
  if (!all_finite(v)) return "expected finite numbers";
  if (!is_direction(v))
    return "expected a direction: a non-zero vector whose squared length neither underflows nor overflows";
  return "";
}

Vec3 to_direction(std::string_view what, const py::handle& obj) {
  const Vec3 v = to_vec3(what, obj);
  const std::string problem = direction_problem(v);
  if (!problem.empty()) value_error(std::string(what) + " = " + fmt_vec3(v) + ": " + problem);
  return v;
}

py::tuple to_tuple(const Vec3& v) { return py::make_tuple(v.x, v.y, v.z); }

bool PointArray::row_ok(std::size_t i) const noexcept {
  const Vec3 v = view[i];
  if (check == RowCheck::irradiance) return all_finite(v) && v.x >= 0.0 && v.y >= 0.0 && v.z >= 0.0;
  return check == RowCheck::direction ? is_direction(v) : all_finite(v);
}

std::size_t PointArray::first_bad(std::size_t begin, std::size_t end) const noexcept {
  const double* p = view.data;
  const std::ptrdiff_t stride = view.point_stride;
  for (std::size_t i = begin; i < end; ++i) {
    const double* v = p + static_cast<std::ptrdiff_t>(i) * stride;
    if (check == RowCheck::finite) {
      // x * 0 is 0 for a finite x and NaN for NaN or Inf.
      if (!(v[0] * 0.0 + v[1] * 0.0 + v[2] * 0.0 == 0.0)) return i;
    } else if (check == RowCheck::irradiance) {
      if (!row_ok(i)) return i;
    } else {
      const double len2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
      if (!(len2 > 1e-200 && len2 < 1e200) && !row_ok(i)) return i;  // see is_direction()
    }
  }
  return end;
}

void PointArray::raise_row(std::size_t i) const {
  const Vec3 v = view[i];
  value_error(row_name(what, i, single) + " = " + fmt_vec3(v) + ": " +
              (check == RowCheck::direction    ? direction_problem(v)
               : check == RowCheck::irradiance ? std::string("expected finite numbers >= 0 (an irradiance, W m^-2)")
                                               : std::string("expected finite numbers")));
}

PointArray to_points(std::string_view what, const py::handle& obj, RowCheck check) {
  PointArray out;
  out.what = std::string(what);
  out.check = check;
  out.array = to_real_array(what, obj, "an (n, 3) or (3,) array of real numbers");
  const auto& a = out.array;
  if (a.ndim() == 1 && a.shape(0) == 3) {
    out.single = true;
    out.n = 1;
    out.view = {a.data(), 0, 1};  // point stride 0: the same vector for every point
    if (!out.row_ok(0)) out.raise_row(0);
  } else if (a.ndim() == 2 && a.shape(1) == 3) {
    out.n = static_cast<std::size_t>(a.shape(0));
    out.view = {a.data(), 3, 1};
  } else {
    value_error(std::string(what) + ": expected shape (n, 3) or (3,), got " + shape_of(a));
  }
  return out;
}

// --- argument lists ------------------------------------------------------

void raise_call_error(const std::string& func, const Signature& s, const py::args& args, const py::kwargs& kwargs,
                      py::handle self_type) {
  std::string takes;
  for (const auto& n : s.names) takes += (takes.empty() ? "" : ", ") + n;
  if (s.any_keywords) takes += takes.empty() ? "**params" : ", **params";
  const std::string head = func + "(): ";
  std::size_t first = 0;
  if (self_type) {
    if (args.empty() || !is_instance(args[0], self_type))
      throw py::type_error(head + "self: expected an oss." + py::str(self_type.attr("__name__")).cast<std::string>() +
                           ", got " + (args.empty() ? std::string("nothing") : type_name(args[0])));
    first = 1;
  }
  const std::size_t positional = args.size() - first;
  if (positional > s.names.size())
    throw py::type_error(head + "takes at most " + std::to_string(s.names.size()) + " positional argument" +
                         (s.names.size() == 1 ? "" : "s") + " (" + takes + "), got " + std::to_string(positional));
  for (const auto& [key, value] : kwargs) {
    const std::string name = escaped(py::str(key).cast<std::string>());
    std::size_t i = 0;
    while (i < s.names.size() && s.names[i] != name) ++i;
    if (i == s.names.size() && !s.any_keywords)
      throw py::type_error(head + "unexpected keyword argument '" + name + "' (takes " + takes + ")");
    if (i < positional) throw py::type_error(head + "argument '" + name + "' given by position and by keyword");
  }
  for (std::size_t i = positional; i < s.required; ++i)
    if (!kwargs.contains(py::str(s.names[i])))
      throw py::type_error(head + "missing argument '" + s.names[i] + "' (takes " + takes + ")");
  throw py::type_error(head + "invalid argument list (takes " + takes + ")");
}

}  // namespace oss::py_bind
