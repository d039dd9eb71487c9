anamorph_add_module(mesh
  src/atomic_file.cpp
  src/bounding_box.cpp
  src/byte_reader.cpp
  src/image_file.cpp
  src/io.cpp
  src/obj_reader.cpp
  src/ply_reader.cpp
  src/primitives.cpp
  src/run_program.cpp
  src/signed_volume.cpp
  src/staging_dir.cpp
  src/stl_reader.cpp
  src/transform.cpp
  src/validate.cpp
  src/vertex_normals.cpp
  src/weld.cpp)
target_link_libraries(anamorph_mesh PUBLIC Eigen3::Eigen opencv_core PRIVATE assimp::assimp PNG::PNG JPEG::JPEG)
