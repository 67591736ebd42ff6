find_package(benchmark REQUIRED)

add_executable(oss_bench bench_models.cpp)
target_link_libraries(oss_bench PRIVATE oss::core benchmark::benchmark_main)
oss_warnings(oss_bench)
