// The parts of the `oss` module, each defined in its own file.
#pragma once

#include <pybind11/pybind11.h>

namespace oss::py_bind {
void bind_formulas(pybind11::module_& m);   // bind_formulas.cpp: the free formulas
void bind_models(pybind11::module_& m);     // bind_models.cpp: table, presets, models
void bind_glsl(pybind11::module_& m);       // bind_glsl.cpp: the GLSL generator
void bind_lights(pybind11::module_& m);     // bind_lights.cpp: the scene-lit mode's lights
void bind_thickness(pybind11::module_& m);  // bind_thickness.cpp: the thickness bake (Embree)
void bind_facts(pybind11::module_& m);      // bind_facts.cpp: constants the other layers read
void bind_errors(pybind11::module_& m);     // bind_errors.cpp: messages that are not UTF-8, escaped
void bind_files(pybind11::module_& m);      // bind_files.cpp: the file writer (oss/output_files.h)
}  // namespace oss::py_bind
