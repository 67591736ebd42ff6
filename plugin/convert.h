// Conversions between Python objects and the core's types.
//
// Every binding takes its arguments as py::handle / py::object and converts
// them here, so that no bad argument reaches pybind11's own casters, whose
// TypeError lists every signature over many lines without naming the
// argument. A bad argument raises one line that starts with the argument's
// name (`what`) and says what was expected:
// - a number is a real Python number or numpy real scalar (numbers.Real,
//   int included); bool, complex, str, bytes and None are not (TypeError);
// - a flag is a bool or numpy.bool_, not 0 or 1 (TypeError);
// - a name is a str (TypeError); before it reaches the core, control
//   characters and backslashes are escaped as Python's repr() does (no
//   valid name holds either), so the core's message quoting it is neither
//   cut at a NUL nor split by a newline;
// - a 3-vector or an array holds real numbers: numpy dtype kinds i, u, f.
//   Arrays of bool, complex, str, bytes or objects are refused (ValueError,
//   as numpy's own conversions of values are), the rest converted to
//   float64 in C order;
// - values out of range (NaN, Inf, negative distances, zero directions) are
//   ValueErrors that show the value (shortest text that reads back as it,
//   as the core's messages) and, in arrays, its row.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "oss/models.h"
#include "oss/params.h"

namespace oss::py_bind {

namespace py = pybind11;

// --- argument types ------------------------------------------------------

// The types of the bindings' arguments: each accepts any object (the
// conversions below check it and name the argument), and shows in the
// signatures that pybind11 writes into docstrings the type expected
// (handle_type_name below).
inline bool any_object(PyObject*) { return true; }

#define OSS_PY_ARGUMENT(Name)                         \
  class Name : public py::object {                    \
   public:                                            \
    PYBIND11_OBJECT_DEFAULT(Name, object, any_object) \
  };

OSS_PY_ARGUMENT(Number)         // float
OSS_PY_ARGUMENT(Flag)           // bool
OSS_PY_ARGUMENT(Integer)        // int
OSS_PY_ARGUMENT(Text)           // str
OSS_PY_ARGUMENT(TextOrNone)     // str | None
OSS_PY_ARGUMENT(Vector)         // tuple[float, float, float]
OSS_PY_ARGUMENT(Colour)         // a colour parameter: (r, g, b) or a grey number
OSS_PY_ARGUMENT(ArrayLike)      // numpy.typing.ArrayLike
OSS_PY_ARGUMENT(ArrayOrNone)    // numpy.typing.ArrayLike | None
OSS_PY_ARGUMENT(NumberOrArray)  // float | numpy.typing.ArrayLike
OSS_PY_ARGUMENT(MaterialArg)    // oss.Material
OSS_PY_ARGUMENT(LightList)      // list[oss.Light]
OSS_PY_ARGUMENT(ParamArg)       // a value of a table parameter

#undef OSS_PY_ARGUMENT

// --- messages ------------------------------------------------------------

// The type of an object as Python names it ("str", "numpy.ndarray").
std::string type_name(py::handle obj);
// A number as the core's messages show it: the shortest of %.6g .. %.17g
// that reads back as v.
std::string fmt_real(double v);
std::string fmt_vec3(const Vec3& v);
// s with backslashes and control characters escaped as Python's repr() does
// (\\, \n, \x00, ...): safe inside a one-line message.
std::string escaped(std::string_view s);
// TypeError "<what>: expected <expected>, got <type of obj>".
[[noreturn]] void type_error(std::string_view what, std::string_view expected, py::handle obj);

// --- scalars -------------------------------------------------------------

// Whether obj is a real number as defined above.
bool is_real_number(py::handle obj);
// Any real number (NaN and Inf included).
double to_real(std::string_view what, py::handle obj);
// A distance: >= 0, not NaN; Inf is allowed (the formulas take a light at
// infinity). `unit` goes into the message.
double to_distance(std::string_view what, py::handle obj, std::string_view unit);
// A cosine in [-1, 1].
double to_cosine(std::string_view what, py::handle obj);
bool to_bool(std::string_view what, py::handle obj);
// A Python int or numpy integer (not bool) that fits in an int; ValueError
// "<what> = <value> is out of range: expected <range>" otherwise.
int to_int(std::string_view what, py::handle obj, std::string_view range);
// An integer 0 <= v < 2**64.
std::uint64_t to_uint64(std::string_view what, py::handle obj);
// A str, escaped (see escaped()) for a lookup in the core.
std::string to_name(std::string_view what, py::handle obj);
// A str as it is (UTF-8), for text the core sanitises itself.
std::string to_text(std::string_view what, py::handle obj);
// A str without control characters (a file path, an OCIO view): ValueError
// otherwise, since a NUL would cut it short where the C APIs read it.
std::string to_plain_text(std::string_view what, py::handle obj);

// A path: a str or an os.PathLike whose os.fspath() is a str, without
// control characters (to_plain_text).
std::string to_path(std::string_view what, const py::handle& obj);

// An oss.Material (TypeError otherwise); the reference lives as long as obj.
const Material& to_material(std::string_view what, py::handle obj);
// A list or tuple of oss.Light.
std::vector<Light> to_lights(std::string_view what, py::handle obj);

// --- parameters ----------------------------------------------------------

// A value for the table parameter `name`: a number, a bool (Bool parameters
// only), a str (a choice name; "true"/"false" for a Bool), or a 3-sequence
// (a colour). Errors name the parameter; the core checks type and range.
ParamValue to_param_value(std::string_view name, const py::handle& obj);
// A parameter value as a Python object (float, (r, g, b) tuple, str; Bool -> bool).
py::object from_param_value(const ParamInfo& info, const ParamValue& v);
// A table parameter's value checked by the core (set_param) and returned.
double param_real(std::string_view name, const py::handle& obj);

// Builds a material from an optional preset (None or a preset name; '' is
// an unknown preset) and keyword arguments.
Material material_from_kwargs(const py::handle& preset, const py::kwargs& kwargs);

// --- vectors and arrays --------------------------------------------------

// A 3-vector from a sequence or array of 3 real numbers (not str or bytes);
// ValueError naming `what`. Not checked for finiteness.
Vec3 to_vec3(std::string_view what, const py::handle& obj);
// A 3-vector of finite numbers.
Vec3 to_finite_vec3(std::string_view what, const py::handle& obj);
// A direction: finite, and long enough for the core to normalise (the
// models' safe_normalize() would otherwise take a fallback).
Vec3 to_direction(std::string_view what, const py::handle& obj);
// The problem of a direction, or "" (ValueError text without the name).
std::string direction_problem(const Vec3& v);
py::tuple to_tuple(const Vec3& v);

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
// An array of real numbers (a numpy array, a number or a nested sequence)
// as float64 in C order; `expected` says what the caller takes ("an (n, 3)
// array of numbers") for the message.
DoubleArray to_real_array(std::string_view what, const py::handle& obj, std::string_view expected);
std::string shape_of(const py::array& a);

// What every row of a point array must be.
// finite: finite numbers; direction: a non-zero direction (is_direction);
// irradiance: finite numbers >= 0 (an irradiance, W m^-2 per channel).
enum class RowCheck { finite, direction, irradiance };

// A float64 array of shape (n, 3) or (3,) (broadcast to every point), kept
// alive while the view is used.
struct PointArray {
  DoubleArray array;
  Vec3View view;
  std::size_t n = 1;
  bool single = false;
  std::string what;
  RowCheck check = RowCheck::finite;

  // Whether row i passes `check`; no Python calls (safe without the GIL).
  bool row_ok(std::size_t i) const noexcept;
  // The first row in [begin, end) that fails `check`, or end (the same
  // test as row_ok(), in a loop the compiler keeps tight).
  std::size_t first_bad(std::size_t begin, std::size_t end) const noexcept;
  // The ValueError of row i, naming the argument and the row.
  [[noreturn]] void raise_row(std::size_t i) const;
};
// Checks the shape and dtype, and the one row of a (3,) array. The rows of an
// (n, 3) array are left to the caller (first_bad()), which checks them chunk by
// chunk just before it evaluates them, so that a batch is read from memory
// once (a separate pass would cost a fifth of a batch's time).
PointArray to_points(std::string_view what, const py::handle& obj, RowCheck check);

// --- argument lists ------------------------------------------------------

// The keyword names of a binding (in order; the first `required` have no
// default), as pybind11's py::arg / py::arg_v declare them.
struct Signature {
  std::vector<std::string> names;
  std::size_t required = 0;
  bool any_keywords = false;  // takes **kwargs (Material)
};

namespace signature_detail {
inline void add(Signature& s, const py::arg_v& a) { s.names.emplace_back(a.name); }
inline void add(Signature& s, const py::arg& a) {
  s.names.emplace_back(a.name);
  ++s.required;
}
inline void add(Signature&, const char*) {}  // a docstring
}  // namespace signature_detail

template <class... Extra>
Signature signature_of(const Extra&... extra) {
  Signature s;
  (signature_detail::add(s, extra), ...);
  return s;
}

// Raises the one-line TypeError of a call that a binding's argument list does
// not accept: a missing, extra, repeated or unknown argument, or (self_type
// given: a method) a first argument that is not a self_type. `func` is the
// name Python shows ("P", "OssModel.radiance", "Light").
[[noreturn]] void raise_call_error(const std::string& func, const Signature& s, const py::args& args,
                                   const py::kwargs& kwargs, py::handle self_type);

// def() and def_init() define a binding as pybind11's def() does, and beside
// it an overload taking any argument list: pybind11 calls that one only when
// the real one does not accept the call, so the caller sees one line naming
// the argument in place of pybind11's multi-line list of signatures.
template <class Func, class... Extra>
void def(py::module_& m, const char* name, Func&& f, const Extra&... extra) {
  m.def(name, std::forward<Func>(f), extra...);
  const Signature s = signature_of(extra...);
  const std::string func(name);
  m.def(
      name, [s, func](const py::args& args, const py::kwargs& kwargs) { raise_call_error(func, s, args, kwargs, {}); },
      "Any other argument list raises a one-line TypeError naming the argument.");
}

template <class T, class Func, class... Extra>
void def(py::class_<T>& cls, const char* name, Func&& f, const Extra&... extra) {
  cls.def(name, std::forward<Func>(f), extra...);
  const Signature s = signature_of(extra...);
  const std::string func = py::str(cls.attr("__name__")).cast<std::string>() + "." + name;
  cls.def(
      name,
      [s, func](const py::args& args, const py::kwargs& kwargs) {
        raise_call_error(func, s, args, kwargs, py::type::of<T>());
      },
      "Any other argument list raises a one-line TypeError naming the argument.");
}

// (A factory that takes **kwargs: set any_keywords with def_init_rejects().)
template <class T>
void def_init_rejects(py::class_<T>& cls, const Signature& s) {
  const std::string func = py::str(cls.attr("__name__")).cast<std::string>();
  cls.def(py::init([s, func](const py::args& args, const py::kwargs& kwargs) -> T {
            raise_call_error(func, s, args, kwargs, {});
          }),
          "Any other argument list raises a one-line TypeError naming the argument.");
}

template <class T, class Factory, class... Extra>
void def_init(py::class_<T>& cls, Factory&& f, const Extra&... extra) {
  cls.def(py::init(std::forward<Factory>(f)), extra...);
  def_init_rejects(cls, signature_of(extra...));
}

}  // namespace oss::py_bind

namespace pybind11::detail {
#define OSS_PY_ARGUMENT_NAME(Name, text)           \
  template <>                                      \
  struct handle_type_name<oss::py_bind::Name> {    \
    static constexpr auto name = const_name(text); \
  };
OSS_PY_ARGUMENT_NAME(Number, "float")
OSS_PY_ARGUMENT_NAME(Flag, "bool")
OSS_PY_ARGUMENT_NAME(Integer, "int")
OSS_PY_ARGUMENT_NAME(Text, "str")
OSS_PY_ARGUMENT_NAME(TextOrNone, "str | None")
OSS_PY_ARGUMENT_NAME(Vector, "tuple[float, float, float]")
OSS_PY_ARGUMENT_NAME(Colour, "tuple[float, float, float] | float")
OSS_PY_ARGUMENT_NAME(ArrayLike, "numpy.typing.ArrayLike")
OSS_PY_ARGUMENT_NAME(ArrayOrNone, "numpy.typing.ArrayLike | None")
OSS_PY_ARGUMENT_NAME(NumberOrArray, "float | numpy.typing.ArrayLike")
OSS_PY_ARGUMENT_NAME(MaterialArg, "oss.Material")
OSS_PY_ARGUMENT_NAME(LightList, "list[oss.Light]")
OSS_PY_ARGUMENT_NAME(ParamArg, "float | tuple[float, float, float] | str | bool")
#undef OSS_PY_ARGUMENT_NAME
}  // namespace pybind11::detail
