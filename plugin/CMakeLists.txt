set(PYBIND11_FINDPYTHON ON)
set(Python_EXECUTABLE "${OSS_PYTHON}")
find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

# The module is named `oss`; import it with PYTHONPATH=<build>/plugin.
# Its sources are compiled once, for two modules:
# - oss_python (<build>/plugin): the full module, the fit included (Ceres);
# - oss_addon_python (<build>/plugin/addon): the one the add-on's zip and
#   extension carry, without the solver (oss::fit_stub: fit() says it needs the
#   full module), because Debian's static libceres.a pulls in libglog,
#   libcholmod, LAPACK and BLAS, which Blender's package does not install.
#   tests/python/test_addon_module.py checks what it links.
add_library(oss_python_objects OBJECT module.cpp convert.cpp bind_formulas.cpp bind_models.cpp bind_glsl.cpp
            bind_lights.cpp bind_thickness.cpp bind_facts.cpp bind_preset_file.cpp bind_fit.cpp bind_errors.cpp
            bind_files.cpp)
set_target_properties(oss_python_objects PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                      VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(oss_python_objects PRIVATE pybind11::module oss::core oss::glsl oss::thickness)
target_include_directories(oss_python_objects PRIVATE $<TARGET_PROPERTY:oss_fit,INTERFACE_INCLUDE_DIRECTORIES>)
oss_warnings(oss_python_objects)
foreach(target IN ITEMS oss_python oss_addon_python)
  pybind11_add_module(${target} $<TARGET_OBJECTS:oss_python_objects>)
  set_target_properties(${target} PROPERTIES OUTPUT_NAME oss)
  target_link_libraries(${target} PRIVATE oss::core oss::glsl oss::thickness)
endforeach()
target_link_libraries(oss_python PRIVATE oss::fit)
target_link_libraries(oss_addon_python PRIVATE oss::fit_stub)
set_target_properties(oss_addon_python PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/addon)
