anamorph_add_benchmark(scan_bench SOURCES scan_bench.cpp LIBS anamorph::scan)
# Seeded random scenes and the unseen scene of issue 12: success rate and error distribution.
anamorph_add_benchmark(scenes_bench SOURCES scenes_bench.cpp LIBS anamorph::scan)
# Rendered photo sets through COLMAP: timings of the defaults, scale and radius errors.
if(COLMAP_EXECUTABLE)
  anamorph_add_benchmark(photos_bench SOURCES photos_bench.cpp ${PROJECT_SOURCE_DIR}/tests/scan/photo_scene.cpp
    LIBS anamorph::scan opencv_core opencv_imgproc opencv_imgcodecs opencv_aruco)
  target_include_directories(photos_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/scan)
  target_include_directories(photos_bench SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
endif()
