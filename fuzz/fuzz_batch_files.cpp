// The sweep and tuning readers (and the sweep's plan): the first byte picks
// which, the rest is the file, beside a base scenario it may name.
#include <cstdint>

#include "fuzz_support.hpp"
#include "trail/batch/sweep.hpp"
#include "trail/batch/tune.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  trail::fuzz::Write("base.yaml", "seed: 3\nworld:\n  trail: {length_m: 60}\n");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string text = trail::fuzz::Text(data + 1, size - 1);
  const std::string file = trail::fuzz::Write("batch.yaml", text).string();
  if (data[0] % 2 == 0)
    trail::fuzz::Rejected([&] {
      const trail::batch::SweepSpec spec = trail::batch::LoadSweep(file);
      trail::batch::PlanSweep(spec);
    });
  else
    trail::fuzz::Rejected([&] { trail::batch::LoadTune(file); });
  return 0;
}
