// The project's one file writer (oss/output_files.h) for Python:
// oss.write_file_atomic(path, data) and oss.write_file_set(files), which the
// add-on's Export GLSL uses. A regular file is replaced atomically, a symlink
// written through, a device or FIFO written into, a socket or block device
// refused; a new file's mode is 0666 less the umask. A failure raises OSError
// (FileNotFoundError, PermissionError, ... by its errno, with errno, strerror
// and filename set, as Python's own open() raises), the earlier files kept.
#include <cerrno>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "bindings.h"
#include "convert.h"
#include "oss/output_files.h"

namespace oss::py_bind {
namespace {

// A file's path: to_path, and a file's, not a folder's.
std::string file_path(const std::string& what, const py::handle& obj) {
  const std::string path = to_path(what, obj);
  if (path.empty() || path.back() == '/')
    throw py::value_error(what + " = '" + escaped(path) + "': expected the path of a file, not a folder");
  return path;
}

// The bytes to write: bytes, bytearray, or a str (written as UTF-8).
std::string data_of(const std::string& what, const py::handle& obj) {
  if (PyBytes_Check(obj.ptr())) return std::string(py::reinterpret_borrow<py::bytes>(obj));
  if (PyByteArray_Check(obj.ptr()))
    return std::string(PyByteArray_AsString(obj.ptr()), static_cast<std::size_t>(PyByteArray_Size(obj.ptr())));
  if (PyUnicode_Check(obj.ptr())) return to_text(what, obj);
  type_error(what, "bytes, bytearray or str", obj);
}

// Writes without the GIL (a FIFO blocks until it is read); an OutputError
// becomes OSError(errno, strerror, filename), or OSError(message) for a
// refused kind of file (no errno).
void write(const std::vector<std::pair<std::string, std::string>>& files) {
  try {
    py::gil_scoped_release unlocked;
    write_file_set(files);
  } catch (const OutputError& e) {
    const py::object os_error = py::reinterpret_borrow<py::object>(PyExc_OSError);
    const py::object exc = e.err == 0 ? os_error(e.what()) : os_error(e.err, std::strerror(e.err), e.path);
    PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(exc.ptr())), exc.ptr());
    throw py::error_already_set();
  }
}

}  // namespace

void bind_files(py::module_& m) {
  using namespace pybind11::literals;
  def(
      m, "write_file_atomic",
      [](const py::object& path, const py::object& data) {
        const std::string file = file_path("path", path);
        write({{file, data_of("data", data)}});
      },
      "path"_a, "data"_a,
      "Writes data (bytes, bytearray, or str as UTF-8) to path as the project writes every file: a regular "
      "file (or none) through a temporary file beside it, flushed and renamed over it (its mode kept; a new "
      "file's 0666 less the umask); a symlink written through; a character device or FIFO written into; a "
      "socket or block device refused. A failure raises OSError and keeps the earlier file.");
  def(
      m, "write_file_set",
      [](const py::object& files) {
        if (!PyList_Check(files.ptr()) && !PyTuple_Check(files.ptr()))
          type_error("files", "a list of (path, data) pairs", files);
        std::vector<std::pair<std::string, std::string>> set;
        const py::sequence items = py::reinterpret_borrow<py::sequence>(files);
        for (std::size_t i = 0; i < items.size(); ++i) {
          const std::string what = "files[" + std::to_string(i) + "]";
          const py::object item = items[i];
          if (!PyTuple_Check(item.ptr()) || PyTuple_Size(item.ptr()) != 2)
            type_error(what, "a (path, data) pair", item);
          const py::tuple pair = py::reinterpret_borrow<py::tuple>(item);
          set.emplace_back(file_path(what + "[0]", pair[0]), data_of(what + "[1]", pair[1]));
        }
        write(set);
      },
      "files"_a,
      "Writes a list of (path, data) pairs all or nothing, each as write_file_atomic() writes one; a failure "
      "raises OSError and leaves every earlier file as it was.");
}

}  // namespace oss::py_bind
