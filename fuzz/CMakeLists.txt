# libFuzzer harnesses for every loader, built with clang apart from the main
# build (scripts/fuzz.sh configures it in build-fuzz/). Only the sources the
# loaders need are compiled, with -fsanitize=fuzzer-no-link,address,undefined,
# so the build stays small and needs neither PCL, CGAL, Embree nor OpenCV.
cmake_minimum_required(VERSION 3.25)
project(anamorph_fuzz LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz harnesses need clang (libFuzzer); configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(assimp 5.2 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(TBB REQUIRED)  # optics' artifact classification runs its per-face loops in parallel

get_filename_component(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/.. ABSOLUTE)
set(SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)

# The loaders, instrumented for coverage and sanitized.
add_library(fuzz_loaders STATIC
  ${ROOT}/mesh/src/atomic_file.cpp
  ${ROOT}/mesh/src/bounding_box.cpp
  ${ROOT}/mesh/src/byte_reader.cpp
  ${ROOT}/mesh/src/io.cpp
  ${ROOT}/mesh/src/json_reader.cpp
  ${ROOT}/mesh/src/obj_reader.cpp
  ${ROOT}/mesh/src/ply_reader.cpp
  ${ROOT}/mesh/src/primitives.cpp
  ${ROOT}/mesh/src/signed_volume.cpp
  ${ROOT}/mesh/src/stl_reader.cpp
  ${ROOT}/mesh/src/transform.cpp
  ${ROOT}/mesh/src/validate.cpp
  ${ROOT}/mesh/src/vertex_normals.cpp
  ${ROOT}/mesh/src/weld.cpp
  ${ROOT}/scan/src/colmap_model.cpp
  ${ROOT}/scan/src/io.cpp
  ${ROOT}/scan/src/lzf.cpp
  ${ROOT}/scan/src/markers.cpp
  ${ROOT}/scan/src/pcd_reader.cpp
  ${ROOT}/optics/src/artifacts.cpp
  ${ROOT}/optics/src/camera.cpp
  ${ROOT}/optics/src/deform_options.cpp
  ${ROOT}/optics/src/installation.cpp
  ${ROOT}/optics/src/optimize_spec.cpp
  ${ROOT}/optics/src/quadric_patch.cpp
  ${ROOT}/optics/src/shapes.cpp
  ${ROOT}/optics/src/verification.cpp
  ${ROOT}/optics/src/viewing_zone_options.cpp
  ${ROOT}/press/src/bulge_model.cpp
  ${ROOT}/press/src/material.cpp
  ${ROOT}/press/src/press_config.cpp
  ${ROOT}/press/src/register_codec.cpp)
target_include_directories(fuzz_loaders PUBLIC
  ${ROOT}/mesh/include ${ROOT}/scan/include ${ROOT}/optics/include ${ROOT}/press/include)
target_include_directories(fuzz_loaders PRIVATE ${ROOT}/scan/src ${ROOT}/optics/src)
target_compile_options(fuzz_loaders PRIVATE -fsanitize=fuzzer-no-link ${SANITIZE})
target_link_libraries(fuzz_loaders PUBLIC Eigen3::Eigen assimp::assimp nlohmann_json::nlohmann_json TBB::tbb)

set(HARNESSES ply stl obj pcd xyz markers colmap_text colmap_binary installation press_config material)
foreach(name ${HARNESSES})
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer ${SANITIZE})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer ${SANITIZE})
  target_link_libraries(fuzz_${name} PRIVATE fuzz_loaders)
endforeach()
