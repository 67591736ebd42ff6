# GLSL tests: the execution parity harness (GoogleTest on surfaceless EGL) of
# the exact and the scene-lit modes, the validation of every generated
# combination (pytest driving glslangValidator and spirv-val), and the Python
# binding of the generator. The tiers (docs/development.md, "Test tiers"): the
# GoogleTest executables draw on EGL (integration, with the few plain cases they
# hold); the pytest files run oss-glsl and glslangValidator, unit where they
# take seconds, integration where they take over 20 s.
find_package(GTest REQUIRED)
include(GoogleTest)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSS_GLES REQUIRED IMPORTED_TARGET egl glesv2)

add_library(oss_egl STATIC egl_context.cpp)
target_include_directories(oss_egl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(oss_egl PUBLIC PkgConfig::OSS_GLES)
oss_warnings(oss_egl)

# One GoogleTest executable that draws on EGL: its SOURCES and the harness,
# linked with the generator, the EGL context and LIBS; its cases are
# glsl.<suite>.<case> (integration), each with TIMEOUT where given.
function(oss_gles_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES} parity_harness.cpp)
  target_link_libraries(${name} PRIVATE oss::glsl oss_egl ${ARG_LIBS} GTest::gtest_main)
  oss_warnings(${name})
  set(properties LABELS integration)
  if(ARG_TIMEOUT)
    list(APPEND properties TIMEOUT ${ARG_TIMEOUT})
  endif()
  gtest_discover_tests(${name} TEST_PREFIX "glsl." DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
endfunction()

oss_gles_test(test_gles_parity SOURCES test_gles_parity.cpp test_gles_lit_parity.cpp LIBS PkgConfig::OCIO)
oss_gles_test(test_gles_ranges SOURCES test_gles_ranges.cpp TIMEOUT 600)

# The shader library of many materials (issue 11 item 3): twelve mixed
# materials in one shader (library12.txt), run on EGL against the core.
oss_gles_test(test_gles_library SOURCES test_gles_library.cpp ${PROJECT_SOURCE_DIR}/glsl/src/library_file.cpp)
target_include_directories(test_gles_library PRIVATE ${PROJECT_SOURCE_DIR}/glsl/src)
target_compile_definitions(test_gles_library PRIVATE OSS_LIBRARY12="${CMAKE_CURRENT_SOURCE_DIR}/library12.txt")

# Half precision (issue 11 item 4): the fp16 emulation of the mediump shaders
# (mediump_emulation.h, GCC's _Float16), its parity with the generated
# shaders, the one-display-step sweep over every model and preset, and the
# export's fp16 range check.
oss_gles_test(test_mediump SOURCES test_mediump.cpp TIMEOUT 600)
# The fp16 emulation's conversions (GCC's _Float16) in F16C instructions where
# the building machine, which runs the tests, has them: the same rounding
# (round to nearest even) as libgcc's calls, which they replace.
include(CheckCXXSourceRuns)
set(CMAKE_REQUIRED_FLAGS -mf16c)
check_cxx_source_runs([[
int main() { __builtin_cpu_init(); volatile float f = 1.0f / 3.0f; volatile _Float16 h = f;
             return __builtin_cpu_supports("f16c") && static_cast<float>(h) > 0.33f ? 0 : 1; }]] OSS_HAVE_F16C)
unset(CMAKE_REQUIRED_FLAGS)
if(OSS_HAVE_F16C)
  target_compile_options(test_mediump PRIVATE -mf16c)
endif()

oss_pytest(glsl.library test_library.py -q)
set_tests_properties(glsl.library PROPERTIES ENVIRONMENT "OSS_GLSL=$<TARGET_FILE:oss-glsl>" LABELS unit)

# Every generated combination (272 cases) and, below, every OCIO view on every
# target (77): glslangValidator only, but 39 s and 30 s alone on 2 cores.
oss_pytest(glsl.generated test_generated.py -q)
set_tests_properties(glsl.generated PROPERTIES ENVIRONMENT "OSS_GLSL=$<TARGET_FILE:oss-glsl>" LABELS integration)

oss_pytest(glsl.ocio_views test_ocio_views.py -q)
set_tests_properties(glsl.ocio_views PROPERTIES ENVIRONMENT "OSS_GLSL=$<TARGET_FILE:oss-glsl>" LABELS integration)

oss_pytest(glsl.output_files test_output_files.py -q)
set_tests_properties(glsl.output_files PROPERTIES ENVIRONMENT "OSS_GLSL=$<TARGET_FILE:oss-glsl>" TIMEOUT 300
                     LABELS unit)

# What oss-glsl refuses, with one line (issue 25): bounded input, empty
# values, colours, OCIO options, escaped messages, snippets sharing a shader.
oss_pytest(glsl.cli_hardening test_cli_hardening.py -q)
set_tests_properties(glsl.cli_hardening PROPERTIES ENVIRONMENT "OSS_GLSL=$<TARGET_FILE:oss-glsl>" LABELS unit)

if(TARGET oss_python)
  oss_pytest(glsl.python test_python_api.py -q)
  set_tests_properties(glsl.python PROPERTIES ENVIRONMENT
                       "OSS_GLSL=$<TARGET_FILE:oss-glsl>;PYTHONPATH=$<TARGET_FILE_DIR:oss_python>" LABELS unit)
endif()
