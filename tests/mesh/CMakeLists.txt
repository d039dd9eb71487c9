anamorph_add_test(mesh_tests
  SOURCES analyse_edges_test.cpp encode_test.cpp io_test.cpp json_reader_test.cpp primitives_test.cpp readers_test.cpp run_program_test.cpp
          staging_dir_test.cpp statistics_test.cpp transform_test.cpp validate_test.cpp
  LIBS anamorph::mesh)
# Its own program: OpenCV's imgcodecs, the peer it is checked against, is slow to load.
anamorph_add_test(image_file_tests
  SOURCES image_file_test.cpp
  LIBS anamorph::mesh opencv_core opencv_imgcodecs ZLIB::ZLIB)
