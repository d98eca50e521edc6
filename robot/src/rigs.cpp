#include "trail/robot/rigs.hpp"

#include <cmath>
#include <stdexcept>

#include "trail/robot/overlays.hpp"
#include "trail/tracker/lidar_obstacles.hpp"

namespace trail::robot {
namespace {

std::vector<double> StateColumns(const tracker::TrailState& x) { return {x.w, x.kappa, x.dx, x.theta}; }

}  // namespace

std::vector<Eigen::Vector2d> LidarObstacles(const std::vector<std::optional<tracker::PlanarScan>>& scans,
                                            const std::vector<LidarMount>& lidars) {
  const tracker::GroundstrikeOptions options;
  // The ground ahead from the (last) sagittal scanner's profile.
  std::optional<tracker::GroundLine> ground;
  for (size_t l = 0; l < lidars.size() && l < scans.size(); ++l)
    if (scans[l] && lidars[l].sagittal) ground = tracker::FitGroundProfile(*scans[l], lidars[l].X_VS, options);
  // The horizontal scanners' hits short of where the ground rises into
  // their plane (in the vehicle frame of their scans, at most one scan
  // period old).
  std::vector<Eigen::Vector2d> obstacles;
  for (size_t l = 0; l < lidars.size() && l < scans.size(); ++l) {
    if (!scans[l] || lidars[l].sagittal) continue;
    const Eigen::Isometry3d& X_VS = lidars[l].X_VS;
    const std::optional<double> strike =
        ground ? tracker::GroundstrikeDistance(*ground, X_VS.translation().z(), options.min_slope) : std::nullopt;
    for (const Eigen::Vector2d& o : tracker::SickObstacles(*scans[l], X_VS, strike, options.margin_m))
      obstacles.push_back(o);
  }
  return obstacles;
}

// --- the triangle tracker --------------------------------------------------

TriangleRig::TriangleRig(const tracker::TriangleTrackerOptions& tracker, const tracker::PlannerOptions& planner,
                         const tracker::PinholeCamera& camera)
    : tracker_(tracker), planner_(planner, tracker.confidence_threshold), camera_(camera) {}

std::vector<std::string> TriangleRig::TraceColumns() const { return {"x_top", "y_top", "x_left", "x_right"}; }

SoftwareOutput TriangleRig::Step(const Measurements& m) {
  last_ = tracker_.Track(m.camera);
  SoftwareOutput out;
  out.command = planner_.Plan(last_, camera_);
  out.trail = last_.trail;
  out.likelihood = last_.likelihood;
  out.cue = std::string(tracker::CueName(last_.cue));
  out.trace = {last_.triangle.x_top, last_.triangle.y_top, last_.triangle.x_left, last_.triangle.x_right};
  return out;
}

void TriangleRig::Reset() { tracker_.Reset(); }

double TriangleRig::Overlap(const Truth& truth) const {
  return truth.camera_mask.empty() ? 0.0 : tracker::TriangleOverlap(last_.triangle, truth.camera_mask);
}

cv::Mat TriangleRig::Overlay(const Measurements& m, const Truth& truth, const std::string& caption) const {
  return DrawOverlay(m.camera, truth.camera_mask, last_, caption);
}

// --- the arc tracker -------------------------------------------------------

ArcRig::ArcRig(const tracker::ArcTrackerOptions& tracker, const tracker::PlannerOptions& planner,
               const tracker::FisheyeModel& left, const std::optional<tracker::FisheyeModel>& right,
               std::vector<LidarMount> lidars)
    : options_(tracker), planner_(planner), left_(left), lidars_(std::move(lidars)) {
  if (options_.structure_weight > 0 && !right)
    throw std::invalid_argument("ArcRig: the structure cue needs the right fisheye's calibration");
  tracker_ = right ? std::make_unique<tracker::ArcTracker>(left, *right, options_)
                   : std::make_unique<tracker::ArcTracker>(left, options_);
}

std::vector<std::string> ArcRig::TraceColumns() const {
  return {"est_w_m", "est_kappa_per_m", "est_dx_m", "est_theta_rad"};
}

SoftwareOutput ArcRig::Step(const Measurements& m) {
  // The lidars' obstacles weigh on the likelihood (lidar_weight) and, when
  // the planner avoids them, on the path (Rasmussen et al. 2011 used them in
  // the planner only).
  std::vector<Eigen::Vector2d> obstacles = LidarObstacles(m.scans, lidars_);
  tracker_->SetObstacles(obstacles);
  if (!planner_.avoid_lidar_obstacles) obstacles.clear();
  last_ = tracker_->Update(m.fisheye_left, options_.structure_weight > 0 ? m.fisheye_right : cv::Mat(), m.motion);
  SoftwareOutput out;
  out.command = tracker::PlanAlongArc(last_, planner_, options_.confidence_threshold, obstacles);
  out.trail = last_.trail;
  out.likelihood = last_.likelihood;
  out.cue = std::string(tracker::CueName(last_.cue));
  out.state = last_.state;
  out.trace = StateColumns(last_.state);
  return out;
}

void ArcRig::Reset() { tracker_->Reset(); }

double ArcRig::Overlap(const Truth& truth) const {
  // The estimate's region against the true state's over the same arc range,
  // counted in the lens' ground pixels (Rasmussen et al. 2011, Table I).
  return tracker::RegionOverlap(tracker_->ground(), last_.state, truth.state, options_.d_min, options_.d_max);
}

cv::Mat ArcRig::Overlay(const Measurements& m, const Truth& truth, const std::string& caption) const {
  return DrawArcOverlay(m.fisheye_left, left_, truth.state, last_, options_.d_min, options_.d_max, caption);
}

// --- the Kinect tracker ----------------------------------------------------

KinectRig::KinectRig(const tracker::KinectTrackerOptions& tracker, const tracker::PlannerOptions& planner,
                     const std::vector<tracker::PinholeCamera>& cameras, std::vector<LidarMount> lidars)
    : options_(tracker), planner_(planner), lidars_(std::move(lidars)), tracker_(cameras, tracker) {}

std::vector<std::string> KinectRig::TraceColumns() const {
  return {"est_w_m", "est_kappa_per_m", "est_dx_m", "est_theta_rad", "structure_weight"};
}

SoftwareOutput KinectRig::Step(const Measurements& m) {
  std::vector<Eigen::Vector2d> obstacles = LidarObstacles(m.scans, lidars_);
  if (!planner_.avoid_lidar_obstacles) obstacles.clear();
  last_ = tracker_.Update(m.kinects, m.motion);
  SoftwareOutput out;
  out.command = tracker::PlanAlongArc(last_.arc, planner_, options_.confidence_threshold, obstacles);
  out.trail = last_.arc.trail;
  out.likelihood = last_.arc.likelihood;
  out.cue = std::string(tracker::CueName(last_.arc.cue));
  out.state = last_.arc.state;
  out.trace = StateColumns(last_.arc.state);
  out.trace.push_back(last_.weights.structure);
  return out;
}

void KinectRig::Reset() { tracker_.Reset(); }

double KinectRig::Overlap(const Truth& truth) const {
  // Over the map cells the Kinects see in this frame.
  return tracker::RegionOverlap(tracker_.ground_cells(), last_.arc.state, truth.state, options_.d_min, options_.d_max);
}

cv::Mat KinectRig::Overlay(const Measurements& m, const Truth& truth, const std::string& caption) const {
  std::vector<cv::Mat> pictures;
  for (const tracker::KinectImage& k : m.kinects) pictures.push_back(k.bgr);
  return DrawKinectOverlay(pictures, tracker_, tracker_.maps(), truth.state, last_, caption);
}

}  // namespace trail::robot
