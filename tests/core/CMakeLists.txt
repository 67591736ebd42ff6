find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per file; each GoogleTest case becomes a CTest test.
function(oss_core_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE oss::core GTest::gtest_main)
  oss_warnings(${name})
  gtest_discover_tests(${name} TEST_PREFIX "core.")
endfunction()

oss_core_test(test_fresnel_phase)
oss_core_test(test_ward)
oss_core_test(test_dipole)
oss_core_test(test_oss)
oss_core_test(test_params)
oss_core_test(test_models)
oss_core_test(test_thickness)
target_link_libraries(test_thickness PRIVATE oss::thickness)
