# Every test carries one tier label (docs/development.md, "Test tiers";
# tests/batch/test_test_labels.py fails on a test without one): `unit`, no
# Blender, browser, EGL context or Mitsuba and seconds each (`make check`);
# `integration`, the rest (`make test` runs both).

# A pytest file or folder run by the project's Python, with pytest's cache off:
# oss_pytest(NAME PATH PYTEST_ARGS...), PATH relative to the calling folder.
function(oss_pytest name path)
  add_test(NAME ${name} COMMAND ${OSS_PYTHON} -m pytest ${ARGN} -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/${path})
endfunction()

# CTest's COST of the slowest tests: their seconds on the 2-core machine
# (docs/development.md, "Test tiers"), so that a fresh build folder, which has
# no Testing/Temporary/CTestCostData.txt yet, starts them first and `-j`
# packs the short ones around them instead of leaving one long test running
# alone at the end. The fixtures' setups (sphere_renders, assets_library)
# carry their dependents' cost too, so that they start before those wait.
# CTest replaces the figures with its own measurements after a run.
# oss_test_costs(): at the end of each folder, for the tests it registered.
set(OSS_TEST_COSTS
    blender.sphere_renders 520
    blender.assets_library 380
    blender.groundtruth 240
    batch.dask 227
    batch.mitsuba 220
    batch.fit 197
    blender.export_modes 183
    blender.scene_lit 180
    batch.compare 176
    blender.hostile_inputs 120
    blender.assets 119
    web.head_to_head 116
    blender.classic_scenes 107
    batch.hardening_cache 100
    batch.hardening 55)
function(oss_test_costs)
  set(pairs ${OSS_TEST_COSTS})
  while(pairs)
    list(POP_FRONT pairs name cost)
    if(TEST ${name})
      set_tests_properties(${name} PROPERTIES COST ${cost})
    endif()
  endwhile()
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
