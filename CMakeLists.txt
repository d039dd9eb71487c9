cmake_minimum_required(VERSION 3.25)
# C is enabled because PCL's CMake config pulls VTK, whose VTK::mpi target needs it.
project(anamorph VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# GNU ld spends 20-60 s of wall time on each program that links PCL, VTK and CGAL;
# lld links the same program in 1-3 s. A cold build links about thirty programs.
option(ANAMORPH_USE_LLD "Link with lld when the compiler accepts -fuse-ld=lld" ON)
if(ANAMORPH_USE_LLD)
  include(CheckLinkerFlag)
  check_linker_flag(CXX "-fuse-ld=lld" ANAMORPH_LINKER_ACCEPTS_LLD)
  if(ANAMORPH_LINKER_ACCEPTS_LLD)
    add_link_options(-fuse-ld=lld)
  else()
    message(STATUS "lld not found: linking with the default linker (scripts/setup.sh installs lld)")
  endif()
endif()

option(ANAMORPH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ANAMORPH_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

# Every dependency of the suite, found once here (see DESIGN.md). Never add
# -march=native or AVX flags: Debian's PCL is built without them.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
# imgcodecs only as the tests' peer: the programs read and write images with libpng
# and libjpeg (mesh/image_file.h).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d aruco)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(Ceres 2 REQUIRED)
find_package(PCL 1.13 REQUIRED COMPONENTS common io kdtree search filters features sample_consensus segmentation registration surface)
find_package(CGAL 5.5 REQUIRED)
find_package(assimp 5.2 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(nanoflann 1.4 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus>=3.1)
pkg_check_modules(LIBSERIAL REQUIRED IMPORTED_TARGET libserial>=1.0)
# Debian ships FindOpenVDB.cmake in an architecture folder; find it rather than name it.
find_path(OPENVDB_CMAKE_MODULE_DIR FindOpenVDB.cmake
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB /usr/lib/cmake/OpenVDB /usr/local/lib/cmake/OpenVDB
  REQUIRED)
list(APPEND CMAKE_MODULE_PATH "${OPENVDB_CMAKE_MODULE_DIR}")
find_package(OpenVDB REQUIRED)
find_path(LIB3MF_INCLUDE_DIR NAMES Model/COM/NMR_DLLInterfaces.h PATH_SUFFIXES lib3mf REQUIRED)
find_library(LIB3MF_LIBRARY NAMES 3MF 3mf REQUIRED)
find_program(COLMAP_EXECUTABLE colmap)

include(cmake/anamorph_module.cmake)
include(cmake/web_packages.cmake)

add_subdirectory(mesh)
add_subdirectory(chart)
add_subdirectory(optics)
add_subdirectory(scan)
add_subdirectory(press)
add_subdirectory(fab)
add_subdirectory(deflect)
add_subdirectory(piece)
add_subdirectory(apps)
add_subdirectory(studio)  # after apps: it links itself into the anamorph program

if(ANAMORPH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ANAMORPH_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
