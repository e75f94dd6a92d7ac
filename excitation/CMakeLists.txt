add_library(excitation
  coefficients_file.cc
  constraints_alone.cc
  controller_export.cc
  excitation_design.cc
  fourier_trajectory.cc
  rest_to_rest_move.cc
  trajectory_quality.cc
  self_collision.cc
  workspace_limits.cc
)
target_compile_options(excitation PRIVATE ${IDENT_WARNINGS})
target_precompile_headers(excitation REUSE_FROM ident)
target_link_libraries(excitation PUBLIC ident PRIVATE Ceres::ceres nlohmann_json::nlohmann_json)
