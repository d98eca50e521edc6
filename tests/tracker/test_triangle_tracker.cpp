#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "synthetic.hpp"
#include "trail/tracker/triangle_tracker.hpp"

namespace trail::tracker {
namespace {

using testing::Blobs;
using testing::TriangleImage;

const cv::Size kSize(320, 240);

double OverlapWith(const TriangleEstimate& e, const Triangle& truth) {
  return Overlap(TriangleMask(e.triangle, e.image_size), TriangleMask(truth, e.image_size));
}

TEST(TriangleTracker, FindsAKnownTriangle) {
  const Triangle truth{175, 70, 90, 250};
  const cv::Mat img = TriangleImage(kSize, truth, {70, 110, 150}, {50, 130, 60}, 12, 7);
  TriangleTracker tracker;
  const TriangleEstimate e = tracker.FindInImage(img);
  EXPECT_GE(OverlapWith(e, truth), 0.8);
  EXPECT_TRUE(e.trail);
  EXPECT_GE(e.likelihood, 0.6);
  EXPECT_EQ(e.image_size, kSize);
}

TEST(TriangleTracker, TracksAMovingTriangleInSequenceMode) {
  TriangleTracker tracker;
  double worst = 1.0, sum = 0;
  for (int frame = 0; frame < 30; ++frame) {
    const Triangle truth{140.0 + 2.0 * frame, 80, 70.0 + frame, 230.0 + frame};
    const cv::Mat img = TriangleImage(kSize, truth, {60, 100, 140}, {40, 120, 60}, 10,
                                      static_cast<std::uint64_t>(frame));
    const TriangleEstimate e = tracker.Track(img);
    if (frame < 10) continue;  // let the filter lock on
    worst = std::min(worst, OverlapWith(e, truth));
    sum += OverlapWith(e, truth);
  }
  EXPECT_GE(sum / 20, 0.8);
  EXPECT_GE(worst, 0.6);
}

TEST(TriangleTracker, ReportsNoTrailOnAnImageWithoutOne) {
  // Homogeneous grass-like texture: no region contrasts with its neighbours.
  const cv::Mat blobs = Blobs(kSize, 6, 3);
  cv::Mat img(kSize, CV_8UC3);
  for (int y = 0; y < kSize.height; ++y)
    for (int x = 0; x < kSize.width; ++x) {
      const double b = blobs.at<float>(y, x);
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(30 + 40 * b),
                                          cv::saturate_cast<uchar>(80 + 90 * b),
                                          cv::saturate_cast<uchar>(40 + 50 * b));
    }
  TriangleTracker tracker;
  const TriangleEstimate e = tracker.FindInImage(img);
  EXPECT_LT(e.likelihood, 0.6);
  EXPECT_FALSE(e.trail);
}

// Trail and grass of equal lightness but different chroma, under strong
// shadows (brightness only): chroma alone separates them.
TEST(TriangleTracker, PicksAbWhenABrightnessOnlyDistractorExists) {
  const Triangle truth{160, 60, 80, 240};
  cv::Mat img = TriangleImage(kSize, truth, {80, 110, 130}, {75, 122, 100}, 3, 11);
  const cv::Mat shadow = Blobs(kSize, 20, 5);
  for (int y = 0; y < kSize.height; ++y)
    for (int x = 0; x < kSize.width; ++x) {
      const float f = 0.25f + 1.5f * shadow.at<float>(y, x);
      img.at<cv::Vec3b>(y, x) = img.at<cv::Vec3b>(y, x) * f;
    }
  TriangleTracker tracker;
  const TriangleEstimate e = tracker.FindInImage(img);
  EXPECT_EQ(e.cue, Cue::kAb);
  EXPECT_GE(OverlapWith(e, truth), 0.6);
}

// A bright grey trail on a dark grey border, both with strong colour noise of
// the same statistics: lightness alone separates them.
TEST(TriangleTracker, PicksLWhenTrailAndBorderShareChroma) {
  const Triangle truth{160, 60, 80, 240};
  cv::Mat img = TriangleImage(kSize, truth, {150, 150, 150}, {95, 95, 95}, 3, 13);
  // Blobs of 12 px survive the 4x downsampling to the processing size.
  const cv::Mat tint_a = Blobs(kSize, 12, 17), tint_b = Blobs(kSize, 12, 19);
  for (int y = 0; y < kSize.height; ++y)
    for (int x = 0; x < kSize.width; ++x) {
      // Chroma noise with no change of lightness: red/green and blue/yellow.
      const float a = 110.0f * (tint_a.at<float>(y, x) - 0.5f), b = 110.0f * (tint_b.at<float>(y, x) - 0.5f);
      cv::Vec3b& p = img.at<cv::Vec3b>(y, x);
      p = cv::Vec3b(cv::saturate_cast<uchar>(p[0] + b), cv::saturate_cast<uchar>(p[1] - a - 0.2f * b),
                    cv::saturate_cast<uchar>(p[2] + a));
    }
  TriangleTracker tracker;
  const TriangleEstimate e = tracker.FindInImage(img);
  EXPECT_EQ(e.cue, Cue::kL);
  EXPECT_GE(OverlapWith(e, truth), 0.6);
}

TEST(TriangleTracker, SameSeedSameAnswer) {
  const Triangle truth{150, 80, 60, 230};
  const cv::Mat img = TriangleImage(kSize, truth, {70, 110, 150}, {50, 130, 60}, 12, 21);
  TriangleTracker a, b;
  const TriangleEstimate ea = a.FindInImage(img), eb = b.FindInImage(img);
  EXPECT_EQ(ea.triangle.x_top, eb.triangle.x_top);
  EXPECT_EQ(ea.triangle.x_left, eb.triangle.x_left);
  EXPECT_EQ(ea.likelihood, eb.likelihood);
  // Single-image mode resets: the same tracker gives the same answer again.
  EXPECT_EQ(a.FindInImage(img).likelihood, ea.likelihood);
}

TEST(TrianglePrior, LearnsMeanAndCovarianceFromLabelledTriangles) {
  std::vector<Triangle> examples;
  for (int i = 0; i < 50; ++i)
    examples.push_back({39.5 + (i % 5 - 2), 19.5 + (i % 3 - 1), 9.5 + (i % 7 - 3), 69.5 + (i % 4)});
  const TrianglePrior prior = TrianglePrior::Learn(examples, {80, 60});
  EXPECT_EQ(prior.kind, TrianglePrior::Kind::kGaussian);
  EXPECT_NEAR(prior.mean[0], 40.0 / 80.0, 0.01);
  EXPECT_NEAR(prior.mean[1], 20.0 / 60.0, 0.01);
  EXPECT_GT(prior.covariance(0, 0), 0);
  EXPECT_NO_THROW(prior.Validate());
}

// Two trails in one picture: a faint one where the prior says trails are
// and a plain one elsewhere. Searching uniformly the tracker takes the plain
// one; drawing its particles from the prior, the faint one.
TEST(TrianglePrior, ATrackerSamplingFromThePriorFindsTheTrailWhereThePriorSays) {
  const Triangle faint{70, 110, 10, 130}, plain{250, 110, 190, 310};
  const cv::Mat img = TriangleImage(kSize, plain, {70, 110, 150}, {50, 130, 60}, 12, 5);
  {
    // The faint trail: a tread colour nearer the border's.
    cv::Mat tread(img.size(), img.type(), cv::Scalar(55, 124, 80));
    cv::Mat noise(img.size(), CV_16SC3);
    cv::randn(noise, 0, 12);
    cv::Mat noisy;
    tread.convertTo(noisy, CV_16SC3);
    noisy += noise;
    noisy.convertTo(tread, CV_8UC3);
    tread.copyTo(img, TriangleMask(faint, img.size()));
  }
  // Labelled triangles about the faint one (the tracker's 80x60 pixels).
  std::vector<Triangle> examples;
  for (int i = 0; i < 50; ++i)
    examples.push_back({17.5 + 0.5 * (i % 5 - 2), 27.5 + 0.5 * (i % 3 - 1), 2.5 + 0.5 * (i % 7 - 3), 32.5 + 0.5 * (i % 4)});
  TriangleTrackerOptions options;
  const TriangleEstimate uniform = TriangleTracker(options).FindInImage(img);
  options.prior = TrianglePrior::Learn(examples, {80, 60});
  const TriangleEstimate with_prior = TriangleTracker(options).FindInImage(img);
  EXPECT_GE(OverlapWith(uniform, plain), 0.6) << "the control: searching uniformly finds the plain trail";
  EXPECT_LT(OverlapWith(uniform, faint), 0.2);
  EXPECT_GE(OverlapWith(with_prior, faint), 0.6);
  EXPECT_LT(OverlapWith(with_prior, plain), 0.2);
}

TEST(TriangleTrackerOptions, RejectsBadValues) {
  TriangleTrackerOptions o;
  o.particles = 0;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o = {};
  o.prior.kind = TrianglePrior::Kind::kGaussian;
  o.prior.covariance = -Eigen::Matrix4d::Identity();
  EXPECT_THROW(o.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace trail::tracker
