// Marker files (id,x,y,z lines) through LoadMarkers.
#include <cstdint>

#include "anamorph/mesh/error.h"
#include "anamorph/scan/markers.h"
#include "input_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = anamorph::fuzz::WriteInput("markers.csv", data, size);
  try {
    anamorph::scan::LoadMarkers(path, 1000.0);
  } catch (const anamorph::Error&) {
  }
  return 0;
}
