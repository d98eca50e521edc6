#include "trail/report/plot.hpp"

#include "trail/report/markup.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace trail::report {
namespace {

struct Rgb {
  int r, g, b;
};
// Colour-blind-safe palette (Okabe-Ito).
constexpr Rgb kPalette[] = {{0, 114, 178}, {213, 94, 0}, {0, 158, 115}, {204, 121, 167},
                            {230, 159, 0}, {86, 180, 233}, {240, 228, 66}, {0, 0, 0}};
constexpr Rgb kAxis{60, 60, 60}, kGrid{225, 225, 225};

// Drawing primitives in pixel coordinates (y down), for both outputs.
class Canvas {
 public:
  virtual ~Canvas() = default;
  virtual void Line(double x0, double y0, double x1, double y1, Rgb c, double width) = 0;
  virtual void Dot(double x, double y, double radius, Rgb c) = 0;
  // anchor: 0 left, 1 centre, 2 right; rotated: vertical text.
  virtual void Text(double x, double y, const std::string& text, double size, Rgb c, int anchor, bool rotated = false) = 0;
};

class PngCanvas : public Canvas {
 public:
  explicit PngCanvas(cv::Mat& img) : img_(img) {}
  void Line(double x0, double y0, double x1, double y1, Rgb c, double width) override {
    cv::line(img_, P(x0, y0), P(x1, y1), S(c), std::max(1, static_cast<int>(std::lround(width))), cv::LINE_AA, 4);
  }
  void Dot(double x, double y, double radius, Rgb c) override {
    cv::circle(img_, P(x, y), static_cast<int>(std::lround(radius * 16)), S(c), cv::FILLED, cv::LINE_AA, 4);
  }
  void Text(double x, double y, const std::string& text, double size, Rgb c, int anchor, bool rotated) override {
    const double scale = size / 40.0;  // Hershey simplex: ~22 px high at scale 1
    int base = 0;
    const cv::Size sz = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
    if (!rotated) {
      const int x0 = static_cast<int>(std::lround(x - 0.5 * anchor * sz.width));
      cv::putText(img_, text, {x0, static_cast<int>(std::lround(y + 0.35 * sz.height))}, cv::FONT_HERSHEY_SIMPLEX,
                  scale, S(c), 1, cv::LINE_AA);
      return;
    }
    // Vertical: draw into a strip and rotate it into place.
    cv::Mat strip(sz.height + base + 2, sz.width + 2, img_.type(), cv::Scalar(255, 255, 255));
    cv::putText(strip, text, {1, sz.height}, cv::FONT_HERSHEY_SIMPLEX, scale, S(c), 1, cv::LINE_AA);
    cv::Mat up;
    cv::rotate(strip, up, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int x0 = static_cast<int>(std::lround(x - 0.5 * up.cols)), y0 = static_cast<int>(std::lround(y - 0.5 * up.rows));
    const cv::Rect roi = cv::Rect(x0, y0, up.cols, up.rows) & cv::Rect(0, 0, img_.cols, img_.rows);
    if (roi.area() > 0) up(roi - cv::Point(x0, y0)).copyTo(img_(roi));
  }

 private:
  static cv::Point P(double x, double y) {
    return {static_cast<int>(std::lround(x * 16)), static_cast<int>(std::lround(y * 16))};
  }
  static cv::Scalar S(Rgb c) { return cv::Scalar(c.b, c.g, c.r); }
  cv::Mat& img_;
};

class SvgCanvas : public Canvas {
 public:
  void Line(double x0, double y0, double x1, double y1, Rgb c, double width) override {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"rgb(%d,%d,%d)\" stroke-width=\"%.1f\"/>\n",
                  x0, y0, x1, y1, c.r, c.g, c.b, width);
    out_ << buf;
  }
  void Dot(double x, double y, double radius, Rgb c) override {
    char buf[160];
    std::snprintf(buf, sizeof buf, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\" fill=\"rgb(%d,%d,%d)\"/>\n", x, y, radius,
                  c.r, c.g, c.b);
    out_ << buf;
  }
  void Text(double x, double y, const std::string& text, double size, Rgb c, int anchor, bool rotated) override {
    static const char* anchors[] = {"start", "middle", "end"};
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "<text x=\"%.1f\" y=\"%.1f\" font-family=\"sans-serif\" font-size=\"%.0f\" fill=\"rgb(%d,%d,%d)\" "
                  "text-anchor=\"%s\" dominant-baseline=\"middle\"",
                  x, y, size * 0.62, c.r, c.g, c.b, anchors[anchor]);
    out_ << buf;
    if (rotated) {
      std::snprintf(buf, sizeof buf, " transform=\"rotate(-90 %.1f %.1f)\"", x, y);
      out_ << buf;
    }
    out_ << ">" << markup::Escape(text) << "</text>\n";
  }
  std::string str() const { return out_.str(); }

 private:
  std::ostringstream out_;
};

// Tick positions for [lo, hi]: about five at 1, 2 or 5 times a power of ten.
std::vector<double> Ticks(double lo, double hi) {
  const double raw = (hi - lo) / 5.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  std::vector<double> ticks;
  for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * step; t += step) ticks.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  return ticks;
}

std::string TickLabel(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void Draw(const Plot& plot, Canvas& c) {
  const double left = 72, right = 160, top = 40, bottom = 56;
  const double w = plot.width - left - right, h = plot.height - top - bottom;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  auto extend = [](double v, double& lo, double& hi) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  };
  for (const PlotSeries& s : plot.series) {
    for (double v : s.x) extend(v, x0, x1);
    for (double v : s.sample_x) extend(v, x0, x1);
    for (double v : s.y) extend(v, y0, y1);
    for (double v : s.lo) extend(v, y0, y1);
    for (double v : s.hi) extend(v, y0, y1);
    for (double v : s.sample_y) extend(v, y0, y1);
  }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1;
  if (!std::isfinite(y0)) y0 = 0, y1 = 1;
  if (!plot.x_categories.empty()) x0 = -0.5, x1 = static_cast<double>(plot.x_categories.size()) - 0.5;
  if (x1 - x0 < 1e-12) x0 -= 1, x1 += 1;
  if (y1 - y0 < 1e-12) y0 -= 1, y1 += 1;
  const double pad_x = plot.x_categories.empty() ? 0.04 * (x1 - x0) : 0.0, pad_y = 0.06 * (y1 - y0);
  x0 -= pad_x, x1 += pad_x, y0 -= pad_y, y1 += pad_y;
  auto X = [&](double v) { return left + (v - x0) / (x1 - x0) * w; };
  auto Y = [&](double v) { return top + (1.0 - (v - y0) / (y1 - y0)) * h; };

  // Grid, ticks, axes, labels.
  for (double t : Ticks(y0, y1)) {
    c.Line(left, Y(t), left + w, Y(t), kGrid, 1);
    c.Text(left - 6, Y(t), TickLabel(t), 20, kAxis, 2);
  }
  if (plot.x_categories.empty()) {
    for (double t : Ticks(x0, x1)) {
      c.Line(X(t), top, X(t), top + h, kGrid, 1);
      c.Text(X(t), top + h + 14, TickLabel(t), 20, kAxis, 1);
    }
  } else {
    for (size_t i = 0; i < plot.x_categories.size(); ++i)
      c.Text(X(static_cast<double>(i)), top + h + 14, plot.x_categories[i], 20, kAxis, 1);
  }
  c.Line(left, top + h, left + w, top + h, kAxis, 1.5);
  c.Line(left, top, left, top + h, kAxis, 1.5);
  c.Text(0.5 * plot.width, 20, plot.title, 26, kAxis, 1);
  c.Text(left + 0.5 * w, top + h + 38, plot.x_label, 22, kAxis, 1);
  c.Text(18, top + 0.5 * h, plot.y_label, 22, kAxis, 1, true);

  for (size_t k = 0; k < plot.series.size(); ++k) {
    const PlotSeries& s = plot.series[k];
    const Rgb col = kPalette[k % (sizeof kPalette / sizeof kPalette[0])];
    for (size_t i = 0; i < s.sample_x.size() && i < s.sample_y.size(); ++i)
      c.Dot(X(s.sample_x[i]), Y(s.sample_y[i]), 2.5, Rgb{(col.r + 255) / 2, (col.g + 255) / 2, (col.b + 255) / 2});
    for (size_t i = 0; i < s.x.size() && i < s.lo.size() && i < s.hi.size(); ++i) {
      c.Line(X(s.x[i]), Y(s.lo[i]), X(s.x[i]), Y(s.hi[i]), col, 1.2);
      c.Line(X(s.x[i]) - 4, Y(s.lo[i]), X(s.x[i]) + 4, Y(s.lo[i]), col, 1.2);
      c.Line(X(s.x[i]) - 4, Y(s.hi[i]), X(s.x[i]) + 4, Y(s.hi[i]), col, 1.2);
    }
    for (size_t i = 1; s.lines && i < s.x.size() && i < s.y.size(); ++i)
      c.Line(X(s.x[i - 1]), Y(s.y[i - 1]), X(s.x[i]), Y(s.y[i]), col, 2);
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) c.Dot(X(s.x[i]), Y(s.y[i]), 3.5, col);
    // Legend.
    const double ly = top + 10 + 20.0 * static_cast<double>(k);
    c.Line(left + w + 14, ly, left + w + 34, ly, col, 2);
    c.Text(left + w + 40, ly, s.label, 20, kAxis, 0);
  }
}

}  // namespace

cv::Mat PlotPng(const Plot& plot) {
  cv::Mat img(plot.height, plot.width, CV_8UC3, cv::Scalar(255, 255, 255));
  PngCanvas canvas(img);
  Draw(plot, canvas);
  return img;
}

std::string PlotSvg(const Plot& plot) {
  SvgCanvas canvas;
  Draw(plot, canvas);
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << plot.width << "\" height=\"" << plot.height
      << "\" viewBox=\"0 0 " << plot.width << " " << plot.height << "\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << canvas.str() << "</svg>\n";
  return svg.str();
}

}  // namespace trail::report
