find_package(glm REQUIRED)

# Preset files (src/preset_file.cpp) are JSON, read and written with Debian's
# header-only nlohmann-json3-dev.
find_package(nlohmann_json 3 REQUIRED)
# The models' sources (src/models/: one file per model class of oss/models.h
# and what they share), found by name, so that a new model's file needs no
# edit here.
file(GLOB OSS_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/models/*.cpp)
add_library(oss_core STATIC src/params.cpp src/model_info.cpp src/presets.cpp ${OSS_MODEL_SOURCES} src/lights.cpp src/preset_file.cpp src/format.cpp
                     src/message_text.cpp src/input_file.cpp src/output_files.cpp)
add_library(oss::core ALIAS oss_core)
target_compile_features(oss_core PUBLIC cxx_std_17)
target_include_directories(oss_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                           $<INSTALL_INTERFACE:include>)
target_link_libraries(oss_core PUBLIC glm::glm PRIVATE nlohmann_json::nlohmann_json)
# -O3 lets GCC unroll and vectorise the batch loops; -fno-math-errno lets it
# inline sqrt (nothing here reads errno). IEEE semantics are otherwise kept (no
# -ffast-math): the models' NaN/Inf guarantees rely on them.
# -fopenmp-simd: the `#pragma omp simd` of the batch loops (no OpenMP
# runtime, no threads; the pragma only lets GCC vectorise them).
target_compile_options(oss_core PRIVATE $<$<CONFIG:Release>:-O3> -fno-math-errno -fopenmp-simd)
oss_warnings(oss_core)
# -fno-trapping-math for the models only: no code here enables FP traps or
# reads the exception flags, and without it GCC keeps the batch loops'
# selects (a zero-length vector's fallback, the Fresnel's total internal
# reflection) as branches and vectorises none of them. It changes no value:
# IEEE rounding, NaN and Inf are kept (tests/core: batch == scalar, bit for bit).
# -ffp-contract=off: the AVX-512 loops (vector_exp.h, wide_block_width 8) would
# otherwise fuse multiplies and adds (GNU C++'s default contraction), and
# round differently from the SSE2 and AVX2 ones, which have no FMA.
set_source_files_properties(${OSS_MODEL_SOURCES} PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-ffp-contract=off")
# The batch loops' exponentials two at a time through glibc's libmvec
# (_ZGVbN2v_exp, part of glibc since 2.22 on x86-64), within 3 ulp of the
# scalar exp (src/models/vector_exp.h, exp_in_place). OFF, or where it does not link,
# they are std::exp one at a time.
option(OSS_VECTOR_EXP "Batch exponentials through glibc's libmvec (x86-64)" ON)
if(OSS_VECTOR_EXP)
  include(CheckCXXSourceRuns)
  set(CMAKE_REQUIRED_LIBRARIES mvec)
  check_cxx_source_runs([=[
#include <emmintrin.h>
extern "C" __m128d _ZGVbN2v_exp(__m128d);
int main() {
  double r[2];
  _mm_storeu_pd(r, _ZGVbN2v_exp(_mm_set_pd(0.0, 1.0)));
  return r[1] == 1.0 && r[0] > 2.718281828 && r[0] < 2.718281829 ? 0 : 1;
}]=] OSS_HAVE_LIBMVEC)
  unset(CMAKE_REQUIRED_LIBRARIES)
endif()
if(OSS_VECTOR_EXP AND OSS_HAVE_LIBMVEC)
  target_compile_definitions(oss_core PRIVATE OSS_VECTOR_EXP=1)
  target_link_libraries(oss_core PRIVATE mvec)
  message(STATUS "oss::core: batch exp through libmvec")
else()
  target_compile_definitions(oss_core PRIVATE OSS_VECTOR_EXP=0)
endif()

# The thickness bake (ray casting with Embree 3 on Debian 12, Embree 4 on 13 and
# later; Debian's libembree-dev), a
# library of its own so that oss::core does not depend on Embree.
find_package(embree 4 CONFIG QUIET)  # Debian 13 and later
if(NOT embree_FOUND)
  find_package(embree 3 CONFIG REQUIRED)  # Debian 12
endif()
find_package(Threads REQUIRED)
add_library(oss_thickness STATIC src/thickness.cpp)
add_library(oss::thickness ALIAS oss_thickness)
target_compile_features(oss_thickness PUBLIC cxx_std_17)
target_include_directories(oss_thickness PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:include>)
target_link_libraries(oss_thickness PUBLIC glm::glm PRIVATE embree Threads::Threads)
target_compile_definitions(oss_thickness PRIVATE OSS_EMBREE_MAJOR=${embree_VERSION_MAJOR})
target_compile_options(oss_thickness PRIVATE $<$<CONFIG:Release>:-O3> -fno-math-errno)
oss_warnings(oss_thickness)

# The fitting engine (oss/fit.h: Levenberg-Marquardt over the models), a
# library of its own so that oss::core does not depend on Ceres Solver
# (Debian's libceres-dev; 2.1 on Debian 12). Without Ceres, or with
# -DOSS_WITH_CERES=OFF, it is built without the solver: fit() then throws
# saying so, fit_available() is false.
option(OSS_WITH_CERES "Build oss::fit with Ceres Solver" ON)
if(OSS_WITH_CERES)
  find_package(Ceres CONFIG QUIET)
endif()
add_library(oss_fit STATIC src/fit.cpp src/fit_free_set.cpp)
add_library(oss::fit ALIAS oss_fit)
target_compile_features(oss_fit PUBLIC cxx_std_17)
target_link_libraries(oss_fit PUBLIC oss::core PRIVATE Threads::Threads)
if(OSS_WITH_CERES AND Ceres_FOUND)
  target_link_libraries(oss_fit PRIVATE Ceres::ceres)
  target_compile_definitions(oss_fit PRIVATE OSS_HAVE_CERES=1)
  message(STATUS "oss::fit: Ceres Solver ${Ceres_VERSION}")
else()
  target_compile_definitions(oss_fit PRIVATE OSS_HAVE_CERES=0)
  message(STATUS "oss::fit: built without Ceres Solver (Debian: libceres-dev): fit() is unavailable")
endif()
target_compile_options(oss_fit PRIVATE $<$<CONFIG:Release>:-O3> -fno-math-errno)
oss_warnings(oss_fit)
# The same without the solver whatever the build has, for the add-on's module
# (plugin/CMakeLists.txt: Blender's package lacks Ceres' shared libraries).
add_library(oss_fit_stub STATIC src/fit.cpp src/fit_free_set.cpp)
add_library(oss::fit_stub ALIAS oss_fit_stub)
target_compile_features(oss_fit_stub PUBLIC cxx_std_17)
target_link_libraries(oss_fit_stub PUBLIC oss::core PRIVATE Threads::Threads)
target_compile_definitions(oss_fit_stub PRIVATE OSS_HAVE_CERES=0 OSS_FIT_STUB=1)
set_target_properties(oss_fit_stub PROPERTIES POSITION_INDEPENDENT_CODE ON)
oss_warnings(oss_fit_stub)
