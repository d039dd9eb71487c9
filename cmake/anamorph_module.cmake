# Shared compile warnings for every anamorph target.
add_library(anamorph_warnings INTERFACE)
target_compile_options(anamorph_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-unused-parameter
  # GCC 12 warns falsely on "text" + std::string once it is inlined (GCC bug 105329).
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>)

# anamorph_add_module(NAME SOURCES...) defines the library anamorph_NAME (alias
# anamorph::NAME) with its public headers under NAME/include.
function(anamorph_add_module name)
  add_library(anamorph_${name} STATIC ${ARGN})
  add_library(anamorph::${name} ALIAS anamorph_${name})
  target_include_directories(anamorph_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(anamorph_${name} PRIVATE anamorph_warnings)
  # Unity batches: most of a small file's compile time is parsing the same
  # headers. Modules whose files each instantiate CGAL or PCL turn it off.
  set_target_properties(anamorph_${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 16)
endfunction()

# anamorph_add_test(NAME SOURCES... LIBS libs... [COST seconds]) defines a
# GoogleTest program registered with CTest, one test per TEST(). COST is the
# typical time of one of its tests: a clean build folder has no timings yet,
# and CTest then starts the costliest first, so that a long test does not run
# alone at the end while the other core waits.
function(anamorph_add_test name)
  cmake_parse_arguments(ARG "" "COST;FIXTURES_SETUP" "SOURCES;LIBS" ${ARGN})
  if(NOT ARG_COST)
    set(ARG_COST 0)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main GTest::gmock nlohmann_json::nlohmann_json anamorph_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${name} PRIVATE ANAMORPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ANAMORPH_BINARY_DIR="${PROJECT_BINARY_DIR}")
  # Labelled by program, so a subset (e.g. the sanitizer build's) can be selected with `ctest -L`.
  # Built as unity batches: each test file parses GoogleTest, Eigen and the module
  # headers again, which is most of its compile time.
  set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 16)
  # FIXTURES_SETUP: what the program's tests leave behind is a ctest fixture
  # that other tests (e.g. the browser tests) require, instead of redoing it.
  set(fixture)
  if(ARG_FIXTURES_SETUP)
    set(fixture FIXTURES_SETUP ${ARG_FIXTURES_SETUP})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${name} COST ${ARG_COST} ${fixture})
endfunction()
