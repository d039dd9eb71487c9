// The press configuration JSON through press::LoadPressConfig.
#include <cstdint>

#include "anamorph/mesh/error.h"
#include "anamorph/press/press_config.h"
#include "input_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = anamorph::fuzz::WriteInput("press.json", data, size);
  try {
    anamorph::press::LoadPressConfig(path);
  } catch (const anamorph::Error&) {
  }
  return 0;
}
