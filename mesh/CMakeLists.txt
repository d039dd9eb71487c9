anamorph_add_module(mesh
  src/atomic_file.cpp
  src/bounding_box.cpp
  src/io.cpp
  src/primitives.cpp
  src/signed_volume.cpp
  src/transform.cpp
  src/validate.cpp
  src/vertex_normals.cpp)
target_link_libraries(anamorph_mesh PUBLIC Eigen3::Eigen PRIVATE assimp::assimp)
