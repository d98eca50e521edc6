// A small robot software of your own: it follows the trail by colour. Each
// frame it takes the colour of the ground just ahead of the robot (the
// bottom middle of the picture, where the robot stands on the trail) as the
// tread's, marks every pixel of the lower picture near that colour, finds
// the middle of the marked run in each row, fits a line through those
// middles, and steers to the point of that line a few metres ahead on the
// ground (pure pursuit). It is deliberately simple: a baseline for your
// own, built against the installed trailbed package (CMakeLists.txt).

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "trail/robot/plugin.hpp"

namespace {

using trail::robot::CameraInfo;
using trail::robot::Measurements;
using trail::robot::SoftwareOutput;
using trail::robot::Truth;

class ColourFollower final : public trail::robot::RobotSoftware {
 public:
  explicit ColourFollower(const trail::robot::PluginContext& context) {
    if (!context.camera) throw std::invalid_argument("needs the forward camera (tracker.kind: triangle)");
    camera_ = *context.camera;
    const nlohmann::json config = nlohmann::json::parse(context.config_json);
    speed_mps_ = config.value("speed_mps", 0.75);
    lookahead_m_ = config.value("lookahead_m", 3.0);
    colour_tolerance_ = config.value("colour_tolerance", 2.5);
    if (!(speed_mps_ > 0 && speed_mps_ <= 3)) throw std::invalid_argument("speed_mps must be in (0, 3]");
    if (!(lookahead_m_ >= 0.5 && lookahead_m_ <= 20)) throw std::invalid_argument("lookahead_m must be in [0.5, 20]");
    if (!(colour_tolerance_ > 0)) throw std::invalid_argument("colour_tolerance must be positive");
  }

  trail::robot::FrameSource Frames() const override { return trail::robot::FrameSource::kForwardCamera; }
  std::vector<std::string> TraceColumns() const override { return {"tread_rows", "aim_lateral_m"}; }

  SoftwareOutput Step(const Measurements& m) override {
    SoftwareOutput out;
    out.cue = "colour";
    cv::Mat small;
    cv::resize(m.camera, small, cv::Size(kWidth, kWidth * m.camera.rows / m.camera.cols), 0, 0, cv::INTER_AREA);
    cv::Mat lab;
    small.convertTo(lab, CV_32F, 1.0 / 255.0);
    cv::cvtColor(lab, lab, cv::COLOR_BGR2Lab);
    // The tread's colour: the bottom middle, mean and spread per channel.
    const cv::Rect seed(small.cols * 2 / 5, small.rows * 9 / 10, small.cols / 5, small.rows / 10);
    cv::Scalar mean, sd;
    cv::meanStdDev(lab(seed), mean, sd);
    mask_ = cv::Mat::zeros(small.size(), CV_8U);
    for (int y = small.rows / 2; y < small.rows; ++y)
      for (int x = 0; x < small.cols; ++x) {
        const cv::Vec3f p = lab.at<cv::Vec3f>(y, x);
        double d = 0;
        for (int k = 0; k < 3; ++k) {
          const double z = (p[k] - mean[k]) / std::max(sd[k], k == 0 ? 3.0 : 2.0);
          d += z * z;
        }
        if (d < colour_tolerance_ * colour_tolerance_ * 3) mask_.at<std::uint8_t>(y, x) = 255;
      }
    // Row by row from the bottom, the marked run through the last middle.
    std::vector<cv::Point2d> middles;
    double centre = 0.5 * small.cols;
    for (int y = small.rows - 1; y >= small.rows / 2; --y) {
      const auto* row = mask_.ptr<std::uint8_t>(y);
      int c = static_cast<int>(std::lround(centre));
      if (!row[c]) continue;
      int left = c, right = c;
      while (left > 0 && row[left - 1]) --left;
      while (right + 1 < small.cols && row[right + 1]) ++right;
      centre = 0.5 * (left + right);
      middles.emplace_back(centre, y);
    }
    out.trace = {static_cast<double>(middles.size()), 0.0};
    out.likelihood = static_cast<double>(middles.size()) / (small.rows - small.rows / 2);
    out.trail = middles.size() >= 8;
    if (!out.trail) {
      out.command = {0.0, 0.0};
      return out;
    }
    // The aim: the ground point under the line's middle a look-ahead away.
    cv::Vec4d line;
    cv::fitLine(middles, line, cv::DIST_HUBER, 0, 0.01, 0.01);
    const double scale = static_cast<double>(camera_.width) / small.cols;
    const std::optional<Eigen::Vector2d> aim = AimOnGround(line, scale);
    if (!aim) {
      out.command = {0.5 * speed_mps_, 0.0};
      return out;
    }
    // Pure pursuit: the arc through the aim point.
    const double d2 = aim->squaredNorm();
    const double curvature = 2 * aim->y() / std::max(d2, 1e-6);
    out.command = {speed_mps_, std::clamp(speed_mps_ * curvature, -1.0, 1.0)};
    out.trace[1] = aim->y();
    return out;
  }

  void Reset() override { mask_.release(); }

  double Overlap(const Truth& truth) const override {
    if (mask_.empty() || truth.camera_mask.empty()) return 0;
    cv::Mat mine;
    cv::resize(mask_, mine, truth.camera_mask.size(), 0, 0, cv::INTER_NEAREST);
    const double both = cv::countNonZero(mine & truth.camera_mask);
    const double a = cv::countNonZero(mine), b = cv::countNonZero(truth.camera_mask);
    return a > 0 && b > 0 ? both * both / (a * b) : 0;
  }

  cv::Mat Overlay(const Measurements& m, const Truth&, const std::string& caption) const override {
    cv::Mat picture = m.camera.clone();
    if (!mask_.empty()) {
      cv::Mat big;
      cv::resize(mask_, big, picture.size(), 0, 0, cv::INTER_NEAREST);
      std::vector<std::vector<cv::Point>> contours;
      cv::findContours(big, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
      cv::drawContours(picture, contours, -1, cv::Scalar(0, 255, 255), 1);
    }
    cv::putText(picture, caption, cv::Point(4, 14), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 255, 255), 1);
    return picture;
  }

 private:
  static constexpr int kWidth = 80;

  // Where the image line (vx, vy, x0, y0 at `scale` px of the camera's per
  // px) meets the ground lookahead_m ahead, in the vehicle frame.
  std::optional<Eigen::Vector2d> AimOnGround(const cv::Vec4d& line, double scale) const {
    std::optional<Eigen::Vector2d> best;
    double best_gap = 1e9;
    for (double t = -200; t <= 200; t += 1) {
      const double u = (line[2] + t * line[0]) * scale, v = (line[3] + t * line[1]) * scale;
      if (v < 0 || v >= camera_.height) continue;
      const Eigen::Vector3d ray_c((u - camera_.cx) / camera_.fx, (v - camera_.cy) / camera_.fy, 1.0);
      const Eigen::Vector3d ray_v = camera_.X_VC.linear() * ray_c, origin = camera_.X_VC.translation();
      if (ray_v.z() >= -1e-6) continue;
      const double k = -origin.z() / ray_v.z();
      const Eigen::Vector2d ground(origin.x() + k * ray_v.x(), origin.y() + k * ray_v.y());
      const double gap = std::abs(ground.norm() - lookahead_m_);
      if (gap < best_gap) best_gap = gap, best = ground;
    }
    return best;
  }

  CameraInfo camera_;
  double speed_mps_{0.75}, lookahead_m_{3}, colour_tolerance_{2.5};
  cv::Mat mask_;
};

}  // namespace

TRAILBED_PLUGIN(ColourFollower)
