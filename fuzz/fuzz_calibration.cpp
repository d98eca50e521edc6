// The calibration readers the robot software uses (OpenCV FileStorage YAML
// or JSON): the first byte picks the fisheye model or the pinhole camera,
// and the format by the file's extension.
#include <cstdint>

#include "fuzz_support.hpp"
#include "trail/tracker/fisheye_model.hpp"
#include "trail/tracker/pinhole_camera.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string ext = (data[0] & 2) ? ".json" : ".yaml";
  const std::string file = trail::fuzz::Write("calibration" + ext, trail::fuzz::Text(data + 1, size - 1)).string();
  if (data[0] & 1)
    trail::fuzz::Rejected([&] { trail::tracker::FisheyeModel::Load(file); });
  else
    trail::fuzz::Rejected([&] { trail::tracker::PinholeCamera::Load(file); });
  return 0;
}
