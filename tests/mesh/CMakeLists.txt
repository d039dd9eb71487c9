anamorph_add_test(mesh_tests
  SOURCES io_test.cpp primitives_test.cpp readers_test.cpp transform_test.cpp validate_test.cpp
  LIBS anamorph::mesh)
