#pragma once
// A tick's measurements as the Python side sees them (the client's
// observations and a Python robot software's): a dict of numpy arrays over
// the bed's own buffers. Shared by the module and the bridge.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <stdexcept>
#include <vector>

#include <opencv2/core.hpp>

#include "trail/robot/measurements.hpp"

namespace trail::python {
namespace py = pybind11;

// A numpy view of a cv::Mat: the array keeps a reference to the Mat's
// buffer (no pixel is copied); 8-bit pictures as H x W x C uint8, depth as
// H x W float32.
inline py::array ArrayOf(const cv::Mat& image) {
  if (image.empty()) return py::array_t<std::uint8_t>(std::vector<py::ssize_t>{0, 0});
  auto* owner = new cv::Mat(image);
  py::capsule keep(owner, [](void* p) { delete static_cast<cv::Mat*>(p); });
  const py::ssize_t rows = image.rows, cols = image.cols, channels = image.channels();
  const py::ssize_t elem = static_cast<py::ssize_t>(image.elemSize1());
  std::vector<py::ssize_t> shape{rows, cols}, strides{static_cast<py::ssize_t>(image.step[0]), elem * channels};
  if (channels > 1) {
    shape.push_back(channels);
    strides.push_back(elem);
  }
  switch (image.depth()) {
    case CV_8U: return py::array(py::dtype::of<std::uint8_t>(), shape, strides, owner->data, keep);
    case CV_16U: return py::array(py::dtype::of<std::uint16_t>(), shape, strides, owner->data, keep);
    case CV_32F: return py::array(py::dtype::of<float>(), shape, strides, owner->data, keep);
    default: throw std::runtime_error("trailbed: a picture of an unexpected pixel type");
  }
}

inline py::dict Observation(const trail::robot::Measurements& m) {
  py::dict obs;
  obs["t_s"] = m.t_s;
  obs["odometry"] = py::make_tuple(m.odometry.x_m, m.odometry.y_m, m.odometry.yaw_rad);
  obs["motion"] = py::make_tuple(m.motion.x, m.motion.y, m.motion.yaw);
  if (!m.camera.empty()) obs["camera"] = ArrayOf(m.camera);
  if (!m.fisheye_left.empty()) obs["fisheye_left"] = ArrayOf(m.fisheye_left);
  if (!m.fisheye_right.empty()) obs["fisheye_right"] = ArrayOf(m.fisheye_right);
  if (!m.kinects.empty()) {
    py::list colour, depth;
    for (const trail::tracker::KinectImage& k : m.kinects) {
      colour.append(ArrayOf(k.bgr));
      depth.append(ArrayOf(k.depth));
    }
    obs["kinect_colour"] = colour;
    obs["kinect_depth"] = depth;
  }
  py::list scans;
  for (const auto& scan : m.scans) {
    if (!scan) {
      scans.append(py::none());
      continue;
    }
    py::dict s;
    s["angle_min_rad"] = scan->angle_min_rad;
    s["angle_increment_rad"] = scan->angle_increment_rad;
    s["range_max_m"] = scan->range_max_m;
    s["ranges"] = py::array_t<float>(static_cast<py::ssize_t>(scan->ranges.size()), scan->ranges.data());
    scans.append(s);
  }
  obs["lidar"] = scans;
  return obs;
}

}  // namespace trail::python
