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
set(scene_bundle ${CMAKE_CURRENT_BINARY_DIR}/preview_scene.bundle.js)
set(scene_source ${CMAKE_CURRENT_BINARY_DIR}/preview_scene_script.cc)
add_custom_command(OUTPUT ${scene_bundle}
  COMMAND ${IDENT_ESBUILD} ${web}/preview_scene.js --bundle --minify
          --format=iife --target=es2020 --log-level=warning
          --outfile=${scene_bundle}
  DEPENDS ${web}/preview_scene.js ${web}/package-lock.json
          ${web}/node_modules/three/package.json
  COMMENT "Bundling the preview's 3D scene with three.js")
add_custom_command(OUTPUT ${scene_source}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${scene_bundle} -DOUTPUT=${scene_source}
          -DFUNCTION=PreviewSceneScript -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${scene_bundle} ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake)

add_library(reports
  excitation_preview.cc
  html_text.cc
  identification_report.cc
  model_export.cc
  payload_report.cc
  preview_scene.cc
  ${scene_source}
  robot_inspection.cc
  simulation_sidecar.cc
)
target_compile_options(reports PRIVATE ${IDENT_WARNINGS})
# Its own: ident's is built with Ceres' definitions, which reports lacks.
target_precompile_headers(reports PRIVATE ${IDENT_LIBRARY_HEADERS}
                          <nlohmann/json.hpp>)
set_source_files_properties(${scene_source} PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
target_link_libraries(reports PUBLIC ident excitation nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp)
