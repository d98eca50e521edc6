#include "trail/sensors/snapshot.hpp"

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "trail/common/files.hpp"
#include "trail/common/json_text.hpp"
#include "trail/common/random.hpp"
#include "trail/common/validation.hpp"
#include "trail/sensors/camera.hpp"
#include "trail/sensors/camera_effects.hpp"
#include "trail/sensors/fisheye.hpp"
#include "trail/sensors/kinect.hpp"
#include "trail/sensors/lidar.hpp"

namespace trail::sensors {
namespace fs = std::filesystem;

namespace {

// Depth or range (m) in false colour (near red, far blue, nothing black).
cv::Mat FalseColour(const cv::Mat& depth, double max_m) {
  cv::Mat scaled;
  depth.convertTo(scaled, CV_8U, -255.0 / max_m, 255.0);
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_JET);
  colour.setTo(cv::Scalar::all(0), depth <= 0);
  return colour;
}

}  // namespace

Eigen::Isometry3d StandingPose(const worlds::World& world, double s_m, double lateral_m, const std::string& option) {
  const worlds::Trail& trail = world.trail();
  common::Require(s_m >= 0 && s_m <= trail.length(), option, s_m,
                  "must be in [0, " + common::ValueText(trail.length()) + "] (the trail's length)");
  const double heading = trail.HeadingAt(s_m);
  const Eigen::Vector2d p = trail.PointAt(s_m) + lateral_m * Eigen::Vector2d(-std::sin(heading), std::cos(heading));
  Eigen::Isometry3d X_WV = Eigen::Isometry3d::Identity();
  X_WV.translation() = Eigen::Vector3d(p.x(), p.y(), world.SurfaceHeightAt(p.x(), p.y()));
  X_WV.linear() = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X_WV;
}

render::RenderedView ForwardView(const worlds::World& world, const specs::Scenario& scenario,
                                 const Eigen::Isometry3d& X_WV, render::RenderStats* stats) {
  Renderer renderer(world, scenario.light);
  PerspectiveCamera perspective(scenario.camera);
  renderer.SetHeadlightPose(X_WV);
  render::RenderedView view = perspective.Render(renderer, X_WV * CameraMount(scenario.camera), scenario.light.exposure);
  if (stats) *stats = renderer.stats();
  return view;
}

SettledView SettledForwardView(Renderer& renderer, const specs::Scenario& scenario, const Eigen::Isometry3d& X_WV,
                               int settle_frames) {
  const CameraSpec& cam = scenario.camera;
  CameraEffects fx(cam.effects, common::StreamSeed(scenario.seed, "camera"));
  PerspectiveCamera perspective(cam);
  SettledView out;
  for (int n = 0; n < std::max(1, settle_frames); ++n) {
    out.view = perspective.Render(renderer, X_WV * CameraMount(cam), fx.exposure(), true);
    out.picture = fx.Apply(out.view.bgr);
  }
  out.exposure = fx.exposure();
  out.level = fx.last_level();
  return out;
}

void WriteSensorSnapshot(const worlds::World& world, const specs::Scenario& scenario, double s_m, double lateral_m,
                         const std::string& dir) {
  const Eigen::Isometry3d X_WV = StandingPose(world, s_m, lateral_m);
  const fs::path out(dir);
  fs::create_directories(out);
  auto write_png = [&out](const std::string& name, const cv::Mat& img) {
    if (!cv::imwrite((out / name).string(), img)) throw std::runtime_error((out / name).string() + ": cannot write");
  };
  Renderer renderer(world, scenario.light);
  renderer.SetRobotPose(X_WV);
  renderer.SetHeadlightPose(X_WV);
  nlohmann::json truth;
  // The camera's exposure and white balance settle over the frames before.
  constexpr int kSettleFrames = 30;
  {
    const SettledView v = SettledForwardView(renderer, scenario, X_WV, kSettleFrames);
    write_png("camera.png", v.picture);
    write_png("camera_raw.png", v.view.bgr);
    write_png("camera_mask.png", v.view.trail_mask);
    write_png("camera_depth.png", FalseColour(v.view.depth, 30.0));
    CalibrationOf(scenario.camera).Save((out / "camera.yaml").string());
    truth["camera"] = {{"exposure", v.exposure}, {"level", v.level}};
  }
  {
    const FisheyeRigSpec& rig = scenario.fisheye;
    FisheyeCamera lens(rig.lens, rig.cube_face_px);
    for (const bool left : {true, false}) {
      const std::string name = left ? "fisheye_left" : "fisheye_right";
      CameraEffects fx(rig.effects, common::StreamSeed(scenario.seed, "camera/" + name));
      RenderedView v;
      cv::Mat picture;
      for (int n = 0; n < kSettleFrames; ++n) {
        v = lens.Render(renderer, X_WV * rig.Mount(left), rig.near_m, rig.far_m, fx.exposure(), n + 1 == kSettleFrames);
        picture = fx.Apply(v.bgr);
      }
      write_png(name + ".png", picture);
      write_png(name + "_mask.png", v.trail_mask);
      write_png(name + "_range.png", FalseColour(v.depth, 10.0));
      SaveFisheyeCalibration(CalibratedLens(rig.lens), rig.Mount(left), (out / (name + ".yaml")).string());
    }
  }
  {
    // The Kinect pair: colour, measured depth (16-bit mm PNG and false
    // colour), exact depth.
    std::vector<KinectSpec> specs = scenario.kinects;
    if (specs.empty()) specs = {KinectLeft(), KinectRight()};
    std::vector<Kinect> kinects;
    for (const KinectSpec& spec : specs) kinects.emplace_back(spec, common::StreamSeed(scenario.seed, "kinect/" + spec.name));
    KinectFrame frame;
    for (size_t i = 0; i < kinects.size(); ++i) {
      const Kinect* other = kinects.size() == 2 ? &kinects[1 - i] : nullptr;
      for (int n = 0; n < kSettleFrames; ++n) frame = kinects[i].Capture(renderer, X_WV, other);
      const std::string& name = specs[i].name;
      write_png(name + "_rgb.png", frame.bgr);
      write_png(name + "_depth.png", FalseColour(frame.depth, specs[i].max_range_m));
      write_png(name + "_truth_depth.png", FalseColour(frame.truth_depth, specs[i].max_range_m));
      cv::Mat mm;
      frame.depth.convertTo(mm, CV_16U, 1000.0);
      write_png(name + "_depth_mm.png", mm);
      truth[name] = {{"valid_fraction", frame.valid_fraction}};
    }
  }
  {
    std::vector<LidarSpec> lidars = scenario.lidars;
    if (lidars.empty()) lidars = {SickLms291(), HokuyoUrg04lx()};
    RayScene scene(world);
    for (const LidarSpec& spec : lidars) {
      Lidar lidar(spec, common::StreamSeed(scenario.seed, "lidar/" + spec.name));
      const LaserScan scan = lidar.Scan(scene, X_WV, 0.0);
      write_png("lidar_" + spec.name + ".png", PlotScan(scan));
      std::ostringstream csv;
      csv << "angle_rad,range_m,truth_range_m,truth_kind\n";
      for (size_t i = 0; i < scan.ranges.size(); ++i)
        csv << scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad << "," << scan.ranges[i] << ","
            << scan.truth_range[i] << "," << static_cast<int>(scan.truth_kind[i]) << "\n";
      common::WriteFileAtomically(out / ("lidar_" + spec.name + ".csv"), csv.str());
    }
  }
  // The trail's true state in the robot frame (Rasmussen et al. 2011).
  const worlds::Trail& trail = world.trail();
  const Eigen::Vector2d p = X_WV.translation().head<2>();
  const double yaw = trail.HeadingAt(s_m);
  const worlds::TrailPoint here = trail.Nearest(p, s_m - 5, s_m + 5);
  const worlds::Trail::LocalState state = trail.StateSeenFrom(here, yaw);
  truth["s_m"] = here.s;
  truth["pose"] = {{"x_m", X_WV.translation().x()}, {"y_m", X_WV.translation().y()}, {"z_m", X_WV.translation().z()},
                   {"yaw_rad", yaw}};
  truth["trail"] = {{"w_m", state.w_m},
                    {"kappa_per_m", state.kappa_per_m},
                    {"dx_m", state.dx_m},
                    {"theta_rad", state.theta_rad},
                    {"note", "dx: trail centreline left of the robot (m); theta: trail direction relative to the "
                             "robot's heading, counter-clockwise (rad); kappa: curvature, + turning left"}};
  common::WriteFileAtomically(out / "truth.json", common::JsonText(truth));
}

}  // namespace trail::sensors
