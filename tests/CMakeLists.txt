# Every test carries one tier label (docs/development.md, "Test tiers";
# tests/batch/test_test_labels.py fails on a test without one): `unit`, no
# Blender, browser, EGL context or Mitsuba and seconds each (`make check`);
# `integration`, the rest (`make test` runs both).
add_subdirectory(core)
add_subdirectory(glsl)
add_subdirectory(blender)
add_subdirectory(batch)
add_subdirectory(web)

if(OSS_BUILD_PYTHON)
  # The module's tests run under the same Python the module is built for.
  add_test(NAME python.module
           COMMAND ${OSS_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.module PROPERTIES
                       ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:oss_python>;OSS_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
                       LABELS unit)
endif()

if(OSS_BUILD_PYTHON)
  # The writer suites again as the user nobody (setpriv), from a private copy.
  add_test(NAME python.writers_unprivileged
           COMMAND ${OSS_PYTHON} -m pytest -q -rs -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_writers_unprivileged.py)
  set_tests_properties(python.writers_unprivileged PROPERTIES
                       ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:oss_python>;OSS_GLSL=$<TARGET_FILE:oss-glsl>"
                       TIMEOUT 600 LABELS unit)
endif()
