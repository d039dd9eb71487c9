// The installation JSON through optics::LoadInstallation.
#include <cstdint>

#include "anamorph/mesh/error.h"
#include "anamorph/optics/installation.h"
#include "input_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = anamorph::fuzz::WriteInput("installation.json", data, size);
  try {
    anamorph::optics::LoadInstallation(path);
  } catch (const anamorph::Error&) {
  }
  return 0;
}
