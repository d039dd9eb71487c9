// The press configuration JSON through press::LoadPressConfig.
#include <cstdint>

#include "anamorph/mesh/error.h"
#include "anamorph/press/press_config.h"
#include "input_file.h"

// The material the seed configurations name, beside the input, so the
// fuzzer gets past the material lookup.
const char kMaterial[] = R"({"name": "304", "youngs_modulus_mpa": 193000, "poisson_ratio": 0.29,
  "k_mpa": 1275, "eps0": 0.0245, "n": 0.45})";

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto material = anamorph::fuzz::WriteInput(
      "304.json", reinterpret_cast<const std::uint8_t*>(kMaterial), sizeof kMaterial - 1);
  const auto path = anamorph::fuzz::WriteInput("press.json", data, size);
  try {
    anamorph::press::LoadPressConfig(path);
  } catch (const anamorph::Error&) {
  }
  return 0;
}
