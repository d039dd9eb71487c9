// COLMAP text models through LoadColmapModel. The input holds cameras,
// images and points3D one after the other, split at the line "####".
#include <cstdint>
#include <string_view>

#include "anamorph/mesh/error.h"
#include "anamorph/scan/photos.h"
#include "input_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  const char* names[3] = {"cameras.txt", "images.txt", "points3D.txt"};
  const auto folder = anamorph::fuzz::FuzzFolder() / "colmap_text";
  std::filesystem::create_directories(folder);
  for (int part = 0; part < 3; ++part) {
    const std::size_t split = part < 2 ? rest.find("\n####\n") : std::string_view::npos;
    const std::string_view bytes = rest.substr(0, split);
    anamorph::fuzz::WriteInput(std::string("colmap_text/") + names[part], reinterpret_cast<const std::uint8_t*>(bytes.data()),
                               bytes.size());
    rest = split == std::string_view::npos ? std::string_view() : rest.substr(split + 6);
  }
  try {
    anamorph::scan::LoadColmapModel(folder);
  } catch (const anamorph::Error&) {
  }
  return 0;
}
