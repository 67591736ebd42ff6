# Tests that run inside Blender, registered with CTest. The gpu module and the
# undo stack need a window, so those run Blender under Xvfb (xvfb-run), the
# rest in background mode (-b).
find_program(OSS_BLENDER blender)
find_program(OSS_XVFB_RUN xvfb-run)
# --python-use-system-env: Blender 4.x ignores PYTHONPATH without it (3.4 accepts it too).
set(OSS_BLENDER_ARGS --factory-startup --python-use-system-env --python-exit-code 1)
set(OSS_RUN_PYTEST ${CMAKE_CURRENT_SOURCE_DIR}/run_pytest.py)

# A pytest file inside Blender (-b, through run_pytest.py) with the module on
# PYTHONPATH: oss_blender_pytest(NAME FILE TIMEOUT PYTEST_ARGS...).
function(oss_blender_pytest name file timeout)
  add_test(NAME ${name}
           COMMAND ${OSS_BLENDER} -b ${OSS_BLENDER_ARGS} --python ${OSS_RUN_PYTEST} -- ${ARGN}
                   ${CMAKE_CURRENT_SOURCE_DIR}/${file})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "${module_env}" WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                       TIMEOUT ${timeout})
endfunction()

if(OSS_BLENDER AND OSS_XVFB_RUN AND TARGET oss_python)
  set(module_env "PYTHONPATH=$<TARGET_FILE_DIR:oss_python>")
  add_test(NAME blender.gpu_snippet_parity
           COMMAND ${OSS_XVFB_RUN} -a ${OSS_BLENDER} ${OSS_BLENDER_ARGS}
                   --python ${CMAKE_CURRENT_SOURCE_DIR}/gpu_snippet_parity.py --
                   --oss-glsl $<TARGET_FILE:oss-glsl> --module $<TARGET_FILE_DIR:oss_python>)
  oss_blender_pytest(blender.addon test_addon.py 600 -q -rs)
  add_test(NAME blender.addon_undo
           COMMAND ${OSS_XVFB_RUN} -a ${OSS_BLENDER} ${OSS_BLENDER_ARGS} --python ${OSS_RUN_PYTEST} --
                   -q -rs -k "undo or panel" ${CMAKE_CURRENT_SOURCE_DIR}/test_addon.py)
  set_tests_properties(blender.addon_undo PROPERTIES
                       ENVIRONMENT "${module_env}" WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  oss_blender_pytest(blender.render_parity test_render_parity.py 600 -q -s)
  oss_blender_pytest(blender.thickness test_thickness.py 600 -q -rs)
  # The glTF export with the bake as _THICKNESS (oss_material.gltf): the scene left as it
  # was, render levels, the operator, the errors. About 3 s.
  oss_blender_pytest(blender.gltf_export test_gltf_export.py 300 -q -rs)
  # The eta 1.3 sphere's Cycles renders (reference and plain path tracing, 16
  # seeds) and Mitsuba description, rendered once for the two tests that read
  # them: blender.groundtruth's (c) and batch.mitsuba (OSS_SPHERE_RENDERS).
  # Plain path tracing's samples: empty for mitsuba_sphere.py's default, what
  # the cross-check needs (test_groundtruth.py, SHARED_PLAIN_SPP); a build that
  # runs the blender.* tests alone (make test-blenders' chroots) sets the 512
  # that (c) needs (SHARED_PLAIN_SPP_MIN).
  set(OSS_SPHERE_PLAIN_SPP "" CACHE STRING "samples of blender.sphere_renders' plain path tracing (at least 512; empty: the default)")
  set(sphere_plain_args)
  if(OSS_SPHERE_PLAIN_SPP)
    set(sphere_plain_args --plain-spp ${OSS_SPHERE_PLAIN_SPP})
  endif()
  add_test(NAME blender.sphere_renders
           COMMAND ${OSS_BLENDER} -b ${OSS_BLENDER_ARGS} --python ${CMAKE_CURRENT_SOURCE_DIR}/mitsuba_sphere.py --
                   ${PROJECT_BINARY_DIR}/tests/sphere_renders ${sphere_plain_args})
  set_tests_properties(blender.sphere_renders PROPERTIES
                       ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/compare:${PROJECT_SOURCE_DIR}/python-addon:$<TARGET_FILE_DIR:oss_python>"
                       WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR} TIMEOUT 900 FIXTURES_SETUP sphere_renders)
  # The slab test's oracle (iadpython) lives in the virtual environment of make deps.
  # 168 s on a quiet machine; the timeouts of this and export_modes (92 s) leave
  # room for a machine shared with other jobs (900 s and 600 s were passed there).
  oss_blender_pytest(blender.groundtruth test_groundtruth.py 1800 -q -s)
  set_tests_properties(blender.groundtruth PROPERTIES
                       ENVIRONMENT "${module_env};OSS_VENV=${PROJECT_SOURCE_DIR}/.venv;OSS_SPHERE_RENDERS=${PROJECT_BINARY_DIR}/tests/sphere_renders"
                       FIXTURES_REQUIRED sphere_renders)
  # The classic scenes (scenes/classic.py: bunny, dragon, head from web/'s npm meshes):
  # size, lights, world, a 64x36 EEVEE mask each, back-lit frames, the worker's path.
  oss_blender_pytest(blender.classic_scenes test_classic_scenes.py 600 -q -rs)
  oss_blender_pytest(blender.preset_file test_preset_file.py 600 -q -rs)
  oss_blender_pytest(blender.scene_lit test_scene_lit.py 900 -q -s)
  oss_blender_pytest(blender.scene_edits test_scene_edits.py 900 -q -s)
  oss_blender_pytest(blender.export_modes test_export_modes.py 1200 -q -rs)
  oss_blender_pytest(blender.hostile_inputs test_hostile_inputs.py 900 -q -rs)
  # Readable inputs and the asset library (issue 12). blender.assets_library
  # builds the library small (32 px previews, 1 sample; `make assets` makes the
  # real one) for blender.assets, which checks it and renders every asset in a
  # Blender without the add-on.
  oss_blender_pytest(blender.labels test_labels.py 900 -q -rs)
  add_test(NAME blender.assets_library
           COMMAND ${OSS_BLENDER} -b ${OSS_BLENDER_ARGS} --python ${PROJECT_SOURCE_DIR}/tools/make_assets.py --
                   --out ${CMAKE_CURRENT_BINARY_DIR}/assets --size 32 --samples 1)
  # 42 EEVEE renders each: 2.5-3.5 min on 3.4 here, longer with EEVEE Next's cold shader compiles.
  oss_blender_pytest(blender.assets test_assets.py 1800 -q -rs)
  set_tests_properties(blender.assets_library PROPERTIES FIXTURES_SETUP oss_assets
                       WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR} TIMEOUT 1800)
  set_tests_properties(blender.assets PROPERTIES FIXTURES_REQUIRED oss_assets)
  set_tests_properties(blender.labels blender.assets_library blender.assets PROPERTIES
                       ENVIRONMENT "${module_env};OSS_ASSETS_DIR=${CMAKE_CURRENT_BINARY_DIR}/assets")
  add_test(NAME blender.addon_zip_install
           COMMAND ${CMAKE_COMMAND} -E env --unset=PYTHONPATH
                   BLENDER_USER_SCRIPTS=${CMAKE_CURRENT_BINARY_DIR}/user_scripts
                   ${OSS_BLENDER} -b ${OSS_BLENDER_ARGS}
                   --python ${CMAKE_CURRENT_SOURCE_DIR}/check_zip_install.py -- ${OSS_ADDON_ZIP})
  # The extension (python-addon/CMakeLists.txt builds it where this Blender is 4.2
  # or later, as part of the target addon): installed with `blender --command
  # extension install-file` into a temporary BLENDER_USER_RESOURCES, enabled,
  # rendered. On 3.4 the script prints "skipped: ..." with the reason.
  add_test(NAME blender.extension_install
           COMMAND ${CMAKE_COMMAND} -E env --unset=PYTHONPATH
                   ${OSS_BLENDER} -b ${OSS_BLENDER_ARGS}
                   --python ${CMAKE_CURRENT_SOURCE_DIR}/check_extension_install.py -- "${OSS_EXTENSION_ZIP}")
  set_tests_properties(blender.extension_install PROPERTIES SKIP_REGULAR_EXPRESSION "skipped:")
  set_tests_properties(blender.gpu_snippet_parity blender.addon_undo blender.addon_zip_install
                       blender.extension_install PROPERTIES TIMEOUT 600)
else()
  # Registered anyway, so that a machine without Blender reports a skip with
  # its reason instead of silently running fewer tests.
  add_test(NAME blender.skipped
           COMMAND ${CMAKE_COMMAND} -E echo "skipped: blender or xvfb-run not found (run make deps)")
  set_tests_properties(blender.skipped PROPERTIES SKIP_REGULAR_EXPRESSION "skipped:")
endif()

# Every test here starts Blender (or stands in for those that would): the whole
# folder is the integration tier (docs/development.md, "Test tiers"). Set per
# test: CTest 3.25 drops a folder's LABELS on tests with a WORKING_DIRECTORY.
get_property(blender_tests DIRECTORY PROPERTY TESTS)
set_tests_properties(${blender_tests} PROPERTIES LABELS integration)

oss_test_costs()
