anamorph_add_benchmark(scan_bench SOURCES scan_bench.cpp LIBS anamorph::scan)
# Seeded random scenes and the unseen scene of issue 12: success rate and error distribution.
anamorph_add_benchmark(scenes_bench SOURCES scenes_bench.cpp LIBS anamorph::scan)
