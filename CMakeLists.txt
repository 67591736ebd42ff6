cmake_minimum_required(VERSION 3.20)
project(oss_material VERSION 0.1.0 DESCRIPTION "OSS Material: real-time subsurface scattering models"
        LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Tests and benchmarks are on by default only when this is the top-level project.
string(COMPARE EQUAL "${CMAKE_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}" OSS_TOP_LEVEL)
option(OSS_BUILD_TESTS "Build the tests" ${OSS_TOP_LEVEL})
option(OSS_BUILD_BENCH "Build the benchmarks" ${OSS_TOP_LEVEL})
option(OSS_BUILD_PYTHON "Build the pybind11 module 'oss'" ON)

# The Python that Blender embeds (Debian's /usr/bin/python3, 3.11); the first
# python3 on PATH may be another build without numpy/pytest.
set(OSS_PYTHON "/usr/bin/python3" CACHE FILEPATH "Python interpreter the module is built for")

# ccache, where installed (make deps does), so that a fresh clone's build and
# the chroots' builds reuse the objects of an earlier build of the same
# sources; CCACHE_BASEDIR makes the clone's absolute paths relative, so that
# another clone's folder hits the same entries (docs/development.md, "Building").
find_program(OSS_CCACHE ccache)
if(OSS_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} ${OSS_CCACHE})
endif()

set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Warnings as a per-target option.
function(oss_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion)
endfunction()

add_subdirectory(core)
add_subdirectory(glsl)

if(OSS_BUILD_PYTHON)
  add_subdirectory(plugin)
  add_subdirectory(python-addon)
  add_subdirectory(compare)
endif()

if(OSS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(OSS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
