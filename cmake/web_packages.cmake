# The browser libraries of studio/web/package.json (three.js, Chart.js, and
# playwright-core for the browser tests), installed with `npm ci` into
# build/npm at build time. The studio serves them and the piece report inlines
# Chart.js, so no page needs the network when it runs.
find_program(NPM_EXECUTABLE npm REQUIRED)
set(ANAMORPH_NPM_DIR ${PROJECT_BINARY_DIR}/npm)
set(ANAMORPH_NODE_MODULES ${ANAMORPH_NPM_DIR}/node_modules)
set(ANAMORPH_NPM_STAMP ${ANAMORPH_NPM_DIR}/npm-ci.stamp)
set(ANAMORPH_CHART_JS ${ANAMORPH_NODE_MODULES}/chart.js/dist/chart.umd.min.js)
set(web_package_files ${PROJECT_SOURCE_DIR}/studio/web/package.json ${PROJECT_SOURCE_DIR}/studio/web/package-lock.json)
add_custom_command(
  OUTPUT ${ANAMORPH_NPM_STAMP}
  BYPRODUCTS ${ANAMORPH_CHART_JS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${ANAMORPH_NPM_DIR}
  COMMAND ${CMAKE_COMMAND} -E copy ${web_package_files} ${ANAMORPH_NPM_DIR}/
  COMMAND ${NPM_EXECUTABLE} ci --no-audit --no-fund --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch ${ANAMORPH_NPM_STAMP}
  WORKING_DIRECTORY ${ANAMORPH_NPM_DIR}
  DEPENDS ${web_package_files}
  COMMENT "npm ci (three.js, Chart.js, playwright-core)"
  VERBATIM)
add_custom_target(web_packages DEPENDS ${ANAMORPH_NPM_STAMP})

# anamorph_embed_text(TARGET NAME FILE): FILE's text as the C++ function
# `std::string_view NAME()` in namespace anamorph, compiled into TARGET.
function(anamorph_embed_text target name file)
  set(source ${CMAKE_CURRENT_BINARY_DIR}/${name}.cpp)
  add_custom_command(
    OUTPUT ${source}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${file} -DOUTPUT=${source} -DNAME=${name}
            -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
    DEPENDS ${file} ${ANAMORPH_NPM_STAMP} ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
    COMMENT "embedding ${file}"
    VERBATIM)
  target_sources(${target} PRIVATE ${source})
  set_source_files_properties(${source} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  add_dependencies(${target} web_packages)
endfunction()
