#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "trail/common/random.hpp"
#include "trail/common/validation.hpp"
#include "trail/loop/realism.hpp"

namespace trail::loop {
namespace {
namespace fs = std::filesystem;

size_t Index(const std::string& name) {
  const auto& m = RealismMeasures();
  for (size_t k = 0; k < m.size(); ++k)
    if (m[k].name == name) return k;
  ADD_FAILURE() << "no measure " << name;
  return 0;
}

// A trail picture: sky above `horizon`, a green field below with a grey
// tread widening towards the bottom; `ragged` px of noise on its edges
// (grass crossing it), a little texture everywhere.
LabelledImage TrailPicture(std::uint64_t seed, int ragged = 0, int width = 320, int height = 240) {
  LabelledImage im;
  im.name = "synthetic " + std::to_string(seed);
  im.bgr = cv::Mat(height, width, CV_8UC3);
  im.trail = cv::Mat::zeros(height, width, CV_8U);
  im.sky = cv::Mat::zeros(height, width, CV_8U);
  common::Rng rng(seed);
  const int horizon = height / 3;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const double noise = 12 * (rng.Uniform() - 0.5);
      cv::Vec3b& p = im.bgr.at<cv::Vec3b>(y, x);
      if (y < horizon) {
        p = cv::Vec3b(230, 180, 120);
        im.sky.at<std::uint8_t>(y, x) = 255;
        continue;
      }
      const double t = static_cast<double>(y - horizon) / (height - horizon);
      const double half = 8 + 0.3 * width * t, centre = 0.5 * width;
      const double jitter = ragged > 0 ? ragged * (2 * rng.Uniform() - 1) : 0;
      const bool tread = std::abs(x - centre) < half + jitter;
      const bool labelled = std::abs(x - centre) < half;
      if (labelled) im.trail.at<std::uint8_t>(y, x) = 255;
      p = tread ? cv::Vec3b(cv::saturate_cast<std::uint8_t>(150 + noise), cv::saturate_cast<std::uint8_t>(160 + noise),
                            cv::saturate_cast<std::uint8_t>(170 + noise))
                : cv::Vec3b(cv::saturate_cast<std::uint8_t>(40 + noise), cv::saturate_cast<std::uint8_t>(120 + noise),
                            cv::saturate_cast<std::uint8_t>(60 + noise));
    }
  return im;
}

TEST(Realism, TheWassersteinDistanceOfKnownSamples) {
  const std::vector<double> a{1, 2, 3, 4, 5};
  EXPECT_DOUBLE_EQ(Wasserstein1(a, a), 0.0);
  std::vector<double> shifted = a;
  for (double& x : shifted) x += 2.5;
  EXPECT_NEAR(Wasserstein1(a, shifted), 2.5, 1e-12);
  EXPECT_NEAR(Wasserstein1(shifted, a), 2.5, 1e-12);
  // Half the mass moves by 1: {0, 1} against {0.5, 0.5} is 0.5.
  EXPECT_NEAR(Wasserstein1({0, 1}, {0.5}), 0.5, 1e-12);
  EXPECT_TRUE(std::isnan(Wasserstein1({}, a)));
}

TEST(Realism, IdenticalSetsAreAtDistanceZeroAndAShiftedSetAtTheShift) {
  common::Rng rng(3);
  const size_t n = RealismMeasures().size();
  std::vector<std::vector<double>> real, shifted;
  for (int i = 0; i < 200; ++i) {
    std::vector<double> row(n);
    for (double& v : row) v = rng.Normal();
    real.push_back(row);
    for (double& v : row) v += 0.5;
    shifted.push_back(row);
  }
  for (const MeasureComparison& c : CompareMeasures(real, real)) {
    EXPECT_DOUBLE_EQ(c.distance, 0.0) << c.info.name;
    EXPECT_TRUE(c.median_in_real_band) << c.info.name;
  }
  for (const MeasureComparison& c : CompareMeasures(real, shifted)) {
    // W1 of a shifted sample is the shift; the unit is the real IQR (about
    // 1.35 for a standard normal; 200 draws of it).
    EXPECT_NEAR(c.w1, 0.5, 1e-9) << c.info.name;
    EXPECT_NEAR(c.distance, 0.5 / c.real_spread, 1e-9);
    EXPECT_GT(c.real_spread, 1.0);
    EXPECT_LT(c.real_spread, 1.7);
    EXPECT_NEAR(c.synthetic[2] - c.real[2], 0.5, 1e-9);
  }
}

TEST(Realism, TheMeasuresOfAKnownPicture) {
  tracker::TriangleTracker tracker;
  const LabelledImage clean = TrailPicture(1);
  const std::vector<double> m = MeasureImage(clean, tracker);
  ASSERT_EQ(m.size(), RealismMeasures().size());
  // A third of the picture is sky.
  EXPECT_NEAR(m[Index("sky_fraction")], 1.0 / 3, 0.01);
  // The tread's and the field's colours are far apart in Lab, and the
  // tracker finds this trail well.
  EXPECT_GT(m[Index("lab_difference")], 30);
  EXPECT_GT(m[Index("tracker_overlap")], 0.6);
  EXPECT_GT(m[Index("chi2_lab")], 0.8);
  // Nothing is clipped.
  EXPECT_DOUBLE_EQ(m[Index("clipped_white")], 0.0);
  EXPECT_DOUBLE_EQ(m[Index("clipped_black")], 0.0);
  // The luma's mean over the three regions, by their shares.
  cv::Mat grey;
  cv::cvtColor(clean.bgr, grey, cv::COLOR_BGR2GRAY);
  EXPECT_NEAR(m[Index("luminance_mean")], cv::mean(grey)[0], 1e-9);
  // A clean edge: about one edge pixel per pixel of it, nothing crossing.
  EXPECT_LT(m[Index("border_raggedness")], 1.6);
  EXPECT_LT(m[Index("border_clutter")], 0.02);
  // A ragged one (grass crossing 6 px either way): more edges, much crossing.
  const std::vector<double> r = MeasureImage(TrailPicture(1, 6), tracker);
  EXPECT_GT(r[Index("border_raggedness")], 1.5 * m[Index("border_raggedness")]);
  EXPECT_GT(r[Index("border_clutter")], 0.1);
  // Half the picture blown out white: half of it clipped.
  LabelledImage bright = clean;
  bright.bgr = clean.bgr.clone();
  bright.bgr.rowRange(0, bright.bgr.rows / 2).setTo(cv::Scalar::all(255));
  EXPECT_NEAR(MeasureImage(bright, tracker)[Index("clipped_white")], 0.5, 1e-9);
  // No sky label: its fraction is not defined (not 0).
  LabelledImage unlabelled = clean;
  unlabelled.sky = cv::Mat();
  EXPECT_TRUE(std::isnan(MeasureImage(unlabelled, tracker)[Index("sky_fraction")]));
  // No trail in the mask: nothing about the trail.
  LabelledImage no_trail = clean;
  no_trail.trail = cv::Mat::zeros(clean.trail.size(), CV_8U);
  const std::vector<double> n = MeasureImage(no_trail, tracker);
  EXPECT_TRUE(std::isnan(n[Index("tracker_overlap")]));
  EXPECT_TRUE(std::isnan(n[Index("border_raggedness")]));
  EXPECT_FALSE(std::isnan(n[Index("tracker_likelihood")]));
}

// Writes pictures in the Freiburg Forest layout; `brighter` added to every
// channel of the photographs.
void WriteFolder(const fs::path& dir, int count, int brighter) {
  fs::create_directories(dir / "rgb");
  fs::create_directories(dir / "masks");
  for (int i = 0; i < count; ++i) {
    const LabelledImage im = TrailPicture(static_cast<std::uint64_t>(10 + i));
    cv::Mat labels(im.bgr.size(), CV_8UC3, cv::Scalar(0, 255, 0));
    labels.setTo(cv::Scalar(170, 170, 170), im.trail);
    labels.setTo(cv::Scalar(255, 120, 0), im.sky);
    cv::Mat bgr = im.bgr + cv::Scalar::all(brighter);
    const std::string stem = "p" + std::to_string(i);
    ASSERT_TRUE(cv::imwrite((dir / "rgb" / (stem + ".png")).string(), bgr));
    ASSERT_TRUE(cv::imwrite((dir / "masks" / (stem + ".png")).string(), labels));
  }
}

TEST(Realism, TheCommandOnTheSameFolderTwiceFindsNoDistance) {
  const fs::path work = fs::path(testing::TempDir()) / "trailbed_realism_same";
  fs::remove_all(work);
  WriteFolder(work / "set", 8, 0);
  WriteFolder(work / "brighter", 8, 10);
  RealismOptions o;
  o.real_dir = (work / "set").string();
  o.synthetic_dir = (work / "set").string();
  o.out_dir = (work / "out").string();
  o.iterations = 30;
  const RealismResult same = RunRealism(o);
  EXPECT_EQ(same.real_images, 8);
  for (const MeasureComparison& c : same.measures)
    if (c.real_n > 0) {
      EXPECT_DOUBLE_EQ(c.distance, 0.0) << c.info.name;
    }
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(work / "out" / "realism.json"));
  EXPECT_EQ(j["measures"].size(), RealismMeasures().size());
  EXPECT_EQ(j["real"]["images"], 8);
  EXPECT_TRUE(fs::is_regular_file(work / "out" / "realism.html"));
  EXPECT_TRUE(fs::is_regular_file(work / "out" / "images.csv"));
  EXPECT_TRUE(fs::is_regular_file(work / "out" / "samples" / "real_0.png"));
  // Ten grey levels brighter: the luma's mean moves by ten, its spread not.
  o.synthetic_dir = (work / "brighter").string();
  o.out_dir = (work / "out_brighter").string();
  const RealismResult brighter = RunRealism(o);
  const MeasureComparison& mean = brighter.measures[Index("luminance_mean")];
  EXPECT_NEAR(mean.w1, 10.0, 0.05);
  EXPECT_NEAR(mean.distance, 10.0 / mean.real_spread, 0.05 / mean.real_spread);
  EXPECT_LT(brighter.measures[Index("luminance_sd")].w1, 0.1);
  EXPECT_DOUBLE_EQ(brighter.measures[Index("sky_fraction")].distance, 0.0);
}

TEST(Realism, ABadFolderIsBadInputNamingItAndWritesNothing) {
  const fs::path work = fs::path(testing::TempDir()) / "trailbed_realism_bad";
  fs::remove_all(work);
  WriteFolder(work / "set", 3, 0);
  fs::create_directories(work / "empty");
  RealismOptions o;
  o.real_dir = (work / "empty").string();
  o.synthetic_dir = (work / "set").string();
  o.out_dir = (work / "out").string();
  try {
    RunRealism(o);
    ADD_FAILURE() << "no error";
  } catch (const common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("empty: not a labelled image folder"), std::string::npos) << e.what();
  }
  fs::remove(work / "set" / "masks" / "p1.png");
  o.real_dir = (work / "set").string();
  try {
    RunRealism(o);
    ADD_FAILURE() << "no error";
  } catch (const common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("p1.png: the mask of"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(work / "out"));
}

TEST(Realism, ScenarioFramesAreTheSameForTheSameSeedAndDifferForAnother) {
  const fs::path work = fs::path(testing::TempDir()) / "trailbed_realism_frames";
  fs::remove_all(work);
  fs::create_directories(work);
  std::ofstream(work / "short.yaml") << "seed: 4\nworld:\n  sections: [{type: field, length_m: 40}]\n"
                                        "  trail: {length_m: 40}\ncamera: {width: 160, height: 120}\n"
                                        "population: {worlds: 2}\n";
  FrameSampling sampling;
  sampling.frames_per_world = 2;
  sampling.settle_frames = 3;
  const std::string file = (work / "short.yaml").string();
  const std::vector<LabelledImage> a = SampleScenarioFrames({file}, sampling, 160);
  const std::vector<LabelledImage> b = SampleScenarioFrames({file}, sampling, 160);
  ASSERT_EQ(a.size(), 4u) << "2 worlds x 2 places";
  EXPECT_EQ(a[0].name, "short.w4 s=5.0");
  EXPECT_EQ(a[3].name, "short.w5 s=35.0");
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(cv::norm(a[i].bgr, b[i].bgr, cv::NORM_INF), 0.0) << a[i].name;
    EXPECT_EQ(cv::norm(a[i].trail, b[i].trail, cv::NORM_INF), 0.0) << a[i].name;
    EXPECT_GT(cv::countNonZero(a[i].trail), 500) << "the tread in view at " << a[i].name;
    EXPECT_GT(cv::countNonZero(a[i].sky), 0) << "some sky at " << a[i].name;
  }
  EXPECT_GT(cv::norm(a[0].bgr, a[2].bgr, cv::NORM_L1), 0.0) << "another world, another picture";
  sampling.frames_per_world = 0;
  EXPECT_THROW(SampleScenarioFrames({file}, sampling, 160), common::ValidationError);
}

}  // namespace
}  // namespace trail::loop
