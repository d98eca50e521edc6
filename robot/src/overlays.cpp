#include "trail/robot/overlays.hpp"

#include <algorithm>
#include <cstdio>
#include <tuple>
#include <opencv2/imgproc.hpp>

namespace trail::robot {

cv::Mat DrawOverlay(const cv::Mat& bgr, const cv::Mat& trail_mask,
                    const tracker::TriangleEstimate& estimate, const std::string& caption) {
  cv::Mat out = bgr.clone();
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(trail_mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::drawContours(out, contours, -1, cv::Scalar(0, 255, 255), 1, cv::LINE_AA);
  static const cv::Scalar kCueColour[] = {cv::Scalar(0, 0, 255), cv::Scalar(0, 200, 0),
                                          cv::Scalar(255, 0, 0)};
  const auto v = estimate.triangle.Vertices(estimate.image_size.height);
  std::vector<cv::Point> poly;
  for (const auto& p : v) poly.emplace_back(cvRound(p.x), cvRound(p.y));
  const cv::Scalar colour = kCueColour[static_cast<int>(estimate.cue)];
  cv::polylines(out, poly, true, colour, estimate.trail ? 2 : 1, cv::LINE_AA);
  cv::putText(out, caption, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(out, caption, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return out;
}

cv::Mat DrawArcOverlay(const cv::Mat& bgr, const tracker::FisheyeModel& camera, const tracker::TrailState& truth,
                       const tracker::ArcEstimate& estimate, double d_min, double d_max, const std::string& caption) {
  cv::Mat out = bgr.clone();
  // A region's outline on the ground, through the lens.
  auto outline = [&camera, d_min, d_max](const tracker::TrailState& x) {
    std::vector<cv::Point> poly;
    for (const Eigen::Vector2d& g : tracker::Outlines(x, d_min, d_max, x.w, 24).trail) {
      const auto uv = camera.Project(camera.X_VC.inverse() * Eigen::Vector3d(g.x(), g.y(), 0.0));
      if (uv) poly.emplace_back(cvRound(uv->x()), cvRound(uv->y()));
    }
    return poly;
  };
  static const cv::Scalar kCueColour[] = {cv::Scalar(0, 0, 255), cv::Scalar(0, 200, 0), cv::Scalar(255, 0, 0)};
  cv::polylines(out, outline(truth), true, cv::Scalar(0, 255, 255), 1, cv::LINE_AA);
  cv::polylines(out, outline(estimate.state), true, kCueColour[static_cast<int>(estimate.cue)], estimate.trail ? 2 : 1,
                cv::LINE_AA);
  cv::putText(out, caption, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(out, caption, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return out;
}

cv::Mat DrawKinectOverlay(const std::vector<cv::Mat>& pictures, const tracker::KinectTracker& tracker,
                          const tracker::KinectMaps& m, const tracker::TrailState& truth,
                          const tracker::KinectEstimate& estimate, const std::string& caption) {
  const tracker::KinectTrackerOptions& o = tracker.options();
  const cv::Scalar kTruth(0, 255, 255), kEstimate(0, 0, 255);
  const int thick = estimate.arc.trail ? 2 : 1;
  // The pictures, each with both regions through its calibration (the
  // outline's points behind a camera left out).
  std::vector<cv::Mat> row;
  for (size_t c = 0; c < pictures.size() && c < tracker.cameras().size(); ++c) {
    const tracker::PinholeCamera& cam = tracker.cameras()[c];
    cv::Mat picture = pictures[c].clone();
    auto outline = [&](const tracker::TrailState& x) {
      std::vector<cv::Point> poly;
      for (const Eigen::Vector2d& g : tracker::Outlines(x, o.d_min, o.d_max, x.w, 24).trail)
        if (const auto uv = cam.Project(cam.X_VC.inverse() * Eigen::Vector3d(g.x(), g.y(), 0.0)))
          poly.emplace_back(cvRound(uv->x() * picture.cols / cam.width), cvRound(uv->y() * picture.rows / cam.height));
      return poly;
    };
    cv::polylines(picture, outline(truth), true, kTruth, 1, cv::LINE_AA);
    cv::polylines(picture, outline(estimate.arc.state), true, kEstimate, thick, cv::LINE_AA);
    row.push_back(picture);
  }
  cv::Mat top;
  cv::hconcat(row, top);
  // The maps, 4 px a cell, x forward up the page and y to the left.
  constexpr int kPx = 4;
  const cv::Size map_size(m.cols * kPx, m.rows * kPx);
  auto to_px = [&](double x, double y) {
    return cv::Point(cvRound((m.cols - (y - m.y_min_m) / m.cell_m) * kPx), cvRound((m.rows - (x - m.x_min_m) / m.cell_m) * kPx));
  };
  auto cell_rect = [&](int cell) {
    const int r = cell / m.cols, c = cell % m.cols;
    return cv::Rect((m.cols - 1 - c) * kPx, (m.rows - 1 - r) * kPx, kPx, kPx);
  };
  auto draw_regions = [&](cv::Mat& map) {
    for (const auto& [x, colour, width] :
         {std::tuple{truth, kTruth, 1}, std::tuple{estimate.arc.state, kEstimate, thick}}) {
      std::vector<cv::Point> poly;
      for (const Eigen::Vector2d& g : tracker::Outlines(x, o.d_min, o.d_max, x.w, 24).trail) poly.push_back(to_px(g.x(), g.y()));
      cv::polylines(map, poly, true, colour, width, cv::LINE_AA);
    }
    // The robot's origin.
    cv::circle(map, to_px(0, 0), 3, cv::Scalar(255, 255, 255), -1);
  };
  std::vector<cv::Mat> maps;
  {
    // Mode labels in a fixed palette (the Kinect paper, Fig. 4b).
    cv::Mat map(map_size, CV_8UC3, cv::Scalar(40, 40, 40));
    for (size_t i = 0; i < m.colour_cells.size(); ++i) {
      const int label = m.labels[i];
      cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar((label * 180 / std::max(1, m.label_count)) % 180, 200, 230)), bgr;
      cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
      map(cell_rect(m.colour_cells[i].pixel)).setTo(bgr.at<cv::Vec3b>(0, 0));
    }
    draw_regions(map);
    maps.push_back(map);
  }
  for (int which = 0; which < 2; ++which) {
    // Badness in false colour, 0 to twice the likelihood's scale.
    cv::Mat grey(map_size, CV_8UC1, cv::Scalar(0)), mask(map_size, CV_8UC1, cv::Scalar(0));
    const std::vector<float>& v = which == 0 ? m.height_mad : m.normal_mad;
    const double full = 2 * (which == 0 ? o.height_scale_m : o.normal_scale);
    for (size_t i = 0; i < m.structure_cells.size(); ++i) {
      const cv::Rect r = cell_rect(m.structure_cells[i].pixel);
      grey(r).setTo(cv::saturate_cast<uchar>(255.0 * v[i] / full));
      mask(r).setTo(255);
    }
    cv::Mat map;
    cv::applyColorMap(grey, map, cv::COLORMAP_INFERNO);
    map.setTo(cv::Scalar(40, 40, 40), mask == 0);
    draw_regions(map);
    maps.push_back(map);
  }
  cv::Mat bottom;
  cv::hconcat(maps, bottom);
  const int width = std::max(top.cols, bottom.cols);
  cv::Mat out(top.rows + bottom.rows + 24, width, CV_8UC3, cv::Scalar(0, 0, 0));
  top.copyTo(out(cv::Rect(0, 0, top.cols, top.rows)));
  bottom.copyTo(out(cv::Rect(0, top.rows + 24, bottom.cols, bottom.rows)));
  char legend[160];
  std::snprintf(legend, sizeof legend, "labels | height MAD | normal MAD   weights: colour %.2f structure %.2f",
                estimate.weights.appearance, estimate.weights.structure);
  cv::putText(out, legend, {8, top.rows + 17}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  cv::putText(out, caption, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(out, caption, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return out;
}

}  // namespace trail::robot
