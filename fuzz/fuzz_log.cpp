// The log reader (replay's input, a real robot's log): the input is cut at
// lines "@@" into log.yaml, frames.csv, odometry.csv and truth.csv, in a
// folder that holds small images and the calibrations; every frame is then
// decoded.
#include <cstdint>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "fuzz_support.hpp"
#include "trail/loop/log.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const auto dir = trail::fuzz::Scratch() / "log";
  std::filesystem::create_directories(dir / "images");
  cv::imwrite((dir / "images" / "0.png").string(), cv::Mat(12, 16, CV_8UC3, cv::Scalar(40, 90, 120)));
  cv::imwrite((dir / "images" / "m.png").string(), cv::Mat(12, 16, CV_8UC1, cv::Scalar(255)));
  cv::imwrite((dir / "images" / "d.png").string(), cv::Mat(12, 16, CV_16UC1, cv::Scalar(1500)));
  // A pinhole calibration as `trailbed run --record` writes it (also read
  // as the Kinects' kinect_left.yaml, kinect_right.yaml).
  const std::string camera = R"(%YAML:1.0
---
image_width: 160
image_height: 120
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1.3856406460551020e+02, 0., 7.9500000000000000e+01, 0.,
       1.3856406460551020e+02, 5.9500000000000000e+01, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
T_vehicle_camera: !!opencv-matrix
   rows: 4
   cols: 4
   dt: d
   data: [ 0., -3.0901699437494740e-01, 9.5105651629515353e-01,
       4.5000000000000001e-01, -1., 0., 0., 0., 0.,
       -9.5105651629515353e-01, -3.0901699437494740e-01, 1., 0., 0., 0.,
       1. ]
)";
  for (const char* name : {"camera.yaml", "kinect_left.yaml", "kinect_right.yaml"})
    trail::fuzz::Write(std::string("log/") + name, camera);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string text = trail::fuzz::Text(data, size);
  std::vector<std::string> parts;
  size_t start = 0;
  for (size_t at; (at = text.find("\n@@\n", start)) != std::string::npos && parts.size() < 3; start = at + 4)
    parts.push_back(text.substr(start, at - start));
  parts.push_back(text.substr(start));
  const char* names[] = {"log.yaml", "frames.csv", "odometry.csv", "truth.csv"};
  for (size_t i = 0; i < 4; ++i) {
    const auto p = trail::fuzz::Scratch() / "log" / names[i];
    if (i < parts.size()) trail::fuzz::Write(std::string("log/") + names[i], parts[i]);
    else std::filesystem::remove(p);
  }
  trail::fuzz::Rejected([&] {
    const trail::loop::LogReader log((trail::fuzz::Scratch() / "log").string());
    for (size_t i = 0; i < log.size() && i < 8; ++i) log.Frame(i);
  });
  return 0;
}
