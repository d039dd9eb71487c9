# scan: import, clean, register and fit scans of a polished mirror (issue 4).
anamorph_add_module(scan
  src/aperture.cpp
  src/circle_fit.cpp
  src/clean.cpp
  src/colmap_model.cpp
  src/fit.cpp
  src/fixture.cpp
  src/height_field.cpp
  src/io.cpp
  src/legendre.cpp
  src/lzf.cpp
  src/marker_corners.cpp
  src/marker_scale.cpp
  src/markers.cpp
  src/mirror_mesh.cpp
  src/pcd_reader.cpp
  src/photo_checks.cpp
  src/photo_report.cpp
  src/photos.cpp
  src/pipeline.cpp
  src/plane_ransac.cpp
  src/point_index.cpp
  src/point_cloud.cpp
  src/register.cpp
  src/register_coarse.cpp
  src/report.cpp
  src/ring_pattern.cpp
  src/run.cpp
  src/save_simulated_scans.cpp
  src/scene_check.cpp
  src/scene_generator.cpp
  src/segment.cpp
  src/simulate.cpp
  src/surface_model.cpp
  src/zernike.cpp)
# PCL's headers in one file of their own (slow to compile, and not in a batch).
set_source_files_properties(src/plane_ransac.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_link_libraries(anamorph_scan
  PUBLIC anamorph::mesh Eigen3::Eigen
  PRIVATE pcl_sample_consensus pcl_common nanoflann::nanoflann Ceres::ceres opencv_core opencv_imgproc opencv_calib3d opencv_aruco
          nlohmann_json::nlohmann_json TBB::tbb)
target_include_directories(anamorph_scan SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
if(COLMAP_EXECUTABLE)
  target_compile_definitions(anamorph_scan PRIVATE ANAMORPH_COLMAP_EXECUTABLE="${COLMAP_EXECUTABLE}")
endif()
