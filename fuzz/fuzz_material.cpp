// The material JSON through press::LoadMaterial.
#include <cstdint>

#include "anamorph/mesh/error.h"
#include "anamorph/press/material.h"
#include "input_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = anamorph::fuzz::WriteInput("material.json", data, size);
  try {
    anamorph::press::LoadMaterial(path);
  } catch (const anamorph::Error&) {
  }
  return 0;
}
