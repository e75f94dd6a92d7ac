# The preview's 3D scene: reports/web/preview_scene.js and three.js bundled
# by esbuild into one script (scripts/install_deps.sh installs both from
# reports/web/package-lock.json), compiled in as a string so that every page
# carries it and opens offline.
set(web ${CMAKE_CURRENT_SOURCE_DIR}/web)
find_program(IDENT_ESBUILD esbuild PATHS ${web}/node_modules/.bin NO_DEFAULT_PATH)
if(NOT IDENT_ESBUILD OR NOT EXISTS ${web}/node_modules/three/package.json)
  message(FATAL_ERROR "reports/web/node_modules: expected three.js and esbuild "
          "there, found none: run scripts/install_deps.sh (npm ci in reports/web)")
endif()
# One entry of reports/web: bundled, then compiled in as FUNCTION().
set(web_sources)
function(ident_web_script entry function)
  set(bundle ${CMAKE_CURRENT_BINARY_DIR}/${entry}.bundle.js)
  set(source ${CMAKE_CURRENT_BINARY_DIR}/${entry}_script.cc)
  file(GLOB modules ${web}/*.js)
  add_custom_command(OUTPUT ${bundle}
    COMMAND ${IDENT_ESBUILD} ${web}/${entry}.js --bundle --minify
            --format=iife --target=es2020 --log-level=warning --outfile=${bundle}
    DEPENDS ${modules} ${web}/package-lock.json
            ${web}/node_modules/three/package.json
    COMMENT "Bundling reports/web/${entry}.js")
  add_custom_command(OUTPUT ${source}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${bundle} -DOUTPUT=${source}
            -DFUNCTION=${function} -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
    DEPENDS ${bundle} ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake)
  set_source_files_properties(${source} PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
  set(web_sources ${web_sources} ${source} PARENT_SCOPE)
endfunction()
ident_web_script(preview_scene PreviewSceneScript)
ident_web_script(preview_plots PreviewPlotsScript)
ident_web_script(report_page ReportPageScript)
ident_web_script(payload_page PayloadPageScript)

add_library(reports
  excitation_preview.cc
  html_text.cc
  identification_report.cc
  model_export.cc
  payload_report.cc
  preview_scene.cc
  ${web_sources}
  robot_inspection.cc
  simulation_sidecar.cc
)
target_compile_options(reports PRIVATE ${IDENT_WARNINGS})
# Its own: ident's is built with Ceres' definitions, which reports lacks.
target_precompile_headers(reports PRIVATE ${IDENT_LIBRARY_HEADERS}
                          <nlohmann/json.hpp>)
target_link_libraries(reports PUBLIC ident excitation nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp)
