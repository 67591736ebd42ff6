// Every exception the module raises reaches Python whole. pybind11 makes a
// C++ exception's what() a Python str with PyErr_SetString, which decodes it
// as UTF-8: a message quoting a file's raw bytes (a Latin-1 or UTF-16 preset
// file) is no valid UTF-8, and the str came out empty. This translator
// rethrows such an exception as the same type with the bytes that are not
// UTF-8 written \xNN (oss::escape_non_utf8), and every exception goes on to
// pybind11's own translation, so the Python types stay pybind11's
// (ValueError for std::invalid_argument, RuntimeError for
// std::runtime_error, ...). It is registered in pybind11's shared list, not
// the module-local one: pybind11 hands a translator's rethrown exception only
// to the later translators of the same list, and its default translation is
// the last of the shared list. (It changes no message that is valid UTF-8,
// of this module or another.)
#include "bindings.h"
#include "oss/message_text.h"

namespace oss::py_bind {
namespace {

namespace py = pybind11;

// Called inside a catch block of e: throws e again, escaped where it must be.
template <class E>
[[noreturn]] void again(const E& e) {
  if (!is_utf8(e.what())) throw E(escape_non_utf8(e.what()));
  throw;
}

// If p holds one of Es (tried in order: a derived type before its base),
// throws it again escaped; else returns.
template <class E, class... Es>
void again_if(const std::exception_ptr& p) {
  try {
    std::rethrow_exception(p);
  } catch (const E& e) {
    again(e);
  } catch (...) {
  }
  if constexpr (sizeof...(Es) > 0) again_if<Es...>(p);
}

// A type that again() cannot make from a message (pybind11's base of its
// own exceptions, or any library's type): std::runtime_error, escaped, as
// pybind11 makes RuntimeError of it; as it is where its message is UTF-8.
template <class E>
void escape_other(const std::exception_ptr& p) {
  try {
    std::rethrow_exception(p);
  } catch (const E& e) {
    if (!is_utf8(e.what())) throw std::runtime_error(escape_non_utf8(e.what()));
    throw;
  } catch (...) {
  }
}

void translate(std::exception_ptr p) {
  if (!p) return;
  try {
    std::rethrow_exception(p);
  } catch (const py::error_already_set&) {
    throw;  // already a Python exception
  } catch (const std::bad_alloc&) {
    throw;
  } catch (...) {
  }
  // pybind11's types first: each is also a std::runtime_error.
  again_if<py::value_error, py::type_error, py::index_error, py::key_error, py::attribute_error, py::import_error,
           py::buffer_error, py::stop_iteration, py::cast_error, py::reference_cast_error>(p);
  escape_other<py::builtin_exception>(p);
  again_if<std::invalid_argument, std::domain_error, std::length_error, std::out_of_range, std::logic_error,
           std::range_error, std::overflow_error, std::underflow_error, std::runtime_error>(p);
  escape_other<std::exception>(p);
  std::rethrow_exception(p);  // not a std::exception: pybind11's own translation
}

}  // namespace

void bind_errors(py::module_&) { py::register_exception_translator(&translate); }

}  // namespace oss::py_bind
