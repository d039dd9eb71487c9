anamorph_add_benchmark(scan_bench SOURCES scan_bench.cpp LIBS anamorph::scan)
