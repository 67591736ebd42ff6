set(PYBIND11_FINDPYTHON ON)
set(Python_EXECUTABLE "${OSS_PYTHON}")
find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

# The module is named `oss`; import it with PYTHONPATH=<build>/plugin.
pybind11_add_module(oss_python module.cpp convert.cpp bind_formulas.cpp bind_models.cpp bind_glsl.cpp bind_lights.cpp
                   bind_thickness.cpp bind_facts.cpp bind_preset_file.cpp bind_fit.cpp)
set_target_properties(oss_python PROPERTIES OUTPUT_NAME oss)
target_link_libraries(oss_python PRIVATE oss::core oss::glsl)
target_link_libraries(oss_python PRIVATE oss::thickness)
target_link_libraries(oss_python PRIVATE oss::fit)
oss_warnings(oss_python)
