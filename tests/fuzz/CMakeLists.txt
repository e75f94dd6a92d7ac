# libFuzzer targets, one per reader (configure with clang and
# -DIDENT_FUZZ=ON; scripts/fuzz.sh does both and runs them).
function(ident_fuzzer name)
  add_executable(${name}_fuzzer ${name}_fuzzer.cc)
  target_compile_options(${name}_fuzzer PRIVATE ${IDENT_WARNINGS})
  target_include_directories(${name}_fuzzer PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name}_fuzzer PRIVATE ${ARGN})
  target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name}_fuzzer PRIVATE
    IDENT_DATASETS_DIR="${PROJECT_SOURCE_DIR}/datasets")
endfunction()

ident_fuzzer(model_yaml ident)
ident_fuzzer(urdf ident)
ident_fuzzer(log_csv ident)
ident_fuzzer(trajectory_csv ident)
ident_fuzzer(coefficients_json excitation)
ident_fuzzer(log_format ident)
ident_fuzzer(payload_yaml ident)
ident_fuzzer(srdf ident)
ident_fuzzer(mesh ident)
ident_fuzzer(ros2_bag_mcap ident)
ident_fuzzer(ros2_bag_sqlite ident)
ident_fuzzer(joint_state_cdr ident)
