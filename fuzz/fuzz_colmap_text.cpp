// COLMAP text models through LoadColmapModel. The input holds cameras,
// images and points3D one after the other, split at the line "####".
#include <cstdint>

#include "anamorph/mesh/error.h"
#include "anamorph/scan/photos.h"
#include "input_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto folder =
      anamorph::fuzz::WriteSplitInput("colmap_text", {"cameras.txt", "images.txt", "points3D.txt"}, data, size);
  try {
    anamorph::scan::LoadColmapModel(folder);
  } catch (const anamorph::Error&) {
  }
  return 0;
}
