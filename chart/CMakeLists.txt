# Charts as PNG (title, axes with units, 1-2-5 ticks, legend) for press, optics
# and fab. PLplot and its cairo driver stay PRIVATE.
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
anamorph_add_module(chart
  src/chart_check.cpp
  src/render_charts.cpp
  src/ticks.cpp)
target_link_libraries(anamorph_chart PUBLIC anamorph::mesh opencv_core PRIVATE PkgConfig::PLPLOT)
