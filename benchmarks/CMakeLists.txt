find_package(benchmark REQUIRED)
add_executable(dynamics_benchmark dynamics_benchmark.cc reference_dynamics.cc)
target_compile_options(dynamics_benchmark PRIVATE ${IDENT_WARNINGS})
target_link_libraries(dynamics_benchmark PRIVATE ident benchmark::benchmark)
target_compile_definitions(dynamics_benchmark PRIVATE
  IDENT_DATASETS_DIR="${PROJECT_SOURCE_DIR}/datasets"
  IDENT_SHARED_ROBOTS_DIR="${PROJECT_SOURCE_DIR}/../shared/robots")

add_executable(log_benchmark log_benchmark.cc)
target_compile_options(log_benchmark PRIVATE ${IDENT_WARNINGS})
target_link_libraries(log_benchmark PRIVATE ident benchmark::benchmark)
target_compile_definitions(log_benchmark PRIVATE
  IDENT_DATASETS_DIR="${PROJECT_SOURCE_DIR}/datasets")

add_executable(excitation_benchmark excitation_benchmark.cc)
target_compile_options(excitation_benchmark PRIVATE ${IDENT_WARNINGS})
target_link_libraries(excitation_benchmark PRIVATE excitation benchmark::benchmark)
target_compile_definitions(excitation_benchmark PRIVATE
  IDENT_DATASETS_DIR="${PROJECT_SOURCE_DIR}/datasets")

add_executable(long_log_writer long_log_writer.cc)
target_compile_options(long_log_writer PRIVATE ${IDENT_WARNINGS})
target_link_libraries(long_log_writer PRIVATE excitation)

add_executable(closed_loop_monte_carlo closed_loop_monte_carlo.cc)
target_compile_options(closed_loop_monte_carlo PRIVATE ${IDENT_WARNINGS})
target_link_libraries(closed_loop_monte_carlo PRIVATE excitation)

add_executable(fold_benchmark fold_benchmark.cc)
target_compile_options(fold_benchmark PRIVATE ${IDENT_WARNINGS})
target_link_libraries(fold_benchmark PRIVATE ident benchmark::benchmark)
target_compile_definitions(fold_benchmark PRIVATE
  IDENT_DATASETS_DIR="${PROJECT_SOURCE_DIR}/datasets")
