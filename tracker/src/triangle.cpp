#include "trail/tracker/triangle.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

namespace trail::tracker {

Triangle Triangle::Scaled(double sx, double sy) const {
  // Pixel centres map as x' = (x + 0.5) * s - 0.5.
  auto mx = [sx](double x) { return (x + 0.5) * sx - 0.5; };
  auto my = [sy](double y) { return (y + 0.5) * sy - 0.5; };
  return {mx(x_top), my(y_top), mx(x_left), mx(x_right)};
}

std::array<cv::Point2d, 3> Triangle::Vertices(int height) const {
  const double yb = height - 1;
  return {cv::Point2d(x_top, y_top), cv::Point2d(x_left, yb), cv::Point2d(x_right, yb)};
}

namespace {

// Calls visit(y, a, b) for each row y of `t` in an image of `size`, with the
// triangle's pixels of that row in columns [a, b).
template <class Visit>
void ForEachRow(const Triangle& t, cv::Size size, Visit&& visit) {
  const double yb = size.height - 1;
  const int y0 = std::max(0, static_cast<int>(std::ceil(t.y_top)));
  for (int y = y0; y < size.height; ++y) {
    const double f = yb > t.y_top ? (y - t.y_top) / (yb - t.y_top) : 1.0;
    const double xl = t.x_top + (t.x_left - t.x_top) * f;
    const double xr = t.x_top + (t.x_right - t.x_top) * f;
    const int a = std::clamp(static_cast<int>(std::ceil(xl)), 0, size.width);
    const int b = std::clamp(static_cast<int>(std::ceil(xr)), 0, size.width);
    if (b > a) visit(y, a, b);
  }
}

}  // namespace

cv::Mat TriangleMask(const Triangle& t, cv::Size size) {
  cv::Mat mask(size, CV_8UC1, cv::Scalar(0));
  ForEachRow(t, size, [&mask](int y, int a, int b) { mask.row(y).colRange(a, b).setTo(255); });
  return mask;
}

double TriangleOverlap(const Triangle& t, const cv::Mat& mask) {
  CV_Assert(mask.type() == CV_8UC1);
  double area_t = 0, inter = 0;
  ForEachRow(t, mask.size(), [&](int y, int a, int b) {
    area_t += b - a;
    const uchar* row = mask.ptr<uchar>(y);
    int n = 0;
    for (int x = a; x < b; ++x) n += row[x] != 0;
    inter += n;
  });
  const double area_m = cv::countNonZero(mask);
  if (area_t == 0 || area_m == 0) return 0.0;
  return inter * inter / (area_t * area_m);
}

double Overlap(const cv::Mat& mask_a, const cv::Mat& mask_b) {
  CV_Assert(mask_a.size() == mask_b.size() && mask_a.type() == CV_8UC1 &&
            mask_b.type() == CV_8UC1);
  const double area_a = cv::countNonZero(mask_a);
  const double area_b = cv::countNonZero(mask_b);
  if (area_a == 0 || area_b == 0) return 0.0;
  cv::Mat both;
  cv::bitwise_and(mask_a != 0, mask_b != 0, both);
  const double inter = cv::countNonZero(both);
  return inter * inter / (area_a * area_b);
}

}  // namespace trail::tracker
