find_package(benchmark REQUIRED)

add_executable(oss_bench bench_models.cpp)
target_link_libraries(oss_bench PRIVATE oss::core benchmark::benchmark_main)
oss_warnings(oss_bench)

if(TARGET oss_egl)
  add_executable(oss_gles_frame_time gles_frame_time.cpp)
  target_link_libraries(oss_gles_frame_time PRIVATE oss::glsl oss_egl)
  oss_warnings(oss_gles_frame_time)
endif()
