add_library(reports
  excitation_preview.cc
  html_text.cc
  identification_report.cc
  model_export.cc
  payload_report.cc
  robot_inspection.cc
  simulation_sidecar.cc
)
target_compile_options(reports PRIVATE ${IDENT_WARNINGS})
# Its own: ident's is built with Ceres' definitions, which reports lacks.
target_precompile_headers(reports PRIVATE ${IDENT_LIBRARY_HEADERS}
                          <nlohmann/json.hpp>)
target_link_libraries(reports PUBLIC ident excitation nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp)
