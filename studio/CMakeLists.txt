# studio: `anamorph studio PIECE`, the editor and the press dashboard in the
# browser. cpp-httplib stays inside src/studio_server.cpp (PRIVATE).
anamorph_add_module(studio
  src/access.cpp
  src/background_job.cpp
  src/editor_session.cpp
  src/editor_state.cpp
  src/fringe_frames.cpp
  src/fringe_image.cpp
  src/piece_files.cpp
  src/press_dashboard.cpp
  src/studio_server.cpp)
# Its session type lives in an anonymous namespace and is a member of Impl, which
# GCC flags (-Wsubobject-linkage) once the file is included into a unity batch.
set_source_files_properties(src/studio_server.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)  # GLOBAL: tests/studio use it too
find_package(Threads REQUIRED)
# piece/: the folder layout, and the dome predicted until the mirror is scanned.
# deflect/: the fringe page's frames, rendered by deflect's own sequences and code values.
target_link_libraries(anamorph_studio
  PUBLIC anamorph::piece anamorph::optics anamorph::mesh
  PRIVATE anamorph::deflect anamorph::fab anamorph::press PkgConfig::CPP_HTTPLIB nlohmann_json::nlohmann_json Threads::Threads)

# The front-end: the page, its scripts, three.js and Chart.js (installed by
# cmake/web_packages.cmake) copied into build/studio/web, which the server
# serves (no network).
set(STUDIO_WEB_DIR ${CMAKE_CURRENT_BINARY_DIR}/web)
set(STUDIO_NODE_MODULES ${ANAMORPH_NODE_MODULES} PARENT_SCOPE)
target_compile_definitions(anamorph_studio PRIVATE ANAMORPH_STUDIO_WEB_DIR="${STUDIO_WEB_DIR}")
file(GLOB studio_web_sources CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/web/*.html ${CMAKE_CURRENT_SOURCE_DIR}/web/*.js ${CMAKE_CURRENT_SOURCE_DIR}/web/*.css)
set(three ${ANAMORPH_NODE_MODULES}/three)
add_custom_command(
  OUTPUT ${STUDIO_WEB_DIR}/web.stamp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${STUDIO_WEB_DIR}/vendor
  COMMAND ${CMAKE_COMMAND} -E copy ${studio_web_sources} ${STUDIO_WEB_DIR}/
  COMMAND ${CMAKE_COMMAND} -E copy ${three}/build/three.module.js ${three}/build/three.core.js
          ${three}/examples/jsm/controls/OrbitControls.js ${three}/examples/jsm/loaders/PLYLoader.js
          ${STUDIO_WEB_DIR}/vendor/
  COMMAND ${CMAKE_COMMAND} -E copy ${three}/LICENSE ${STUDIO_WEB_DIR}/vendor/three.LICENSE
  COMMAND ${CMAKE_COMMAND} -E copy ${ANAMORPH_CHART_JS} ${STUDIO_WEB_DIR}/vendor/chart.umd.min.js
  COMMAND ${CMAKE_COMMAND} -E copy ${ANAMORPH_NODE_MODULES}/chart.js/LICENSE.md ${STUDIO_WEB_DIR}/vendor/chart.js.LICENSE.md
  COMMAND ${CMAKE_COMMAND} -E touch ${STUDIO_WEB_DIR}/web.stamp
  DEPENDS ${studio_web_sources} ${ANAMORPH_NPM_STAMP}
  COMMENT "studio: web files into ${STUDIO_WEB_DIR}"
  VERBATIM)
add_custom_target(studio_web ALL DEPENDS ${STUDIO_WEB_DIR}/web.stamp)
add_dependencies(studio_web web_packages)

# `anamorph studio` (apps/cmd_studio.cpp) needs this library and the web files.
if(TARGET anamorph)
  target_link_libraries(anamorph PRIVATE anamorph::studio)
  add_dependencies(anamorph studio_web)
endif()
