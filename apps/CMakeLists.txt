# One file per sub-command (cmd_*.cpp); each registers itself with the dispatcher.
file(GLOB command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(anamorph main.cpp ${command_sources})
target_link_libraries(anamorph PRIVATE anamorph::mesh CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb anamorph_warnings)
foreach(module optics scan press fab deflect piece)
  if(TARGET anamorph_${module})
    target_link_libraries(anamorph PRIVATE anamorph::${module})
  endif()
endforeach()
# Put the program at the top of the build folder: build/anamorph.
set_target_properties(anamorph PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}
  UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)  # each command file parses CLI11 and the modules' headers
