#include "calibration.hpp"

#include <unistd.h>

#include <atomic>

#include "trail/sensors/fisheye.hpp"
#include "trail/sensors/kinect.hpp"

namespace trail::loop::detail {
namespace fs = std::filesystem;

fs::path ScratchFile(const std::string& name) {
  static std::atomic<long> counter{0};
  return fs::temp_directory_path() /
         ("trailbed_" + name + "_" + std::to_string(getpid()) + "_" + std::to_string(counter++) + ".yaml");
}

void WriteFisheyeCalibration(const specs::FisheyeRigSpec& rig, bool left, const fs::path& file) {
  sensors::SaveFisheyeCalibration(sensors::CalibratedLens(rig.lens), rig.Mount(left), file.string());
}

tracker::FisheyeModel FisheyeCalibration(const specs::FisheyeRigSpec& rig, bool left, const fs::path& file, bool write,
                                         bool keep) {
  if (write) WriteFisheyeCalibration(rig, left, file);
  tracker::FisheyeModel model = tracker::FisheyeModel::Load(file.string());
  if (!keep) fs::remove(file);
  return model;
}

tracker::PinholeCamera KinectCalibration(const specs::KinectSpec& kinect, const fs::path& file, bool keep) {
  sensors::CalibrationOf(kinect).Save(file.string());
  tracker::PinholeCamera camera = tracker::PinholeCamera::Load(file.string());
  if (!keep) fs::remove(file);
  return camera;
}

}  // namespace trail::loop::detail
