anamorph_add_module(optics
  src/artifact_energy.cpp
  src/artifacts.cpp
  src/camera.cpp
  src/deform.cpp
  src/embree_util.cpp
  src/installation.cpp
  src/installation_moves.cpp
  src/installation_writer.cpp
  src/json_reader.cpp
  src/mesh_scene.cpp
  src/optics_scene.cpp
  src/optimize.cpp
  src/optimize_defaults.cpp
  src/optimize_spec.cpp
  src/pattern_search.cpp
  src/quadric_patch.cpp
  src/render.cpp
  src/sculpt.cpp
  src/shapes.cpp
  src/snell.cpp
  src/staging_dir.cpp
  src/trace_path.cpp
  src/verification.cpp
  src/view_images.cpp)
target_link_libraries(anamorph_optics
  PUBLIC anamorph::mesh
  PRIVATE embree TBB::tbb opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
