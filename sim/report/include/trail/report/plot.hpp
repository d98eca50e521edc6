#pragma once
/// Line plots for the reports a person reads: a metric against a swept
/// parameter, a tuner's convergence, distance over time. One layout drawn
/// two ways: a PNG (OpenCV) and an SVG (text), the same axes and ticks.

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace trail::report {

/// One line of a plot: points (x, y), optionally with a band [lo, hi] per
/// point (drawn as error bars) and the individual samples behind it.
struct PlotSeries {
  std::string label;
  std::vector<double> x, y;
  std::vector<double> lo, hi;  // empty, or one per point
  /// Samples drawn as dots (e.g. each seed's value at a point).
  std::vector<double> sample_x, sample_y;
  /// Join the points with a line (false: points only, a scatter).
  bool lines{true};
};

struct Plot {
  std::string title, x_label, y_label;
  std::vector<PlotSeries> series;
  /// Names for x = 0, 1, 2, ... when the parameter is not a number (empty:
  /// numeric ticks).
  std::vector<std::string> x_categories;
  int width{720}, height{440};
};

/// The plot as a BGR image.
cv::Mat PlotPng(const Plot& plot);
/// The plot as an SVG document.
std::string PlotSvg(const Plot& plot);

}  // namespace trail::report
