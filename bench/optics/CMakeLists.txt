anamorph_add_benchmark(optics_bench SOURCES optics_bench.cpp LIBS anamorph::optics embree TBB::tbb)
