add_library(ident
  # support/
  support/error.cc
  support/internal/all_finite.cc
  support/internal/atomic_file.cc
  support/internal/commit_journal.cc
  support/internal/dense_svd.cc
  support/internal/huge_pages.cc
  support/internal/input_file.cc
  support/internal/interrupt.cc
  # model/
  model/capsule.cc
  model/capsule_fit.cc
  model/convex_hull.cc
  model/convex_shape.cc
  model/dh.cc
  model/mjcf_reader.cc
  model/mjcf_writer.cc
  model/model_file.cc
  model/robot_model.cc
  model/rotations.cc
  model/srdf_reader.cc
  model/urdf_reader.cc
  model/urdf_writer.cc
  model/internal/joint_pattern.cc
  model/internal/mesh_file.cc
  model/internal/mjcf_document.cc
  model/internal/urdf_document.cc
  model/internal/yaml_field_reader.cc
  # dynamics/
  dynamics/chain_motion.cc
  dynamics/dynamic_bounds.cc
  dynamics/dynamics.cc
  dynamics/inverse_kinematics.cc
  dynamics/kinematics.cc
  dynamics/regressor.cc
  dynamics/simulation.cc
  # logs/
  logs/controller_clock.cc
  logs/joint_side_conversion.cc
  logs/log_format.cc
  logs/log_checks.cc
  logs/streaming_clock.cc
  logs/log_preparation.cc
  logs/log_reader.cc
  logs/log_resampling.cc
  logs/measurement_simulation.cc
  logs/signal_processing.cc
  logs/ros2_bag.cc
  logs/joint_state_log.cc
  logs/internal/cdr_joint_state.cc
  logs/internal/mcap_file.cc
  logs/internal/sqlite_bag_file.cc
  logs/internal/computed_signal_filter.cc
  logs/internal/line_reader.cc
  logs/internal/log_cells.cc
  logs/internal/log_columns.cc
  # estimation/
  estimation/base_parameters.cc
  estimation/closed_loop_estimation.cc
  estimation/consistent_fit.cc
  estimation/identification.cc
  estimation/joint_weighted_fit.cc
  estimation/least_squares.cc
  estimation/nonlinear_friction.cc
  estimation/drive_gains.cc
  estimation/payload.cc
  estimation/robust_fit.cc
  estimation/internal/joint_factors.cc
  estimation/internal/correlated_std.cc
  estimation/internal/newey_west.cc
  estimation/internal/two_lane_fold.cc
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
          ${IDENT_TINYXML_LIBRARY} assimp::assimp Qhull::qhull_r mujoco::mujoco SQLite::SQLite3 ${IDENT_ZSTD_LIBRARY} ${IDENT_LZ4_LIBRARY}
          ${IDENT_SPQR_LIBRARY} ${IDENT_CHOLMOD_LIBRARY}
          ${IDENT_SUITESPARSECONFIG_LIBRARY})
