#pragma once
// The calibration files the robot software reads its sensors from: written
// by the bed (into the run's folder, or a temporary file removed at once)
// and read back through the tracker's own readers, as on a real robot.
// Private to trail::loop.

#include <filesystem>
#include <string>

#include "trail/specs/scenario.hpp"
#include "trail/tracker/fisheye_model.hpp"
#include "trail/tracker/pinhole_camera.hpp"

namespace trail::loop::detail {

/// A file name for a calibration nobody keeps: in the temporary folder,
/// unique to this process and call.
std::filesystem::path ScratchFile(const std::string& name);

/// Writes the fisheye pair's `left` (or right) calibration to `file`.
void WriteFisheyeCalibration(const specs::FisheyeRigSpec& rig, bool left, const std::filesystem::path& file);

/// The calibration as the robot reads it from `file` (written first when
/// `write`); `keep`: leave the file (else it is removed once read).
tracker::FisheyeModel FisheyeCalibration(const specs::FisheyeRigSpec& rig, bool left, const std::filesystem::path& file,
                                         bool write, bool keep);
tracker::PinholeCamera KinectCalibration(const specs::KinectSpec& kinect, const std::filesystem::path& file, bool keep);

}  // namespace trail::loop::detail
