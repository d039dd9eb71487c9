anamorph_add_test(chart_tests
  SOURCES ticks_test.cpp render_charts_test.cpp
  LIBS anamorph::chart anamorph::mesh)
