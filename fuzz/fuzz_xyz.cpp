// The XYZ scan reader through ParseScan (reader, then ValidateCloud).
#include <cstdint>
#include <string_view>

#include "anamorph/mesh/error.h"
#include "anamorph/scan/io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    anamorph::scan::ParseScan(std::string_view(reinterpret_cast<const char*>(data), size), ".xyz", "scan file 'fuzz.xyz'");
  } catch (const anamorph::Error&) {
  }
  return 0;
}
