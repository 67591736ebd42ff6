# Every test carries one tier label (docs/development.md, "Test tiers";
# tests/batch/test_test_labels.py fails on a test without one): `unit`, no
# Blender, browser, EGL context or Mitsuba and seconds each (`make check`);
# `integration`, the rest (`make test` runs both).

# A pytest file or folder run by the project's Python, with pytest's cache off:
# oss_pytest(NAME PATH PYTEST_ARGS...), PATH relative to the calling folder.
function(oss_pytest name path)
  add_test(NAME ${name} COMMAND ${OSS_PYTHON} -m pytest ${ARGN} -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/${path})
endfunction()

add_subdirectory(core)
add_subdirectory(glsl)
add_subdirectory(blender)
add_subdirectory(batch)
add_subdirectory(web)

if(OSS_BUILD_PYTHON)
  # The module's tests run under the same Python the module is built for.
  oss_pytest(python.module python -q)
  set_tests_properties(python.module PROPERTIES
                       ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:oss_python>;OSS_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
                       LABELS unit)
endif()

if(OSS_BUILD_PYTHON)
  # The writer suites again as the user nobody (setpriv), from a private copy.
  oss_pytest(python.writers_unprivileged test_writers_unprivileged.py -q -rs)
  set_tests_properties(python.writers_unprivileged PROPERTIES
                       ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:oss_python>;OSS_GLSL=$<TARGET_FILE:oss-glsl>"
                       TIMEOUT 600 LABELS unit)
endif()
