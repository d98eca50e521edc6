#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "trail/tracker/appearance.hpp"

namespace trail::tracker {
namespace {

TEST(ChiSquared, MatchesHandComputedValues) {
  // H_a = (0.5, 0.5, 0), H_b = (0.25, 0.25, 0.5):
  // 1/2 [ (0.25)^2/0.75 + (0.25)^2/0.75 + 0.5^2/0.5 ] = 1/2 [1/12 + 1/12 + 1/2] = 1/3.
  const int a[] = {2, 2, 0}, b[] = {1, 1, 2};
  EXPECT_NEAR(ChiSquared(a, b, 3), 1.0 / 3.0, 1e-12);
  // Identical histograms (whatever their counts): 0. Disjoint ones: 1.
  const int c[] = {4, 4, 0};
  EXPECT_DOUBLE_EQ(ChiSquared(a, c, 3), 0.0);
  const int d[] = {0, 0, 7};
  EXPECT_DOUBLE_EQ(ChiSquared(a, d, 3), 1.0);
}

TEST(AppearanceLikelihood, EquationOne) {
  // Perfect contrast and perfect symmetry: 1. No contrast at all: 1/3.
  EXPECT_DOUBLE_EQ(AppearanceFromChi2(1, 1, 0), 1.0);
  EXPECT_DOUBLE_EQ(AppearanceFromChi2(0, 0, 0), 1.0 / 3.0);
  EXPECT_NEAR(AppearanceFromChi2(0.9, 0.6, 0.3), (0.9 + 0.6 + 0.7) / 3.0, 1e-15);
}

TEST(LabelIntegral, HistogramsCountTheRightPixels) {
  // A label image whose label is the column index mod 5; compare the
  // integral's histograms with a brute-force count over the pixel masks.
  cv::Mat labels(30, 40, CV_8UC1);
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x) labels.at<uchar>(y, x) = static_cast<uchar>((x * 7 + y * 3) % 5);
  const LabelIntegral integral(labels, 5);
  const Triangle t{18.3, 6.7, 12.2, 27.9};
  int left[5], trail[5], right[5];
  const auto area = integral.Histograms(t, left, trail, right);
  const double w = t.x_right - t.x_left;
  const cv::Mat m_trail = TriangleMask(t, labels.size());
  const cv::Mat m_left = TriangleMask({t.x_top, t.y_top, t.x_left - w, t.x_left}, labels.size());
  const cv::Mat m_right = TriangleMask({t.x_top, t.y_top, t.x_right, t.x_right + w}, labels.size());
  int expect[3][5] = {};
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x) {
      const int l = labels.at<uchar>(y, x);
      expect[0][l] += m_left.at<uchar>(y, x) ? 1 : 0;
      expect[1][l] += m_trail.at<uchar>(y, x) ? 1 : 0;
      expect[2][l] += m_right.at<uchar>(y, x) ? 1 : 0;
    }
  for (int l = 0; l < 5; ++l) {
    EXPECT_EQ(left[l], expect[0][l]);
    EXPECT_EQ(trail[l], expect[1][l]);
    EXPECT_EQ(right[l], expect[2][l]);
  }
  EXPECT_EQ(area[1], cv::countNonZero(m_trail));
  EXPECT_EQ(area[0], cv::countNonZero(m_left));
  EXPECT_EQ(area[2], cv::countNonZero(m_right));
  // The three regions do not overlap.
  EXPECT_EQ(cv::countNonZero(m_trail & m_left), 0);
  EXPECT_EQ(cv::countNonZero(m_trail & m_right), 0);
}

TEST(AppearanceLikelihood, NeedsBothNeighboursVisible) {
  // Label 1 inside a centred triangle, 0 elsewhere. A triangle hugging the
  // left image edge has no visible left neighbour and must score 0.
  cv::Mat labels = TriangleMask({40, 5, 25, 55}, {80, 60}) / 255;
  const LabelIntegral integral(labels, 2);
  AppearanceOptions options;
  const double centred = AppearanceLikelihood({40, 5, 25, 55}, integral, options);
  EXPECT_GT(centred, 0.95);
  EXPECT_DOUBLE_EQ(AppearanceLikelihood({1, 5, 0, 14}, integral, options), 0.0);
  // And a tiny triangle is not significant either.
  EXPECT_DOUBLE_EQ(AppearanceLikelihood({40, 57, 39.5, 40.5}, integral, options), 0.0);
}

TEST(Overlap, Formula) {
  cv::Mat a(10, 10, CV_8UC1, cv::Scalar(0)), b = a.clone();
  a.rowRange(0, 5).setTo(255);  // 50 px
  b.rowRange(0, 10).colRange(0, 5).setTo(255);  // 50 px, 25 shared
  EXPECT_DOUBLE_EQ(Overlap(a, b), 25.0 * 25.0 / (50.0 * 50.0));
  EXPECT_DOUBLE_EQ(Overlap(a, a), 1.0);
  EXPECT_DOUBLE_EQ(Overlap(a, cv::Mat(10, 10, CV_8UC1, cv::Scalar(0))), 0.0);
}

TEST(Overlap, TriangleOverlapEqualsMaskOverlap) {
  cv::Mat mask = TriangleMask({30, 10, 5, 70}, {80, 60});
  mask.rowRange(40, 60).colRange(50, 80).setTo(255);
  for (const Triangle t : {Triangle{40, 5, 10, 60}, Triangle{70, 30, 40, 110}, Triangle{0, 58, -20, 3}}) {
    EXPECT_DOUBLE_EQ(TriangleOverlap(t, mask), Overlap(TriangleMask(t, mask.size()), mask));
  }
}

}  // namespace
}  // namespace trail::tracker
