add_library(ident
  all_finite.cc
  atomic_file.cc
  capsule.cc
  mesh_bounds.cc
  commit_journal.cc
  computed_signal_filter.cc
  base_parameters.cc
  consistent_fit.cc
  controller_clock.cc
  chain_motion.cc
  dense_svd.cc
  dh.cc
  dynamic_bounds.cc
  dynamics.cc
  error.cc
  huge_pages.cc
  identification.cc
  interrupt.cc
  joint_factors.cc
  two_lane_fold.cc
  inverse_kinematics.cc
  kinematics.cc
  least_squares.cc
  log_preparation.cc
  log_resampling.cc
  log_format.cc
  log_reader.cc
  input_file.cc
  line_reader.cc
  nonlinear_friction.cc
  joint_weighted_fit.cc
  payload.cc
  closed_loop_estimation.cc
  measurement_simulation.cc
  model_file.cc
  regressor.cc
  robot_model.cc
  robust_fit.cc
  rotations.cc
  signal_processing.cc
  simulation.cc
  urdf_reader.cc
  yaml_field_reader.cc
)
target_include_directories(ident PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                        $<INSTALL_INTERFACE:include>)
target_compile_features(ident PUBLIC cxx_std_17)
target_compile_options(ident PRIVATE ${IDENT_WARNINGS})
target_precompile_headers(ident PRIVATE ${IDENT_LIBRARY_HEADERS})
target_include_directories(ident SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS}
                           ${IDENT_SUITESPARSE_INCLUDE_DIR})
target_link_libraries(ident
  PUBLIC Eigen3::Eigen
  PRIVATE Threads::Threads Ceres::ceres yaml-cpp ${urdfdom_LIBRARIES} ${IDENT_CONSOLE_BRIDGE_LIBRARY}
          ${IDENT_TINYXML_LIBRARY}
          ${IDENT_SPQR_LIBRARY} ${IDENT_CHOLMOD_LIBRARY}
          ${IDENT_SUITESPARSECONFIG_LIBRARY})

# The front ends: thin mains over the reports library.
function(ident_executable name)
  add_executable(${name} cli/${name}_main.cc)
  target_compile_options(${name} PRIVATE ${IDENT_WARNINGS})
  target_link_libraries(${name} PRIVATE reports CLI11::CLI11)
  if(name STREQUAL "robot")
    target_precompile_headers(robot PRIVATE ${IDENT_LIBRARY_HEADERS}
                              <CLI/CLI.hpp> <nlohmann/json.hpp> <iostream>)
  else()
    target_precompile_headers(${name} REUSE_FROM robot)
  endif()
endfunction()

ident_executable(robot)
ident_executable(simulate)
ident_executable(identify)
ident_executable(excite)
