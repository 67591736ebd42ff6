# The three.js target in headless Chromium (tests/web/test_threejs.py): the
# generated ES modules on a plain three.js scene against the core, and the
# README's screenshot (build dir: web-test/threejs.png; `make docs-images`
# writes docs/threejs.png). Skipped (exit 77, the reason printed) without
# Chromium or web/node_modules (`make deps` installs both).
if(OSS_BUILD_PYTHON)
  add_test(NAME web.threejs_parity
           COMMAND ${OSS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_threejs.py --oss-glsl $<TARGET_FILE:oss-glsl>
                   --work ${CMAKE_CURRENT_BINARY_DIR}/threejs --screenshot ${CMAKE_CURRENT_BINARY_DIR}/threejs.png)
  set_tests_properties(web.threejs_parity PROPERTIES
                       ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:oss_python>"
                       SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS "integration;web")
endif()
