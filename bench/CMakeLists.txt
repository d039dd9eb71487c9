# Benchmark programs (Google Benchmark): they print figures and assert nothing.
# They are not part of `all`, so the test build stays short on a fresh machine:
# `cmake --build build --target benchmarks` builds them all (CI does, after the tests).
find_package(benchmark REQUIRED)
add_custom_target(benchmarks)
function(anamorph_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} EXCLUDE_FROM_ALL ${ARG_SOURCES})
  add_dependencies(benchmarks ${name})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark anamorph_warnings)
  target_compile_definitions(${name} PRIVATE ANAMORPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endfunction()
# Each module's benchmarks live in bench/<module>/.
foreach(module optics scan press fab studio)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
