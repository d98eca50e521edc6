// The mesh loader a scenario's props go through (assimp plus our checks):
// the first byte picks the format by extension, the rest is the file.
#include <cstdint>

#include "fuzz_support.hpp"
#include "trail/render/mesh_library.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const char* const kExtensions[] = {".obj", ".ply", ".off", ".stl", ".gltf"};
  const std::string ext = kExtensions[data[0] % 5];
  const std::string file = trail::fuzz::Write("mesh" + ext, trail::fuzz::Text(data + 1, size - 1)).string();
  trail::fuzz::Rejected([&] { trail::render::LoadMesh(file); });
  return 0;
}
