# The front ends: thin mains that parse options into a task's struct and
# print its result. They are built into build/ident/, where the README and
# users' scripts have always found them.
function(ident_executable name)
  add_executable(${name} ${name}_main.cc)
  set_target_properties(${name} PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/ident)
  target_compile_options(${name} PRIVATE ${IDENT_WARNINGS})
  target_link_libraries(${name} PRIVATE tasks CLI11::CLI11)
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
