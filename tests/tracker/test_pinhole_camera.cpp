#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>

#include "trail/common/validation.hpp"
#include "trail/tracker/fisheye_model.hpp"
#include "trail/tracker/pinhole_camera.hpp"

namespace trail::tracker {
namespace {

std::string TempPath(const std::string& name) {
  const auto dir = std::filesystem::path(TRAIL_BINARY_DIR) / "test_out" / "trailbed_test_pinhole";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

PinholeCamera ForwardCamera() {
  PinholeCamera cam;
  // Looking along the vehicle's x axis, 1 m above the ground, level.
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d(0, -1, 0);
  r.col(1) = Eigen::Vector3d(0, 0, -1);
  r.col(2) = Eigen::Vector3d(1, 0, 0);
  cam.X_VC.linear() = r;
  cam.X_VC.translation() = Eigen::Vector3d(0, 0, 1.0);
  return cam;
}

TEST(PinholeCamera, SaveLoadRoundTrip) {
  PinholeCamera cam = ForwardCamera();
  cam.distortion = {0.01, -0.002, 0.0005, 0.0001, 0.0};
  const std::string path = TempPath("cam.yaml");
  cam.Save(path);
  const PinholeCamera back = PinholeCamera::Load(path);
  EXPECT_EQ(back.width, cam.width);
  EXPECT_DOUBLE_EQ(back.fx, cam.fx);
  EXPECT_DOUBLE_EQ(back.distortion[2], cam.distortion[2]);
  EXPECT_TRUE(back.X_VC.isApprox(cam.X_VC));
}

// Calibrations as OpenCV's FileStorage writes them, YAML and JSON (the
// formats calibration tools produce), read back to the last bit: the reader
// is the bed's own (yaml-cpp, nlohmann), not FileStorage's parser.
TEST(PinholeCamera, ReadsWhatOpenCVWritesInBothFormats) {
  for (const char* ext : {".yaml", ".json"}) {
    const std::string path = TempPath(std::string("opencv") + ext);
    {
      cv::FileStorage fs(path, cv::FileStorage::WRITE);
      ASSERT_TRUE(fs.isOpened());
      fs << "image_width" << 752 << "image_height" << 480;
      fs << "camera_matrix" << cv::Mat(cv::Matx33d(401.25, 0, 371.125, 0, 399.5, 243.0625, 0, 0, 1));
      fs << "distortion_coefficients" << cv::Mat(cv::Matx<double, 5, 1>(-0.28, 0.071, 1.3e-4, -2.0e-5, 1.0 / 3.0));
      fs << "T_vehicle_camera" << cv::Mat(cv::Matx44d(0, 0, 1, 0.25, -1, 0, 0, 0, 0, -1, 0, 1.125, 0, 0, 0, 1));
    }
    const PinholeCamera cam = PinholeCamera::Load(path);
    EXPECT_EQ(cam.width, 752) << ext;
    EXPECT_EQ(cam.height, 480) << ext;
    EXPECT_EQ(cam.fx, 401.25) << ext;
    EXPECT_EQ(cam.cy, 243.0625) << ext;
    EXPECT_EQ(cam.distortion[4], 1.0 / 3.0) << ext;
    EXPECT_EQ(cam.distortion[2], 1.3e-4) << ext;
    EXPECT_EQ(cam.X_VC.translation(), Eigen::Vector3d(0.25, 0, 1.125)) << ext;
    EXPECT_EQ(cam.X_VC.linear().col(2), Eigen::Vector3d(1, 0, 0)) << ext;
  }
  // A matrix of the wrong shape or a key of the wrong kind names the key.
  const std::string bad = TempPath("shape.yaml");
  {
    cv::FileStorage fs(bad, cv::FileStorage::WRITE);
    fs << "image_width" << 640 << "image_height" << 480;
    fs << "camera_matrix" << cv::Mat(cv::Matx22d(1, 0, 0, 1));
  }
  try {
    PinholeCamera::Load(bad);
    FAIL() << "expected an error";
  } catch (const common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'camera_matrix' must be a 3x3 opencv-matrix"), std::string::npos) << e.what();
  }
}

TEST(PinholeCamera, GroundPointOfAProjectedPointIsThatPoint) {
  const PinholeCamera cam = ForwardCamera();
  const Eigen::Vector3d p_V(4.0, -0.7, 0.0);
  const auto uv = cam.Project(cam.X_VC.inverse() * p_V);
  ASSERT_TRUE(uv.has_value());
  const auto back = cam.GroundPoint(*uv);
  ASSERT_TRUE(back.has_value());
  EXPECT_NEAR((*back - p_V).norm(), 0.0, 1e-9);
  // The horizon row and above do not meet the ground.
  EXPECT_FALSE(cam.GroundPoint({320, cam.cy - 5}).has_value());
}

TEST(PinholeCamera, BadFilesNameTheFileAndKey) {
  EXPECT_THROW(PinholeCamera::Load(TempPath("missing.yaml")), std::runtime_error);
  const std::string path = TempPath("bad.yaml");
  std::ofstream(path) << "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n";
  try {
    PinholeCamera::Load(path);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("camera_matrix"), std::string::npos);
  }
}

// Inputs on which OpenCV's FileStorage parser never returns (found by
// fuzz_calibration; the bed reads calibrations without it now): refused,
// naming the file, or read as what they are; a calibration as OpenCV
// writes it still loads.
TEST(PinholeCamera, MalformedTextNeverReachesOpenCV) {
  const std::string good = TempPath("good.yaml");
  ForwardCamera().Save(good);
  EXPECT_NO_THROW(PinholeCamera::Load(good));
  const std::string cases[] = {
      "%YAML:1.0\n--- m: d\n1.\n-",            // a mapping begun on the --- line
      "%YAML:1.\xa4\n---mot: d\n1.;\n-- !!o,   :",  // the fuzzer's own input
      "%YAML:1.0\n---\nimage_width: 640\n\x01\n",    // a control character
      "%YAML:1.0\n---mot: d\n :]\n%\n-",           // the fuzzer's third
  };
  for (const std::string& text : cases) {
    const std::string path = TempPath("hang.yaml");
    std::ofstream(path, std::ios::binary) << text;
    for (int kind = 0; kind < 2; ++kind) {
      try {
        if (kind == 0)
          PinholeCamera::Load(path);
        else
          FisheyeModel::Load(path);
        FAIL() << "expected an error for " << text;
      } catch (const common::InputError& e) {
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      }
    }
  }
  const std::string json = TempPath("bad.json");
  std::ofstream(json) << "{\"camera_matrix\": [1, 2";
  EXPECT_THROW(PinholeCamera::Load(json), common::InputError);
}

}  // namespace
}  // namespace trail::tracker
