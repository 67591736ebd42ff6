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

void translate(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const py::error_already_set&) {
    throw;  // already a Python exception
  } catch (const py::value_error& e) {
    again(e);
  } catch (const py::type_error& e) {
    again(e);
  } catch (const py::index_error& e) {
    again(e);
  } catch (const py::key_error& e) {
    again(e);
  } catch (const py::attribute_error& e) {
    again(e);
  } catch (const py::import_error& e) {
    again(e);
  } catch (const py::buffer_error& e) {
    again(e);
  } catch (const py::stop_iteration& e) {
    again(e);
  } catch (const py::cast_error& e) {
    again(e);
  } catch (const py::reference_cast_error& e) {
    again(e);
  } catch (const py::builtin_exception& e) {
    if (!is_utf8(e.what())) throw std::runtime_error(escape_non_utf8(e.what()));
    throw;
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::invalid_argument& e) {
    again(e);
  } catch (const std::domain_error& e) {
    again(e);
  } catch (const std::length_error& e) {
    again(e);
  } catch (const std::out_of_range& e) {
    again(e);
  } catch (const std::logic_error& e) {
    again(e);
  } catch (const std::range_error& e) {
    again(e);
  } catch (const std::overflow_error& e) {
    again(e);
  } catch (const std::underflow_error& e) {
    again(e);
  } catch (const std::runtime_error& e) {
    again(e);
  } catch (const std::exception& e) {
    // Any other (a library's own exception type): pybind11 makes it RuntimeError too.
    if (!is_utf8(e.what())) throw std::runtime_error(escape_non_utf8(e.what()));
    throw;
  }
}

}  // namespace

void bind_errors(py::module_&) { py::register_exception_translator(&translate); }

}  // namespace oss::py_bind
