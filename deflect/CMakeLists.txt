# deflect: phase-measuring deflectometry of polished mirrors (issue 18).
anamorph_add_module(deflect
  src/calibrate.cpp
  src/decode.cpp
  src/decode_output.cpp
  src/dome.cpp
  src/height_field.cpp
  src/joint_refinement.cpp
  src/markers.cpp
  src/patterns.cpp
  src/phase.cpp
  src/photo_features.cpp
  src/rig.cpp
  src/simulate.cpp)
target_link_libraries(anamorph_deflect
  PUBLIC anamorph::mesh Eigen3::Eigen opencv_core  # patterns.h: RenderFrame returns a cv::Mat
  PRIVATE opencv_imgproc opencv_calib3d opencv_aruco nlohmann_json::nlohmann_json TBB::tbb Ceres::ceres)
target_include_directories(anamorph_deflect SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
