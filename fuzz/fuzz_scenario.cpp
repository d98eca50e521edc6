// The scenario reader, includes and all: the input is a scenario file beside
// two files it may include (base.yaml, and loop.yaml, which includes itself).
#include <cstdint>

#include "fuzz_support.hpp"
#include "trail/scenario/load.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  trail::fuzz::Write("base.yaml", "seed: 3\nworld:\n  trail: {length_m: 60}\ncamera: {width: 160, height: 120}\n");
  trail::fuzz::Write("loop.yaml", "include: loop.yaml\n");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string text = trail::fuzz::Text(data, size);
  trail::fuzz::Rejected([&] { trail::scenario::ParseScenario(text, (trail::fuzz::Scratch() / "fuzz.yaml").string()); });
  return 0;
}
