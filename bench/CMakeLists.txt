find_package(benchmark REQUIRED)

add_executable(oss_bench bench_models.cpp)
target_link_libraries(oss_bench PRIVATE oss::core benchmark::benchmark_main)
oss_warnings(oss_bench)

# The fit's speed: 10^6 pixels, 10 free parameters of the OSS model (a plain
# timed program; see fit_bench.cpp).
add_executable(oss_fit_bench fit_bench.cpp)
target_link_libraries(oss_fit_bench PRIVATE oss::fit)
target_include_directories(oss_fit_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)  # fit_scene.h
oss_warnings(oss_fit_bench)

if(TARGET oss_egl)
  add_executable(oss_gles_frame_time gles_frame_time.cpp)
  target_link_libraries(oss_gles_frame_time PRIVATE oss::glsl oss_egl)
  oss_warnings(oss_gles_frame_time)
endif()
