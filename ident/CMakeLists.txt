add_library(ident
  atomic_file.cc
  base_parameters.cc
  chain_motion.cc
  dh.cc
  dynamic_bounds.cc
  dynamics.cc
  error.cc
  identification.cc
  inverse_kinematics.cc
  kinematics.cc
  least_squares.cc
  log_preparation.cc
  log_reader.cc
  measurement_simulation.cc
  model_file.cc
  regressor.cc
  robot_model.cc
  rotations.cc
  signal_processing.cc
  simulation.cc
  urdf_reader.cc
)
target_include_directories(ident PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_compile_features(ident PUBLIC cxx_std_17)
target_compile_options(ident PRIVATE ${IDENT_WARNINGS})
target_include_directories(ident SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS}
                           ${IDENT_SUITESPARSE_INCLUDE_DIR})
target_link_libraries(ident
  PUBLIC Eigen3::Eigen
  PRIVATE yaml-cpp ${urdfdom_LIBRARIES}
          ${IDENT_SPQR_LIBRARY} ${IDENT_CHOLMOD_LIBRARY}
          ${IDENT_SUITESPARSECONFIG_LIBRARY})

add_executable(robot cli/robot_main.cc)
target_compile_options(robot PRIVATE ${IDENT_WARNINGS})
target_link_libraries(robot PRIVATE reports CLI11::CLI11)

add_executable(simulate cli/simulate_main.cc)
target_compile_options(simulate PRIVATE ${IDENT_WARNINGS})
target_link_libraries(simulate PRIVATE reports CLI11::CLI11)

add_executable(identify cli/identify_main.cc)
target_compile_options(identify PRIVATE ${IDENT_WARNINGS})
target_link_libraries(identify PRIVATE reports CLI11::CLI11)

add_executable(excite cli/excite_main.cc)
target_compile_options(excite PRIVATE ${IDENT_WARNINGS})
target_link_libraries(excite PRIVATE reports CLI11::CLI11)
