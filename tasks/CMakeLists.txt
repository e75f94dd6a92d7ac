# One function per task a user runs, over one options struct and one result
# struct, shared by the CLIs and the Python module.
add_library(tasks
  excitation_run.cc
  excite_task.cc
  model_choice.cc
  identify_task.cc
  inspect_task.cc
  simulate_task.cc
  identify_closed_loop.cc
  identify_payload.cc
  internal/identify_setup.cc
)
target_compile_options(tasks PRIVATE ${IDENT_WARNINGS})
target_precompile_headers(tasks REUSE_FROM reports)
target_link_libraries(tasks PUBLIC reports)
