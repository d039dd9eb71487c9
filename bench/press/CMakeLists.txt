anamorph_add_benchmark(press_bench
  SOURCES loop_bench.cpp
  LIBS anamorph::press)
target_compile_definitions(press_bench PRIVATE ANAMORPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ANAMORPH_BINARY_DIR="${PROJECT_BINARY_DIR}")
