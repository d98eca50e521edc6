#pragma once
/// The triangle tracker in single-image mode on photographs: finding the
/// trail in ordinary pictures (`trailbed find-trail`) and scoring it
/// against segmentation masks (`trailbed eval-images`, e.g. the Freiburg
/// Forest data set: masks <stem>.png with the trail in RGB 170,170,170).

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "trail/tracker/triangle_tracker.hpp"

namespace trail::loop {

struct PhotoOptions {
  /// Particle filter iterations per image (the tracker's single-image mode).
  int iterations{100};
  /// Seed of the particle stream.
  std::uint64_t seed{1};
  /// Where to draw each image's estimate over it (empty: nowhere).
  std::string overlay_dir;
};

/// One photograph's estimate, in its own pixels.
struct PhotoEstimate {
  std::string file;
  /// The triangle's apex, bottom left and bottom right (px).
  std::array<std::array<double, 2>, 3> triangle{};
  std::string cue;
  double likelihood{0};
  bool trail{false};
  /// Against the mask, when it shows a trail (eval-images).
  std::optional<double> overlap;
  /// Whether the mask shows a trail.
  bool mask_has_trail{false};
};

struct PhotoEvaluation {
  std::vector<PhotoEstimate> images;
  /// Median overlap over the images whose mask shows a trail, and that of
  /// the fixed centre-bottom triangle (Rasmussen et al. 2009's baseline).
  double median_overlap{0}, median_overlap_fixed_triangle{0};
  int trail_images{0}, trail_reported{0};
  int no_trail_images{0}, no_trail_correct{0};
};

/// Reads a photograph as 8-bit BGR; throws common::InputError naming the
/// file when it is missing or does not decode.
cv::Mat ReadPhotograph(const std::string& path);

/// The trail in each of `images`.
std::vector<PhotoEstimate> FindTrail(const std::vector<std::string>& images, const PhotoOptions& options);

/// Every .jpg/.jpeg/.png of `image_dir` (sorted) against `mask_dir`'s
/// <stem>.png; throws common::InputError for a missing folder or mask, a
/// mask of another size, or no images.
PhotoEvaluation EvaluatePhotographs(const std::string& image_dir, const std::string& mask_dir,
                                    const PhotoOptions& options);

/// As JSON: {"images": [{file, triangle, cue, likelihood, trail, overlap}],
/// median_overlap, ...}.
std::string PhotoJson(const std::vector<PhotoEstimate>& images);
std::string PhotoJson(const PhotoEvaluation& evaluation);

}  // namespace trail::loop
