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

# Thickness in the browser (tests/web/test_gltf_thickness.py): Blender bakes a
# sphere and a slab and exports them with the add-on (oss_material.gltf, the
# bake as the vertex attribute _THICKNESS), the .glb's values against the
# analytic thickness, then GLTFLoader and the generated material, back-lit,
# against the core. Skipped (exit 77, the reason printed) without Blender,
# Chromium or web/node_modules. About 10 s.
find_program(OSS_BLENDER blender)
set(web_blender blender)  # not found: the test says so and skips
if(OSS_BLENDER)
  set(web_blender ${OSS_BLENDER})
endif()
if(OSS_BUILD_PYTHON)
  add_test(NAME web.gltf_thickness
           COMMAND ${OSS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_gltf_thickness.py --oss-glsl $<TARGET_FILE:oss-glsl>
                   --blender ${web_blender}
                   --work ${CMAKE_CURRENT_BINARY_DIR}/gltf_thickness
                   --screenshot ${CMAKE_CURRENT_BINARY_DIR}/gltf_thickness.png)
  set_tests_properties(web.gltf_thickness PROPERTIES
                       ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:oss_python>"
                       SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS "integration;web")
endif()

# The head-to-head on the classic scenes, small (tests/web/test_head_to_head.py,
# bench/threejs_head_to_head.py at 96 x 54, frame 41): OSS, three.js's
# MeshStandardMaterial and SubsurfaceScatteringShader and Babylon.js's PBR with
# translucency against Cycles references that the test renders at 96 x 54 with
# oss-compare (make demo's 128 samples; a reference cache in its work folder).
# Skipped (exit 77, the reason printed) without Blender, Chromium, node or
# web/node_modules. About 20 s, 25 s more where it renders the references.
if(OSS_BUILD_PYTHON)
  add_test(NAME web.head_to_head
           COMMAND ${OSS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_head_to_head.py --oss-glsl $<TARGET_FILE:oss-glsl>
                   --blender ${web_blender} --work ${CMAKE_CURRENT_BINARY_DIR}/head_to_head)
  set_tests_properties(web.head_to_head PROPERTIES
                       ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:oss_python>;OSS_COMPARE=${PROJECT_BINARY_DIR}/bin/oss-compare"
                       SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS "integration;web")
endif()

oss_test_costs()
