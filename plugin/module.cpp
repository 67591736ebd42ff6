// The `oss` Python module: thin bindings of the C++ core (no physics here).
// C++ std::invalid_argument becomes ValueError through pybind11's own
// exception translation, after bind_errors.cpp's, which escapes the bytes of
// a message that are not UTF-8.
#include "bindings.h"

namespace oss::py_bind {
void bind_preset_file(pybind11::module_& m);  // bind_preset_file.cpp: preset files (after bind_models: Material)
void bind_fit(pybind11::module_& m);          // bind_fit.cpp: the fitting engine (after bind_models: Material)
}  // namespace oss::py_bind

PYBIND11_MODULE(oss, m) {
  m.doc() =
      "OSS Material core: the Ward BRDF, the scaled Jensen dipole BSSRDF and the OSS model of "
      "Lee, Kim, Chin 2014, with the parameter table and measured presets.";
  m.attr("__version__") = "0.1.0";
  oss::py_bind::bind_errors(m);
  oss::py_bind::bind_formulas(m);
  oss::py_bind::bind_lights(m);
  oss::py_bind::bind_models(m);
  oss::py_bind::bind_preset_file(m);
  oss::py_bind::bind_glsl(m);
  oss::py_bind::bind_thickness(m);
  oss::py_bind::bind_facts(m);
  oss::py_bind::bind_fit(m);
  oss::py_bind::bind_files(m);
}
