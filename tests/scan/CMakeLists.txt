anamorph_add_test(scan_tests
  SOURCES clean_test.cpp fit_test.cpp io_test.cpp legendre_test.cpp loaders_test.cpp pipeline_test.cpp register_test.cpp
          ring_pattern_test.cpp
          photo_checks_test.cpp point_index_test.cpp scenes_test.cpp zernike_test.cpp pcl_baseline.cpp
  LIBS anamorph::scan ${PCL_LIBRARIES} TBB::tbb
  COST 20)
target_include_directories(scan_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/scan/src)
target_include_directories(scan_tests SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
if(COLMAP_EXECUTABLE)
  anamorph_add_test(scan_photos_tests
    SOURCES marker_corners_test.cpp marker_scale_test.cpp photos_test.cpp photo_scenes_test.cpp photo_scene.cpp
    LIBS anamorph::scan opencv_core opencv_imgproc opencv_imgcodecs opencv_aruco
    COST 20)
  target_include_directories(scan_photos_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(scan_photos_tests PRIVATE ANAMORPH_TEST_COLMAP="${COLMAP_EXECUTABLE}")
endif()
# The program itself (builds the whole `anamorph` command first).
anamorph_add_test(scan_cli_tests SOURCES cli_test.cpp LIBS nlohmann_json::nlohmann_json COST 20)
target_compile_definitions(scan_cli_tests PRIVATE ANAMORPH_PROGRAM="$<TARGET_FILE:anamorph>")
add_dependencies(scan_cli_tests anamorph)
