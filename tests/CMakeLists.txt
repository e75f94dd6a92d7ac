find_package(GTest REQUIRED)
include(GoogleTest)

add_library(test_support STATIC test_support.cc bag_writer.cc)
target_link_libraries(test_support PUBLIC ident GTest::gmock nlohmann_json::nlohmann_json
                      PRIVATE SQLite::SQLite3 ${IDENT_ZSTD_LIBRARY} ${IDENT_LZ4_LIBRARY})
target_compile_definitions(test_support PUBLIC
  IDENT_DATASETS_DIR="${PROJECT_SOURCE_DIR}/datasets"
  IDENT_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  IDENT_SHARED_BAGS_DIR="${PROJECT_SOURCE_DIR}/../shared/ros2bags/rosbag2"
  IDENT_BINARY_DIR="${PROJECT_BINARY_DIR}"
  IDENT_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")

# Every test unit parses the same third-party headers, about 6 s of its
# 20 (more under the sanitizers): they are precompiled once, by the first
# test, and reused by all the others.
set(IDENT_TEST_HEADERS <gtest/gtest.h> <gmock/gmock.h> <Eigen/Dense>
    <nlohmann/json.hpp> <filesystem> <fstream> <random> <sstream> <string>
    <vector>)
set(IDENT_TEST_HEADERS_OWNER "")

# One executable per unit, as Ceres' ceres_test().
function(ident_test name)
  add_executable(${name}_test ${name}_test.cc)
  target_compile_options(${name}_test PRIVATE ${IDENT_WARNINGS})
  target_link_libraries(${name}_test PRIVATE test_support GTest::gmock_main ${ARGN})
  if(IDENT_TEST_HEADERS_OWNER)
    target_precompile_headers(${name}_test REUSE_FROM ${IDENT_TEST_HEADERS_OWNER})
  else()
    target_precompile_headers(${name}_test PRIVATE ${IDENT_TEST_HEADERS})
    set(IDENT_TEST_HEADERS_OWNER ${name}_test PARENT_SCOPE)
  endif()
  gtest_discover_tests(${name}_test DISCOVERY_TIMEOUT 60)
endfunction()

ident_test(rotations)
ident_test(collision_geometry)
ident_test(kinematics)
ident_test(inverse_kinematics)
ident_test(dynamics)
ident_test(log_resampling)
ident_test(streaming_clock)
ident_test(log_format)
ident_test(commit_kill)
ident_test(planar2_closed_form)
ident_test(model_file)
ident_test(log_reader)
ident_test(signal_processing)
ident_test(measurement_simulation)
ident_test(log_preparation)
ident_test(log_checks reports)
ident_test(least_squares)
ident_test(identification)
ident_test(payload)
ident_test(closed_loop_estimation)
ident_test(regressor)
ident_test(tree_dynamics)
ident_test(tree_identification)
ident_test(sincos)
ident_test(two_lane_fold)
ident_test(joint_factors)
ident_test(huge_pages)
ident_test(all_finite)
ident_test(computed_signal_filter)
ident_test(base_parameters)
ident_test(robot_cli reports)
add_dependencies(robot_cli_test robot excite simulate identify)
ident_test(simulate_cli reports)
add_dependencies(simulate_cli_test simulate)
ident_test(identify_cli reports)
ident_test(payload_cli reports)
ident_test(closed_loop_cli reports)
add_dependencies(identify_cli_test identify)
# README's and docs/real-logs.md's identify commands over 20 seeds.
ident_test(documented_commands nlohmann_json::nlohmann_json)
add_dependencies(documented_commands_test simulate identify)
ident_test(tx40_recording)
ident_test(excitation excitation nlohmann_json::nlohmann_json)
ident_test(excitation_design excitation)
# Pages opened in headless Chromium, read back from the DOM and screenshots.
find_package(PNG REQUIRED)
add_library(browser_page STATIC browser_page.cc)
target_link_libraries(browser_page PUBLIC test_support PRIVATE PNG::PNG)
ident_test(excitation_preview browser_page)
ident_test(preview_scene browser_page excitation)
add_dependencies(preview_scene_test excite)
ident_test(report_page browser_page)
add_dependencies(report_page_test simulate identify)
ident_test(self_collision excitation)
ident_test(shared_robots_excite)
add_dependencies(shared_robots_excite_test excite)
add_dependencies(excitation_preview_test excite)
ident_test(interrupt)
ident_test(bad_inputs)
ident_test(option_sweep)
if(IDENT_SANITIZE)
  target_compile_definitions(option_sweep_test PRIVATE IDENT_UNDER_SANITIZERS)
endif()
add_dependencies(option_sweep_test robot simulate identify excite)
ident_test(hostile_inputs)
ident_test(robust_fit Ceres::ceres)
ident_test(consistent_fit Ceres::ceres)
ident_test(nonlinear_friction Ceres::ceres)
ident_test(model_export reports)
ident_test(mjcf mujoco::mujoco)
ident_test(controller_export yaml-cpp)
ident_test(ros2_bag yaml-cpp)
add_dependencies(ros2_bag_test identify)
add_dependencies(controller_export_test excite)
add_dependencies(mjcf_test identify)
add_dependencies(model_export_test identify)
add_dependencies(bad_inputs_test robot simulate identify excite)
add_dependencies(interrupt_test excite identify)
add_dependencies(excitation_test excite)
add_dependencies(tx40_recording_test identify)

# The installed package serves a project of someone else's: install into a
# temporary prefix, find_package(ident), build, run, check (not under the
# sanitizers: a consumer built without them cannot link their libraries).
if(NOT IDENT_SANITIZE)
  add_test(NAME InstalledPackage.BuildsAndRunsAConsumerProject
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer/check.sh ${PROJECT_BINARY_DIR}
            ${PROJECT_SOURCE_DIR}/datasets/puma560/model.yaml
            "puma560: 52 base parameters of 78")
endif()

# The Python module against the C++ results (pytest, Debian's
# python3-pytest).
if(IDENT_BUILD_PYTHON)
  add_test(NAME Python.ModuleAgreesWithTheToolkit
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
            ${PROJECT_SOURCE_DIR}/python/tests)
  set_tests_properties(Python.ModuleAgreesWithTheToolkit PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;IDENT_BUILD_DIR=${PROJECT_BINARY_DIR}")
endif()

# Every sh and python block of README.md and docs/ runs as written (the
# Python blocks need the module, hence the same condition).
if(IDENT_BUILD_PYTHON)
  add_test(NAME Docs.EveryBlockRunsAsWritten
    COMMAND ${PROJECT_SOURCE_DIR}/scripts/check_docs.sh ${PROJECT_BINARY_DIR})
endif()

# The include direction: the check that every build runs passes here and
# refuses a tree with one wrong include of each kind.
add_test(NAME Layers.CheckRefusesEveryWrongInclude
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layers/check.sh ${PROJECT_SOURCE_DIR})

# Each fuzz target replayed over its seed corpus (the regression inputs of
# fixed bugs among them) with the build's own compiler: no libFuzzer, so it
# runs in every build; an input that crashes or throws anything but an
# InputError fails it.
foreach(target model_yaml urdf log_csv trajectory_csv coefficients_json
        log_format payload_yaml srdf mesh ros2_bag_mcap ros2_bag_sqlite
        joint_state_cdr)
  add_executable(${target}_replay fuzz/${target}_fuzzer.cc fuzz/replay_main.cc)
  target_include_directories(${target}_replay PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(${target}_replay PRIVATE ${IDENT_WARNINGS})
  target_compile_definitions(${target}_replay PRIVATE
    IDENT_DATASETS_DIR="${PROJECT_SOURCE_DIR}/datasets")
  target_link_libraries(${target}_replay PRIVATE ident excitation)
  add_test(NAME FuzzCorpus.${target}
    COMMAND ${target}_replay ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${target})
endforeach()
