# fab: validation, repair, hollowing, shrink compensation, STL/3MF export and
# the fabrication report. CGAL, OpenVDB and lib3mf stay inside src/ (PRIVATE).
anamorph_add_module(fab
  src/alpha_wrap.cpp
  src/base_cut.cpp
  src/boolean.cpp
  src/bounds_volume.cpp
  src/cgal_mesh.cpp
  src/distance.cpp
  src/drain_holes.cpp
  src/export_3mf.cpp
  src/export_stl.cpp
  src/fab.cpp
  src/hollow.cpp
  src/measure.cpp
  src/repair_solid.cpp
  src/report.cpp
  src/run_fab.cpp
  src/self_intersections.cpp
  src/shrink.cpp
  src/solids.cpp
  src/validate_solid.cpp
  src/wall_thickness.cpp)
# Batched by hand: the CGAL files in two batches of their own (each instantiates
# the same Surface_mesh, kernel and AABB machinery, so two batches compile in
# two thirds of the time of eight files), OpenVDB and lib3mf each alone, and the
# light files together. Two long batches keep both cores busy.
set_target_properties(anamorph_fab PROPERTIES UNITY_BUILD_MODE GROUP)
set_source_files_properties(src/alpha_wrap.cpp src/boolean.cpp src/bounds_volume.cpp src/distance.cpp
  PROPERTIES UNITY_GROUP cgal_constructions)
set_source_files_properties(src/cgal_mesh.cpp src/repair_solid.cpp src/self_intersections.cpp src/validate_solid.cpp
  PROPERTIES UNITY_GROUP cgal_repair)
set_source_files_properties(src/base_cut.cpp src/drain_holes.cpp src/export_stl.cpp src/fab.cpp
  src/measure.cpp src/report.cpp src/run_fab.cpp src/shrink.cpp src/solids.cpp src/wall_thickness.cpp
  PROPERTIES UNITY_GROUP light)
target_include_directories(anamorph_fab PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(anamorph_fab SYSTEM PRIVATE ${LIB3MF_INCLUDE_DIR})
# The self-intersection test (its slabs in parallel; CGAL's own on
# non-manifold input) and the distance queries use TBB;
# hole fairing uses Eigen's sparse solvers.
target_compile_definitions(anamorph_fab PRIVATE CGAL_LINKED_WITH_TBB CGAL_EIGEN3_ENABLED)
target_link_libraries(anamorph_fab
  PUBLIC anamorph::mesh
  PRIVATE anamorph::chart CGAL::CGAL OpenVDB::openvdb TBB::tbb ${LIB3MF_LIBRARY} nlohmann_json::nlohmann_json
          opencv_core opencv_imgproc)
