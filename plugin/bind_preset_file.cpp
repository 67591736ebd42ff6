// Preset files (oss/preset_file.h): oss.load_preset_file, oss.save_preset_file,
// oss.Material.from_file and the oss.PresetFile they return. A bad file is
// the core's one-line std::invalid_argument (ValueError) naming the file and
// the key; a failed write its std::runtime_error (RuntimeError) with the
// system's reason, the earlier file kept.
#include <string>

#include "bindings.h"
#include "convert.h"
#include "oss/preset_file.h"
#include "oss/presets.h"

namespace oss::py_bind {
namespace {

std::string mode_of(const py::handle& obj) {
  const std::string mode = to_name("mode", obj);
  mode_from_name(mode);  // throws "mode = '...': expected 'scene' or 'exact'" (a ValueError here)
  return mode;
}

// The fit metadata: a dict (written as JSON by Python's json module, which
// refuses NaN, Inf and objects it cannot write) or None.
std::string fit_text(const py::handle& fit) {
  if (fit.is_none()) return "";
  using namespace pybind11::literals;
  if (!PyDict_Check(fit.ptr())) type_error("fit", "a dict (JSON-compatible) or None", fit);
  try {
    // Compact, as the core writes "fit" back (fit_json of a file read).
    return py::module_::import("json")
        .attr("dumps")(fit, "allow_nan"_a = false, "ensure_ascii"_a = false, "separators"_a = py::make_tuple(",", ":"))
        .cast<std::string>();
  } catch (py::error_already_set& e) {
    if (!e.matches(PyExc_ValueError) && !e.matches(PyExc_TypeError)) throw;
    throw py::value_error("fit: " + escaped(py::str(e.value()).cast<std::string>()) +
                          ": expected a dict of JSON values (str, finite numbers, bool, None, lists and dicts of "
                          "them)");
  }
}

py::object fit_object(const PresetFile& f) {
  if (f.fit_json.empty()) return py::none();
  return py::module_::import("json").attr("loads")(f.fit_json);
}

py::object text_or_none(const std::string& s) { return s.empty() ? py::object(py::none()) : py::str(s); }

// A checked preset from the arguments of PresetFile() and save_preset_file():
// every value the file would hold is checked here (preset_file_text), so a
// PresetFile is always one that can be written.
PresetFile make_preset(const py::handle& material, const py::handle& model, const py::handle& mode,
                       const std::string& name, const py::handle& base_preset, const py::handle& fit) {
  PresetFile f;
  f.material = to_material("material", material);
  f.model = model_from_name(to_name("model", model));
  f.mode = mode_of(mode);
  f.name = name;
  if (!base_preset.is_none()) {
    try {
      f.base_preset = std::string(find_preset(to_name("base_preset", base_preset)).name);
    } catch (const std::invalid_argument& e) {
      throw py::value_error(std::string("base_preset: ") + e.what());
    }
  }
  f.fit_json = fit_text(fit);
  preset_file_text(f);  // the material's range and the model's own checks
  return f;
}

// The file's name without its folder and extension: save_preset_file's default name.
std::string stem_of(const std::string& path) {
  const std::string base = path.substr(path.find_last_of('/') + 1);
  const auto dot = base.rfind('.');
  return dot == std::string::npos || dot == 0 ? base : base.substr(0, dot);
}

}  // namespace

void bind_preset_file(py::module_& m) {
  using namespace pybind11::literals;

  py::class_<PresetFile> cls(m, "PresetFile",
                             "A fitted preset, as load_preset_file() reads it: name, model ('brdf', 'bssrdf', "
                             "'oss'), mode ('scene', 'exact'), base_preset (a built-in preset or None), material "
                             "(an oss.Material) and fit (the fitter's metadata, a dict, or None). "
                             "PresetFile(material, model, mode='scene', name='', base_preset=None, fit=None) "
                             "checks the values as save_preset_file() does.");
  def_init(
      cls,
      [](const MaterialArg& material, const Text& model, const Text& mode, const Text& name,
         const TextOrNone& base_preset,
         const py::object& fit) { return make_preset(material, model, mode, to_text("name", name), base_preset, fit); },
      "material"_a, "model"_a, "mode"_a = "scene", "name"_a = "", "base_preset"_a = py::none(), "fit"_a = py::none());
  cls.def_property_readonly("name", [](const PresetFile& f) { return f.name; });
  cls.def_property_readonly("model", [](const PresetFile& f) { return std::string(model_name(f.model)); });
  cls.def_property_readonly("mode", [](const PresetFile& f) { return f.mode; });
  cls.def_property_readonly("base_preset", [](const PresetFile& f) { return text_or_none(f.base_preset); });
  cls.def_property_readonly(
      "material", [](const PresetFile& f) { return f.material; },
      "A copy of the file's material (the table's defaults, the base preset, the values).");
  cls.def_property_readonly("fit", &fit_object, "The file's 'fit' object as a dict (a new one each time), or None.");
  cls.def_property_readonly(
      "fit_json", [](const PresetFile& f) { return text_or_none(f.fit_json); },
      "The 'fit' object as JSON text, or None.");
  def(cls, "__repr__", [](const PresetFile& f) {
    return "<oss.PresetFile " + std::string(py::repr(py::str(f.name))) + ": model '" +
           std::string(model_name(f.model)) + "', mode '" + f.mode + "'" +
           (f.base_preset.empty() ? "" : ", base preset '" + f.base_preset + "'") +
           (f.fit_json.empty() ? "" : ", with fit metadata") + ">";
  });

  def(
      m, "load_preset_file", [](const py::object& path) { return read_preset_file(to_path("path", path)); }, "path"_a,
      "Reads a fitted preset file (JSON, README 'Preset files') and returns an oss.PresetFile. A missing or "
      "bad file raises one-line ValueError naming the file and the key.");

  def(
      m, "save_preset_file",
      [](const py::object& path, const MaterialArg& material, const Text& model, const Text& mode,
         const TextOrNone& name, const TextOrNone& base_preset, const py::object& fit) {
        const std::string file = to_path("path", path);
        const std::string text = name.is_none() ? stem_of(file) : to_text("name", name);
        write_preset_file(file, make_preset(material, model, mode, text, base_preset, fit));
      },
      "path"_a, "material"_a, "model"_a, "mode"_a = "scene", "name"_a = py::none(), "base_preset"_a = py::none(),
      "fit"_a = py::none(),
      "Writes a preset file of `model` ('brdf', 'bssrdf', 'oss') and `mode` ('scene', 'exact') holding the "
      "material's values of that model's parameters, atomically (a temporary file renamed over `path`; a "
      "failure keeps an existing file). name: default the file's name without extension; base_preset: a "
      "built-in preset or None; fit: a dict of JSON values or None.");

  // oss.Material.from_file(path): the material of a preset file.
  const Signature from_file_sig = signature_of("path"_a);
  m.attr("Material").attr("from_file") = py::staticmethod(py::cpp_function(
      [from_file_sig](const py::args& args, const py::kwargs& kwargs) {
        py::object path;
        if (args.size() == 1 && kwargs.empty())
          path = args[0];
        else if (args.empty() && kwargs.size() == 1 && kwargs.contains("path"))
          path = kwargs["path"];
        else
          raise_call_error("Material.from_file", from_file_sig, args, kwargs, {});
        return read_preset_file(to_path("path", path)).material;
      },
      py::name("from_file"),
      py::doc("Material.from_file(path) -> oss.Material: the material of a fitted preset file "
              "(load_preset_file(path).material).")));
}

}  // namespace oss::py_bind
