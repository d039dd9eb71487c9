anamorph_add_benchmark(fab_bench SOURCES fab_bench.cpp LIBS anamorph::fab)
# The test sculptures are shared with tests/fab.
target_include_directories(fab_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/fab)
