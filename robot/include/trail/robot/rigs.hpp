#pragma once
/// The robot software of the three papers, each wired to its sensors and
/// planner as its authors ran it:
/// - the triangle tracker (Rasmussen et al. 2009, "Appearance contrast for
///   fast, robust trail-following") on the forward camera, with its
///   pure-pursuit planner;
/// - the arc tracker (Rasmussen et al. 2011, "Integrating stereo structure
///   for omnidirectional trail following") on the left fisheye (and the
///   right, for stereo structure), with the lidars' obstacles and the arc
///   planner;
/// - the Kinect tracker (Rasmussen et al., "Kinects for low- and no-sunlight
///   outdoor trail-following") on the Kinect pair, with the same planner.
/// Each knows its sensors from their calibrations only, never the world.

#include <memory>
#include <optional>
#include <vector>

#include "trail/robot/robot_software.hpp"
#include "trail/tracker/arc_tracker.hpp"
#include "trail/tracker/fisheye_model.hpp"
#include "trail/tracker/kinect_tracker.hpp"
#include "trail/tracker/pinhole_camera.hpp"
#include "trail/tracker/triangle_planner.hpp"
#include "trail/tracker/triangle_tracker.hpp"

namespace trail::robot {

/// The lidars' obstacles as Rasmussen et al. 2009 (III) find them: the
/// sagittal scanner's ground profile (a RANSAC line) gives the distance
/// where the ground rises into the horizontal scanners' plane (the
/// groundstrike); the horizontal scanners' hits nearer than it are
/// obstacles, as points on the ground plane of the vehicle frame. `scans`
/// and `lidars` in the same order; a lidar without a scan adds nothing.
std::vector<Eigen::Vector2d> LidarObstacles(const std::vector<std::optional<tracker::PlanarScan>>& scans,
                                            const std::vector<LidarMount>& lidars);

/// The triangle tracker on the forward camera, steering by its planner.
/// Trace columns: the triangle (x_top, y_top, x_left, x_right; px of the
/// tracker's processing image).
class TriangleRig : public RobotSoftware {
 public:
  TriangleRig(const tracker::TriangleTrackerOptions& tracker, const tracker::PlannerOptions& planner,
              const tracker::PinholeCamera& camera);

  FrameSource Frames() const override { return FrameSource::kForwardCamera; }
  std::vector<std::string> TraceColumns() const override;
  SoftwareOutput Step(const Measurements& m) override;
  void Reset() override;
  double Overlap(const Truth& truth) const override;
  cv::Mat Overlay(const Measurements& m, const Truth& truth, const std::string& caption) const override;

 private:
  tracker::TriangleTracker tracker_;
  tracker::TrianglePlanner planner_;
  tracker::PinholeCamera camera_;
  tracker::TriangleEstimate last_;
};

/// The arc tracker on the left fisheye (and the right, when its structure
/// cue is weighed), the lidars' obstacles in its likelihood and planner.
/// Trace columns: its state estimate (est_w_m, est_kappa_per_m, est_dx_m,
/// est_theta_rad).
class ArcRig : public RobotSoftware {
 public:
  /// `right` is needed when options.structure_weight > 0 (the stereo pair
  /// is then built from the two calibrations).
  ArcRig(const tracker::ArcTrackerOptions& tracker, const tracker::PlannerOptions& planner,
         const tracker::FisheyeModel& left, const std::optional<tracker::FisheyeModel>& right,
         std::vector<LidarMount> lidars);

  FrameSource Frames() const override { return FrameSource::kFisheyePair; }
  std::vector<std::string> TraceColumns() const override;
  SoftwareOutput Step(const Measurements& m) override;
  void Reset() override;
  double Overlap(const Truth& truth) const override;
  cv::Mat Overlay(const Measurements& m, const Truth& truth, const std::string& caption) const override;

  const tracker::ArcTracker& tracker() const { return *tracker_; }

 private:
  tracker::ArcTrackerOptions options_;
  tracker::PlannerOptions planner_;
  tracker::FisheyeModel left_;
  std::vector<LidarMount> lidars_;
  std::unique_ptr<tracker::ArcTracker> tracker_;
  tracker::ArcEstimate last_;
};

/// The Kinect tracker on the Kinect pair, steering by the arc planner.
/// Trace columns: its state estimate and the weight its automatic weighting
/// gave structure (structure_weight: 0 colour alone, 1 structure alone).
class KinectRig : public RobotSoftware {
 public:
  KinectRig(const tracker::KinectTrackerOptions& tracker, const tracker::PlannerOptions& planner,
            const std::vector<tracker::PinholeCamera>& cameras, std::vector<LidarMount> lidars);

  FrameSource Frames() const override { return FrameSource::kKinects; }
  std::vector<std::string> TraceColumns() const override;
  SoftwareOutput Step(const Measurements& m) override;
  void Reset() override;
  double Overlap(const Truth& truth) const override;
  cv::Mat Overlay(const Measurements& m, const Truth& truth, const std::string& caption) const override;

  const tracker::KinectTracker& tracker() const { return tracker_; }

 private:
  tracker::KinectTrackerOptions options_;
  tracker::PlannerOptions planner_;
  std::vector<LidarMount> lidars_;
  tracker::KinectTracker tracker_;
  tracker::KinectEstimate last_;
};

}  // namespace trail::robot
