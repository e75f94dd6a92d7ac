find_package(Ceres 2.1 REQUIRED)

add_library(excitation
  excitation_design.cc
  fourier_trajectory.cc
  trajectory_quality.cc
)
target_compile_options(excitation PRIVATE ${IDENT_WARNINGS})
target_link_libraries(excitation PUBLIC ident PRIVATE Ceres::ceres)
