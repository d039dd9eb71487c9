# The workshop loop on a piece folder: layout, step records and staleness,
# each step run with the conventional paths, the demo and the piece report.
find_package(OpenSSL REQUIRED)
anamorph_add_module(piece
  src/base64.cpp
  src/deflect_step.cpp
  src/demo.cpp
  src/demo_deflect.cpp
  src/fab_step.cpp
  src/new_piece.cpp
  src/predicted_dome.cpp
  src/press_step.cpp
  src/report.cpp
  src/report_charts.cpp
  src/scan_step.cpp
  src/sculpt_step.cpp
  src/stale_warnings.cpp
  src/status.cpp
  src/step_record.cpp)
# PUBLIC: each step's header (press_step.h, scan_step.h, ...) takes and returns
# its module's options and results; a consumer includes only the steps it runs.
target_link_libraries(anamorph_piece
  PUBLIC anamorph::mesh anamorph::optics anamorph::scan anamorph::deflect anamorph::press anamorph::fab nlohmann_json::nlohmann_json
  PRIVATE OpenSSL::Crypto)
target_compile_definitions(anamorph_piece PRIVATE ANAMORPH_VERSION="${PROJECT_VERSION}")
# The report's charts: Chart.js and studio/web/charts.js inlined in the page.
anamorph_embed_text(anamorph_piece ChartJsSource ${ANAMORPH_CHART_JS})
anamorph_embed_text(anamorph_piece ChartsScriptSource ${PROJECT_SOURCE_DIR}/studio/web/charts.js)
