anamorph_add_benchmark(studio_bench SOURCES studio_bench.cpp
  LIBS anamorph::studio anamorph::optics PkgConfig::CPP_HTTPLIB nlohmann_json::nlohmann_json)
