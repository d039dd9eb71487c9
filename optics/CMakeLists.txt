anamorph_add_module(optics
  src/artifact_energy.cpp
  src/artifacts.cpp
  src/camera.cpp
  src/cap_torn_borders.cpp
  src/deform.cpp
  src/deform_options.cpp
  src/embree_backend.cpp
  src/folded_faces_csv.cpp
  src/folds.cpp
  src/resolve_folds.cpp
  src/installation.cpp
  src/installation_moves.cpp
  src/installation_writer.cpp
  src/mesh_scene.cpp
  src/optics_scene.cpp
  src/optimize.cpp
  src/optimize_defaults.cpp
  src/optimize_spec.cpp
  src/pattern_search.cpp
  src/povray_check.cpp
  src/quadric_patch.cpp
  src/render.cpp
  src/sculpt.cpp
  src/shapes.cpp
  src/snell.cpp
  src/stereo_placement.cpp
  src/stereo_vertices_csv.cpp
  src/sweet_spot.cpp
  src/trace_path.cpp
  src/verification.cpp
  src/verify_through_optics.cpp
  src/view_images.cpp
  src/viewing_zone.cpp
  src/viewing_zone_json.cpp
  src/viewing_zone_options.cpp
  src/viewing_zone_png.cpp)
target_link_libraries(anamorph_optics
  PUBLIC anamorph::mesh
  PRIVATE anamorph::chart CGAL::CGAL embree TBB::tbb opencv_core opencv_imgproc nlohmann_json::nlohmann_json)
# The cap triangulation instantiates CGAL's constrained Delaunay triangulation:
# a long compile of its own, kept out of the batches.
set_source_files_properties(src/cap_torn_borders.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
