#pragma once
/// `trailbed realism`: the bed's camera frames beside real photographs on
/// the same measures, and how far apart the two are. Each measure is taken
/// on every image of both sets (a photograph with its hand-labelled trail
/// mask; a rendered frame with its exact one), and the two distributions
/// are compared by their percentiles and the Wasserstein-1 distance scaled
/// by the photographs' own spread. The measures and their definitions are
/// in RealismMeasures() and docs/validation.md.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "trail/tracker/triangle_tracker.hpp"

namespace trail::loop {

/// One image with what is known of it, at the working size.
struct LabelledImage {
  /// Where it came from: the photograph's file name, or
  /// "<scenario>.w<seed> s=<m>".
  std::string name;
  cv::Mat bgr;    ///< CV_8UC3
  cv::Mat trail;  ///< CV_8UC1, 255 on the trail's tread
  cv::Mat sky;    ///< CV_8UC1, 255 on the sky; empty when not known
};

struct MeasureInfo {
  std::string name, unit, what;
};

/// Every measure, in the order MeasureImage returns them.
const std::vector<MeasureInfo>& RealismMeasures();

/// The measures of one image (NaN where one is not defined: no trail in
/// the mask, no sky label, too little border). `tracker` is the triangle
/// tracker in single-image mode (reset on every image, so a value depends
/// on its image alone).
std::vector<double> MeasureImage(const LabelledImage& image, tracker::TriangleTracker& tracker);

/// How textured `region` of a picture is, as shares of its mean grey level
/// (%): the fine part (what a Gaussian of 2 px removes) and the middle part
/// (between Gaussians of 2 and 8 px), over the region's pixels in the lower
/// half of the picture, 3 px in from its edge (sizes at 640 pixels across,
/// scaled to the picture's width); NaN for less than 1/600 of the picture.
std::array<double, 2> TextureShares(const cv::Mat& bgr, const cv::Mat& region);

/// The Wasserstein-1 (earth mover's) distance between two samples' empirical
/// distributions: the area between their distribution functions. 0 for
/// identical samples, |c| for a sample and itself shifted by c. NaN when
/// either is empty.
double Wasserstein1(std::vector<double> a, std::vector<double> b);

/// One measure over both sets.
struct MeasureComparison {
  MeasureInfo info;
  /// Images where the measure is defined.
  int real_n{0}, synthetic_n{0};
  /// The 5th, 25th, 50th, 75th and 95th percentiles.
  std::array<double, 5> real{}, synthetic{};
  double w1{0};
  /// The photographs' interquartile range (their standard deviation where
  /// it is 0; 1 where that is 0 too), the unit of `distance`.
  double real_spread{1};
  /// w1 / real_spread: 0 the same distribution; 1 as far apart as the
  /// middle half of the photographs is wide.
  double distance{0};
  /// The synthetic median lies within the photographs' 25-75 % band.
  bool median_in_real_band{false};
};

/// `real` and `synthetic`: one row per image, one column per measure.
std::vector<MeasureComparison> CompareMeasures(const std::vector<std::vector<double>>& real,
                                               const std::vector<std::vector<double>>& synthetic);

/// Reads a folder of the Freiburg Forest layout: rgb/<stem>.jpg|.png and
/// masks/<stem>.png with the trail in RGB 170,170,170 and the sky in RGB
/// 0,120,255 (Valada et al., ISER 2016), each scaled to `width` pixels
/// across. Throws common::InputError naming the folder or file (no rgb/ or
/// masks/, a missing mask, a mask of another size, no images).
std::vector<LabelledImage> ReadLabelledFolder(const std::string& dir, int width);

/// How frames are sampled from scenarios.
struct FrameSampling {
  /// Worlds of each scenario (world seeds from its population.first_seed);
  /// 0: the file's population.worlds.
  int worlds{0};
  /// Places on each world's trail, evenly spaced from 5 m to 5 m before its
  /// end. In [1, 1000].
  int frames_per_world{20};
  /// The camera stands up to this far left or right of the centreline
  /// (uniform, seeded from the world), as a person or a robot on the trail
  /// does (m). In [0, 2].
  double max_lateral_m{0.3};
  /// Frames the camera's exposure settles over at each place. In [1, 200].
  int settle_frames{30};
};

/// The forward camera's frames (after the camera effects, exposure
/// settled; exact trail and sky masks) at evenly spaced places of each
/// scenario's worlds, scaled to `width` across. Throws common::InputError
/// for a bad scenario file or option.
std::vector<LabelledImage> SampleScenarioFrames(const std::vector<std::string>& scenario_files,
                                                const FrameSampling& sampling, int width);

struct RealismOptions {
  /// The photographs (ReadLabelledFolder's layout).
  std::string real_dir;
  /// The bed's side: scenario files, or a folder of frames in the same
  /// layout (e.g. a data set the bed wrote); exactly one of the two.
  std::vector<std::string> scenarios;
  std::string synthetic_dir;
  FrameSampling sampling;
  /// Working width (px) both sets are scaled to. In [64, 2048].
  int width{320};
  /// Images of each set shown on the page. In [0, 100].
  int shown{8};
  /// The tracker's single-image mode.
  int iterations{100};
  std::uint64_t seed{1};
  /// Output folder (realism.json, realism.html, images.csv, samples/).
  std::string out_dir;
};

struct RealismResult {
  std::vector<MeasureComparison> measures;
  int real_images{0}, synthetic_images{0};
};

/// Reads, samples, measures, compares and writes out_dir (an output folder
/// of the command "realism", replaced whole; nothing written on an error).
RealismResult RunRealism(const RealismOptions& options);

/// The text a person reads: one line per measure.
std::string RealismText(const RealismResult& result);

}  // namespace trail::loop
