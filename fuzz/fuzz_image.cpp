// Image decoding as find-trail and eval-images read a photograph.
#include <cstdint>

#include "fuzz_support.hpp"
#include "trail/loop/photographs.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string file = trail::fuzz::Write("photo.img", trail::fuzz::Text(data, size)).string();
  trail::fuzz::Rejected([&] { trail::loop::ReadPhotograph(file); });
  return 0;
}
