#pragma once
// The other layers' names the loop's sources use unqualified. Private to
// trail::loop.

#include "trail/physics/proprioception.hpp"
#include "trail/physics/robot.hpp"
#include "trail/render/renderer.hpp"
#include "trail/report/run_result.hpp"
#include "trail/sensors/camera.hpp"
#include "trail/sensors/camera_effects.hpp"
#include "trail/sensors/fisheye.hpp"
#include "trail/sensors/kinect.hpp"
#include "trail/sensors/lidar.hpp"
#include "trail/sensors/ray_scene.hpp"
#include "trail/specs/scenario.hpp"

namespace trail::loop {

using physics::Gyro;
using physics::Odometry;
using physics::Physics;
using physics::Pose2;
using render::RenderedView;
using render::Renderer;
using report::FrameRecord;
using report::Segment;
using sensors::CalibrationOf;
using sensors::CameraEffects;
using sensors::FisheyeCamera;
using sensors::FitScaramuzza;
using sensors::Kinect;
using sensors::KinectFrame;
using sensors::LaserScan;
using sensors::Lidar;
using sensors::PerspectiveCamera;
using sensors::RayScene;
using sensors::SaveFisheyeCalibration;
using specs::FailureReason;
using specs::FisheyeLensSpec;
using specs::FisheyeRigSpec;
using specs::KinectLeft;
using specs::KinectRight;
using specs::KinectSpec;
using specs::LensModel;
using specs::LidarSpec;
using specs::RunSpec;
using specs::Scenario;
using specs::TrackerKind;

}  // namespace trail::loop
