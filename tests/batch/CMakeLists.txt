# oss-compare: the job (plain pytest) and end-to-end runs (pytest driving
# oss-compare, which runs Blender) at small resolutions.
oss_pytest(batch.job test_job.py -q)
oss_pytest(batch.docs test_docs.py -q)
# Every relative link of README.md and docs/*.md resolves, and every repository
# path they name in backticks exists (pure Python, well under a second).
oss_pytest(batch.docs_links test_docs_links.py -q)
set_tests_properties(batch.docs_links PROPERTIES ENVIRONMENT "OSS_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
                     LABELS unit TIMEOUT 60)
# The report's object metrics and fidelity against cost, on synthetic images
# and a synthetic run folder (no Blender; Blender's OCIO config).
oss_pytest(batch.report_metrics test_report_object.py -q)
# The Mitsuba cross-check's ratios, verdict, report section and job keys on
# synthetic images (no renderer; the renders: batch.mitsuba).
oss_pytest(batch.crosscheck test_crosscheck.py -q)
# --fit's check of what renders, with a stand-in renderer (no Blender).
oss_pytest(batch.render_check test_render_check.py -q)
# Issue 25 with a stand-in Blender (fake_blender.py; no render; Blender's OCIO
# config): the reference cache verified, discarded and rendered again, unusable
# cache folders; one-line errors of oss-fit --out-dir and --scheduler, missing
# training captures, empty options, job files by suffix, size limits.
oss_pytest(batch.hardening_cache test_hardening_cache.py -q -rs)
oss_pytest(batch.hardening_inputs test_hardening_inputs.py -q -rs)
# Issue 25, class 1: every file oss-compare writes goes through the core's
# writer (oss.write_file_atomic): a report's text and PNGs through a symlink,
# into a FIFO and private null and full devices, a failed write (a file size
# limit) keeping the earlier file; no other writer in oss_compare.
oss_pytest(batch.writer test_writer_compare.py -q -rs)
# The progress line's time left, weighed by each image's kind (issue 24, step 6).
oss_pytest(batch.progress test_progress.py -q -rs)
# oss_compare's modules import one another without a cycle (issue 24, step 2).
oss_pytest(batch.import_graph test_import_graph.py -q -rs)
# The job reads the core's model list and OCIO config from the native module.
set_tests_properties(batch.job batch.docs batch.report_metrics batch.render_check batch.crosscheck batch.hardening_cache
                     batch.hardening_inputs batch.writer PROPERTIES ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:oss_python>")
set_tests_properties(batch.hardening_cache batch.hardening_inputs PROPERTIES TIMEOUT 600)
# The tiers (docs/development.md, "Test tiers"): no renderer and seconds each is
# unit; batch.hardening_cache runs no render either, but over a minute of
# oss-compare runs (67 s alone on 2 cores), so it is integration.
set_tests_properties(batch.job batch.docs batch.report_metrics batch.render_check batch.crosscheck
                     batch.hardening_inputs batch.writer batch.progress batch.import_graph PROPERTIES LABELS unit)
set_tests_properties(batch.hardening_cache PROPERTIES LABELS integration)
# The hue over an object's lit pixels against the truth (oss_compare.hue), on
# synthetic images; and the slab calibration of the presets (`make presets`,
# iadpython from .venv): its targets, its fit, and that presets/calibrated is
# current (two calibrations of every preset: about a minute).
oss_pytest(batch.hue test_hue.py -q -rs)
set_tests_properties(batch.hue PROPERTIES ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:oss_python>"
                     LABELS unit TIMEOUT 120)
# The preset grid (oss_compare.preset_grid, make docs-images) through a
# stand-in oss-compare: its runs, its table and its grid.
# The head-to-head's fits (bench/head_to_head_fits.py): the core's fit rebuilt
# from an oss-compare fit file, three.js's step check, the colour fits.
oss_pytest(batch.head_to_head_fits test_head_to_head_fits.py -q -rs)
set_tests_properties(batch.head_to_head_fits PROPERTIES ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:oss_python>"
                     LABELS unit TIMEOUT 60)
oss_pytest(batch.preset_grid test_preset_grid.py -q -rs)
set_tests_properties(batch.preset_grid PROPERTIES ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:oss_python>"
                     LABELS unit TIMEOUT 300)
oss_pytest(batch.calibrate test_calibrate.py -q -rs -s)
set_tests_properties(batch.calibrate PROPERTIES
                     ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:oss_python>;OSS_VENV=${PROJECT_SOURCE_DIR}/.venv"
                     LABELS integration TIMEOUT 900)
# Every CTest test has exactly one tier label: the build folder's own list
# (ctest -N --show-only=json-v1), read by pure Python.
oss_pytest(batch.test_labels test_test_labels.py -q)
set_tests_properties(batch.test_labels PROPERTIES
                     ENVIRONMENT "OSS_BUILD_DIR=${PROJECT_BINARY_DIR};OSS_CTEST=${CMAKE_CTEST_COMMAND}"
                     LABELS unit TIMEOUT 120)
# oss-compare installed with `cmake --install` (the component oss-compare) into
# a temporary prefix, moved, and run from there (a tiny render where Blender is).
oss_pytest(batch.install test_install.py -q -rs)
set_tests_properties(batch.install PROPERTIES ENVIRONMENT "OSS_BUILD_DIR=${PROJECT_BINARY_DIR}" TIMEOUT 600
                     LABELS integration)
if(OSS_BLENDER AND TARGET oss_python)
  oss_pytest(batch.compare test_compare.py -q)
  set_tests_properties(batch.compare PROPERTIES ENVIRONMENT "OSS_COMPARE=${PROJECT_BINARY_DIR}/bin/oss-compare"
                       TIMEOUT 1200 LABELS integration)
  # The classic scenes (scenes/classic.py): a 64x36 bunny run, the names in validation and help.
  oss_pytest(batch.classic test_classic_compare.py -q -rs)
  set_tests_properties(batch.classic PROPERTIES ENVIRONMENT "OSS_COMPARE=${PROJECT_BINARY_DIR}/bin/oss-compare"
                       TIMEOUT 600 LABELS integration)
  # --fit and oss-fit: captures, preset files, fitted rows, held-out frames, regions.
  oss_pytest(batch.fit test_fit_compare.py -q)
  set_tests_properties(batch.fit PROPERTIES
                       ENVIRONMENT "OSS_COMPARE=${PROJECT_BINARY_DIR}/bin/oss-compare;PYTHONPATH=$<TARGET_FILE_DIR:oss_python>"
                       TIMEOUT 900 LABELS integration)
  # kill -9, bad inputs, a .blend of random bytes, a full disk (simulated with /dev/full).
  oss_pytest(batch.hardening test_hardening.py -q)
  set_tests_properties(batch.hardening PROPERTIES ENVIRONMENT "OSS_COMPARE=${PROJECT_BINARY_DIR}/bin/oss-compare"
                       TIMEOUT 600 LABELS integration)
  # oss-compare --scheduler (Dask): a LocalCluster of 2 against one process,
  # killed Blenders and Dask workers, SIGTERM, a separate `dask scheduler` and
  # `dask worker` (PYTHONPATH: the project, for that worker) with --scratch.
  oss_pytest(batch.dask test_dask.py -q -rs)
  set_tests_properties(batch.dask PROPERTIES
                       ENVIRONMENT "OSS_COMPARE=${PROJECT_BINARY_DIR}/bin/oss-compare;PYTHONPATH=${PROJECT_SOURCE_DIR}/compare:${PROJECT_SOURCE_DIR}/python-addon:$<TARGET_FILE_DIR:oss_python>"
                       TIMEOUT 900 LABELS integration)
  # The Cycles reference against Mitsuba 3 (volpath), installed into .venv by make deps; the
  # sphere's Cycles renders come from the fixture blender.sphere_renders (tests/blender).
  oss_pytest(batch.mitsuba test_mitsuba_crosscheck.py -q -rs -s)
  set_tests_properties(batch.mitsuba PROPERTIES
                       ENVIRONMENT "OSS_BLENDER=${OSS_BLENDER};OSS_MODULE_DIR=$<TARGET_FILE_DIR:oss_python>;OSS_VENV=${PROJECT_SOURCE_DIR}/.venv;OSS_BUILD_DIR=${PROJECT_BINARY_DIR};OSS_SPHERE_RENDERS=${PROJECT_BINARY_DIR}/tests/sphere_renders"
                       TIMEOUT 900 LABELS integration FIXTURES_REQUIRED sphere_renders)
else()
  add_test(NAME batch.skipped COMMAND ${CMAKE_COMMAND} -E echo "skipped: blender not found (run make deps)")
  set_tests_properties(batch.skipped PROPERTIES SKIP_REGULAR_EXPRESSION "skipped:" LABELS integration)
endif()

oss_test_costs()
