#pragma once
/// Every sensor of a rig at one place on the trail: what a person looks at
/// to judge the sensors, with their calibration files and the truth there
/// (`trailbed render`, `trailbed view`).

#include <Eigen/Geometry>
#include <string>

#include "trail/render/renderer.hpp"
#include "trail/specs/scenario.hpp"
#include "trail/worlds/world.hpp"

namespace trail::sensors {

/// The robot standing on the trail at arc length `s_m`, `lateral_m` left of
/// the centreline, facing along it, on the ground. Throws
/// common::ValidationError (key `option`) when s_m is off the trail.
Eigen::Isometry3d StandingPose(const worlds::World& world, double s_m, double lateral_m,
                               const std::string& option = "--at");

/// The forward camera's view from `X_WV` at the scenario's light exposure
/// (no camera effects), with its trail mask; `stats`, when given, what was
/// drawn.
render::RenderedView ForwardView(const worlds::World& world, const specs::Scenario& scenario,
                                 const Eigen::Isometry3d& X_WV, render::RenderStats* stats = nullptr);

/// The forward camera as the robot sees it standing at `X_WV` (the
/// renderer's robot and headlight poses already there): its exposure and
/// white balance settled over `settle_frames` frames at that pose, the
/// picture after the camera effects (seeded from the scenario's seed, as
/// the loop's), and the last raw render with its trail mask and depth
/// (0 for the sky); the controller's exposure for the next frame and the
/// level it last measured.
struct SettledView {
  cv::Mat picture;
  render::RenderedView view;
  double exposure{1}, level{0};
};
SettledView SettledForwardView(render::Renderer& renderer, const specs::Scenario& scenario,
                               const Eigen::Isometry3d& X_WV, int settle_frames = 30);

/// Writes into `dir` (a folder made for it) every sensor of the scenario's
/// rig (the papers' rig where it lists none) standing at arc length `s_m`,
/// `lateral_m` left of the centreline (StandingPose), each camera's
/// exposure and white balance settled over the frames before:
/// camera.png (after the camera effects), camera_raw.png, camera_mask.png,
/// camera_depth.png (false colour), camera.yaml; fisheye_{left,right}.png,
/// _mask.png, _range.png, .yaml; <kinect>_rgb.png, _depth.png (false
/// colour), _depth_mm.png (16-bit millimetres), _truth_depth.png;
/// lidar_<name>.png and .csv; truth.json (pose, arc length, the trail's
/// state, each camera's exposure, each Kinect's valid fraction). Throws
/// std::runtime_error naming a file that cannot be written.
void WriteSensorSnapshot(const worlds::World& world, const specs::Scenario& scenario, double s_m, double lateral_m,
                         const std::string& dir);

}  // namespace trail::sensors
