# Tests that run inside Blender. The gpu module draws only with a window, so
# the GPU-module test runs Blender under Xvfb (xvfb-run), without -b.
find_program(OSS_BLENDER blender)
find_program(OSS_XVFB_RUN xvfb-run)

if(OSS_BLENDER AND OSS_XVFB_RUN AND TARGET oss_python)
  add_test(NAME blender.gpu_snippet_parity
           COMMAND ${OSS_XVFB_RUN} -a ${OSS_BLENDER} --factory-startup --python-exit-code 1
                   --python ${CMAKE_CURRENT_SOURCE_DIR}/gpu_snippet_parity.py --
                   --oss-glsl $<TARGET_FILE:oss-glsl> --module $<TARGET_FILE_DIR:oss_python>)
  set_tests_properties(blender.gpu_snippet_parity PROPERTIES TIMEOUT 300)
else()
  # Registered anyway, so that a machine without Blender reports a skip with
  # its reason instead of silently running fewer tests.
  add_test(NAME blender.gpu_snippet_parity
           COMMAND ${CMAKE_COMMAND} -E echo "skipped: blender or xvfb-run not found (run make deps)")
  set_tests_properties(blender.gpu_snippet_parity PROPERTIES SKIP_REGULAR_EXPRESSION "skipped:")
endif()
