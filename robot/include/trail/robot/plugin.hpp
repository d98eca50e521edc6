#pragma once
/// Your own robot software as a plugin: a shared library that the bed loads
/// where a scenario names it (`robot_software: {plugin: libmine.so, config:
/// {...}}`) and runs in place of the built-in tracker of `tracker.kind`, on
/// that tracker's sensor, with the same worlds, failure rules, metrics,
/// suites, sweeps and tuning. Write a RobotSoftware (robot_software.hpp),
/// give it a constructor taking a PluginContext, and export it:
///
///   class Mine : public trail::robot::RobotSoftware { ... };
///   TRAILBED_PLUGIN(Mine)
///
/// Build it against the installed package (`find_package(trailbed)`,
/// target trailbed::robot_software). The bed checks, before it makes one,
/// that the library was built for its interface: the version below, the
/// C++ library and ABI, OpenCV's version and the sizes of the types the two
/// share; a mismatch, a missing symbol or a constructor that throws is a
/// clear error naming the library, and nothing runs. Everything here is
/// header-only: the plugin links nothing of the bed.

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/version.hpp>

#include "trail/robot/measurements.hpp"
#include "trail/robot/robot_software.hpp"

namespace trail::robot {

/// Raised whenever RobotSoftware, Measurements, Truth, SoftwareOutput or
/// PluginContext change.
inline constexpr int kPluginInterfaceVersion = 1;

/// A pinhole camera as the robot knows it: image size, intrinsics (px), no
/// distortion (the bed's cameras have none unless a scenario sets it), and
/// its pose in the vehicle frame (x forward, y left, z up; the camera's z
/// along its optical axis, x right, y down).
struct CameraInfo {
  int width{0}, height{0};
  double fx{0}, fy{0}, cx{0}, cy{0};
  Eigen::Isometry3d X_VC{Eigen::Isometry3d::Identity()};
};

/// What the bed hands a plugin when it makes one.
struct PluginContext {
  /// The scenario's robot_software.config as JSON text ("{}" when none).
  std::string config_json{"{}"};
  /// What the scenario named besides the library: robot_software.python's
  /// "module:Class" for the Python bridge (empty for a plain plugin).
  std::string entry;
  /// The scenario's name and the folder of its file (paths in the config
  /// are best read relative to it).
  std::string scenario_name, scenario_dir;
  /// The folders of every file the scenario was read from, itself first,
  /// then what it includes (a suite's world file includes the user's).
  std::vector<std::string> scenario_dirs;
  /// The rate (Hz) its Step is called at (tracker.rate_hz).
  double rate_hz{8};
  /// A seed for its random streams (the scenario's, split for it), so that
  /// a seeded plugin's runs repeat bit for bit.
  std::uint64_t seed{1};
  /// The sensors: the forward camera (tracker.kind triangle), the Kinects
  /// (kinect), the lidars in the scenario's order.
  std::optional<CameraInfo> camera;
  std::vector<CameraInfo> kinects;
  std::vector<LidarMount> lidars;
};

/// What must agree between the bed and a plugin.
struct PluginAbi {
  int interface_version{0};
  int cxx_abi{0};
  long stdlib{0};
  int opencv_major{0}, opencv_minor{0};
  std::size_t measurements_size{0}, truth_size{0}, output_size{0}, context_size{0};
};

/// This build's PluginAbi (the bed's and, compiled into it, a plugin's).
inline PluginAbi CurrentPluginAbi() {
  PluginAbi a;
  a.interface_version = kPluginInterfaceVersion;
#ifdef __GXX_ABI_VERSION
  a.cxx_abi = __GXX_ABI_VERSION;
#endif
#if defined(__GLIBCXX__)
  a.stdlib = __GLIBCXX__;
#elif defined(_LIBCPP_VERSION)
  a.stdlib = -_LIBCPP_VERSION;
#endif
  a.opencv_major = CV_VERSION_MAJOR;
  a.opencv_minor = CV_VERSION_MINOR;
  a.measurements_size = sizeof(Measurements);
  a.truth_size = sizeof(Truth);
  a.output_size = sizeof(SoftwareOutput);
  a.context_size = sizeof(PluginContext);
  return a;
}

}  // namespace trail::robot

/// The three symbols the bed looks for: the plugin's PluginAbi, a factory
/// and its counterpart (the library deletes what it made).
#define TRAILBED_PLUGIN(Class)                                                                               \
  extern "C" __attribute__((visibility("default"))) void trailbed_plugin_abi(trail::robot::PluginAbi* out) { \
    *out = trail::robot::CurrentPluginAbi();                                                                 \
  }                                                                                                          \
  extern "C" __attribute__((visibility("default"))) trail::robot::RobotSoftware* trailbed_plugin_create(     \
      const trail::robot::PluginContext* context) {                                                          \
    return new Class(*context);                                                                              \
  }                                                                                                          \
  extern "C" __attribute__((visibility("default"))) void trailbed_plugin_destroy(                            \
      trail::robot::RobotSoftware* software) {                                                               \
    delete software;                                                                                         \
  }
