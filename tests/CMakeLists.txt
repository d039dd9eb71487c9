find_package(GTest REQUIRED)
include(GoogleTest)
# Tests mirror the module tree; a module's folder appears once it has tests.
foreach(module mesh chart optics scan press fab deflect piece studio apps e2e)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
