find_package(GTest REQUIRED)
include(GoogleTest)

add_library(test_support STATIC test_support.cc)
target_link_libraries(test_support PUBLIC ident GTest::gmock)
target_compile_definitions(test_support PUBLIC
  IDENT_DATASETS_DIR="${PROJECT_SOURCE_DIR}/datasets"
  IDENT_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  IDENT_BINARY_DIR="${PROJECT_BINARY_DIR}")

# One executable per unit, as Ceres' ceres_test().
function(ident_test name)
  add_executable(${name}_test ${name}_test.cc)
  target_compile_options(${name}_test PRIVATE ${IDENT_WARNINGS})
  target_link_libraries(${name}_test PRIVATE test_support GTest::gmock_main ${ARGN})
  gtest_discover_tests(${name}_test DISCOVERY_TIMEOUT 60)
endfunction()

ident_test(rotations)
ident_test(kinematics)
ident_test(inverse_kinematics)
ident_test(dynamics)
ident_test(planar2_closed_form)
ident_test(model_file)
ident_test(log_reader)
ident_test(signal_processing)
ident_test(measurement_simulation)
ident_test(log_preparation)
ident_test(least_squares)
ident_test(identification)
ident_test(regressor)
ident_test(base_parameters)
ident_test(robot_cli reports)
add_dependencies(robot_cli_test robot)
ident_test(simulate_cli reports)
add_dependencies(simulate_cli_test simulate)
ident_test(identify_cli reports)
add_dependencies(identify_cli_test identify)
