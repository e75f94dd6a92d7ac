add_library(excitation
  fourier_trajectory.cc
  trajectory_quality.cc
)
target_compile_options(excitation PRIVATE ${IDENT_WARNINGS})
target_link_libraries(excitation PUBLIC ident)
