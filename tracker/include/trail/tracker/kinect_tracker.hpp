#pragma once
/// The Kinect tracker on two Kinect-style RGB-D cameras (II): both
/// colour pictures clustered jointly into k-means labels; every pixel put in
/// the vehicle frame (through its depth, or on the ground plane where depth
/// is missing, II-C) and rasterised into a 0.1 m grid, each cell holding its
/// mode label; from the depth points alone, the median absolute deviation of
/// height over robot-sized windows (II-D: "height traversability") and of the
/// vertical component of PCL's k = 25 normals ("normal variance"). A
/// hypothesis of Rasmussen et al. 2011's arc state is scored on the maps: L_colour is seed
/// 001's appearance likelihood on the cells' labels, L_height and L_normal
/// the neighbours' mean badness minus the trail region's. How much the
/// structural cues count against colour follows the light (III): the share of
/// pixels with depth against the share of well-exposed colour pixels.
///
/// Frames: each camera's calibration (PinholeCamera) is OpenCV's camera frame
/// with its pose on the vehicle; the vehicle frame V has x forward, y left,
/// z up (the Kinect paper's "Y" is our z).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "trail/tracker/arc_tracker.hpp"
#include "trail/tracker/pinhole_camera.hpp"
#include "trail/common/random.hpp"
#include "trail/tracker/textons.hpp"
#include "trail/tracker/trail_state.hpp"
#include "trail/tracker/types.hpp"

namespace trail::tracker {

struct KinectMapOptions {
  /// Grid cell side (m; the Kinect paper: 0.1). In [0.02, 1].
  double cell_m{0.1};
  /// The mapped area in the vehicle frame (m): x in [x_min_m, x_max_m],
  /// y in [-y_max_m, y_max_m]. The pair at 1.2 m pitched 45 degrees down
  /// sees the ground from about 0.5 to 2.8 m ahead. x_min < x_max <= 20,
  /// y_max in (0, 20].
  double x_min_m{0.0}, x_max_m{4.0}, y_max_m{3.0};
  /// Both images are processed at this size (the Kinect paper: depth downsampled to
  /// 160x120 for point-cloud processing). At least 16x12.
  cv::Size processing_size{160, 120};
  /// Side of the window (m) over which height's median absolute deviation is
  /// taken around each cell (the Kinect paper: "robot-sized bins"; a window of the
  /// RMP 400's half width, so that a window on a 1 m tread stays on it).
  /// In [cell_m, 3].
  double height_window_m{0.5};
  /// The same for the normals' vertical component (the Kinect paper bins it on the
  /// map; a 3x3-cell window keeps a few dozen points in each). In [cell_m, 3].
  double normal_window_m{0.3};
  /// Neighbours for each point's normal (the Kinect paper: PCL, k = 25). In [3, 200].
  int normal_neighbours{25};
  /// How the neighbours are found in each camera's organised cloud:
  /// "window", the k nearest among the normal_window_px^2 pixels around
  /// the point (WindowNormalVerticals: PCL's normal wherever the cloud's k
  /// nearest lie in the window, at a tenth of the cost), or "pcl", PCL's own
  /// organised k-nearest-neighbour search.
  std::string normal_search{"window"};
  /// The window's side (px, odd, in [3, 31]; its square at least k).
  int normal_window_px{9};
  /// A window needs this many depth points for a badness value. >= 1.
  int min_window_points{6};
  /// Depth points higher than this above the ground plane (canopy, trunks
  /// far up) are left out of the structural maps (m). In (0, 10].
  double max_height_m{1.5};
  /// Threads for the normals (PCL's OpenMP estimator; the result does not
  /// depend on it). In [1, 64].
  int threads{2};
  /// A colour pixel is "well-exposed" (the Kinect paper, III: "neither under- nor
  /// over-saturated") when its luma (BT.601, 8-bit) is above dark_level and
  /// its brightest channel below bright_level. The dark level sits ~2.5
  /// stops under mid-grey: a night picture at the camera's highest gain is
  /// read noise of about that size. 0 <= dark < bright <= 255.
  int dark_level{40};
  int bright_level{245};
  void Validate() const;
};

/// The vehicle-coordinate maps of one pair of frames. Cells are listed
/// where they hold something, each as a ground point (its centre, `pixel`
/// its row-major index in the cols x rows grid).
struct KinectMaps {
  int cols{0}, rows{0};
  double cell_m{0.1}, x_min_m{0}, y_min_m{0};
  /// Cells any colour pixel fell in, and their mode label.
  std::vector<GroundLookup::Point> colour_cells;
  std::vector<std::uint8_t> labels;
  /// Cells whose windows hold enough depth points, with the median absolute
  /// deviation of height (m) and of the normals' vertical component.
  std::vector<GroundLookup::Point> structure_cells;
  std::vector<float> height_mad, normal_mad;
  /// The colourised cloud: depth points in V and their labels.
  std::vector<Eigen::Vector3f> points;
  std::vector<std::uint8_t> point_labels;
  int label_count{0};
  /// Of all pixels of both cameras: the share with depth and the share of
  /// well-exposed colour (the Kinect paper, III's two counts).
  double valid_depth_fraction{0}, well_exposed_fraction{0};
};

/// The Kinect paper III's weighting of the structural cues against colour: each
/// cue's share ramps from 0 at its lower bound to 1 at its upper bound
/// (the "absolute bounds"), and between them the two count fractions weigh
/// each other (the scene-dependent part). The weights sum to 1, or are both
/// 0 when neither cue has what it needs.
struct CueWeightingOptions {
  /// Valid-depth share at which structure starts to count and counts fully.
  double depth_low{0.05}, depth_high{0.3};
  /// Well-exposed share at which colour starts to count and counts fully.
  double exposed_low{0.1}, exposed_high{0.5};
  void Validate() const;
};
struct CueWeights {
  double appearance{0}, structure{0};
};
CueWeights WeighCues(double valid_depth_fraction, double well_exposed_fraction, const CueWeightingOptions& options);

/// The three cues of one hypothesis (before weighting).
struct KinectCues {
  double colour{0};  ///< Rasmussen et al. 2011's L_appear on the map's labels, in [0, 1]
  double height{0};  ///< neighbours' mean height MAD minus the trail's (m)
  double normal{0};  ///< the same for the normals' vertical component
  /// Cells of each region with colour and with structure {left, trail, right}.
  std::array<int, 3> colour_cells{0, 0, 0}, structure_cells{0, 0, 0};
  /// The share of each region's area the cameras see (cells with colour).
  std::array<double, 3> visible{0, 0, 0};
};

struct KinectTrackerOptions {
  int particles{200};
  /// The region's arc range (m): the pair's ground view.
  double d_min{0.5}, d_max{2.5};
  /// Each neighbour's width as a fraction of the trail's. In (0, 3].
  double neighbour_width_factor{1.0};
  TrailStateLimits limits;
  /// Per-frame random walk (w, kappa, dx, theta) and recovery, as the arc
  /// tracker's.
  Eigen::Vector4d diffusion{0.05, 0.02, 0.06, 0.04};
  double reinit_fraction{0.05};
  /// L_colour = (1 - h) contrast + h homogeneity, as Rasmussen et al. 2011's. In [0, 1].
  double homogeneity_weight{0.2};
  /// The structural likelihood, (height_weight L_height / height_scale_m +
  /// normal_weight L_normal / normal_scale) / (height_weight +
  /// normal_weight): the Kinect paper found the normals the more decisive (Fig. 8).
  /// Weights in [0, 10] (not both 0); scales in (0, 1].
  double height_weight{0.5};
  double normal_weight{1.0};
  double height_scale_m{0.05};
  double normal_scale{0.05};
  /// L = w_a appearance_weight L_colour + w_s structure_weight L_structure,
  /// floored at 0, where (w_a, w_s) come from WeighCues with
  /// automatic_weighting, else (1, 1). Weights in [0, 10], not both 0.
  bool automatic_weighting{true};
  double appearance_weight{1.0};
  double structure_weight{1.0};
  CueWeightingOptions weighting;
  /// Particle weight = L^weight_exponent. In [1, 64].
  double weight_exponent{8.0};
  /// A region needs this many cells for its cue to count. >= 1.
  int min_region_cells{12};
  /// Every region must be seen over this share of its area, or the
  /// hypothesis scores 0 (Rasmussen et al. 2009's minimum visible area). Off by default:
  /// at night 0.6 took one world's run from 26 m to the end of its trail
  /// and another's from the end to 7 m (docs/trackers.md). In [0, 1].
  double min_visible_fraction{0.0};
  /// The estimate is reported as trail when its likelihood reaches this.
  double confidence_threshold{0.15};
  /// k-means over both pictures jointly (the Kinect paper: k = 8 in CIE-Lab).
  TextonOptions textons;
  KinectMapOptions map;
  std::uint64_t seed{1};
  /// Throws std::invalid_argument naming the key (tracker.kinect.*) and the rule.
  void Validate() const;
};

struct KinectEstimate {
  ArcEstimate arc;  ///< the state, its likelihood and whether it is trail
  CueWeights weights;
  KinectCues cues;  ///< the estimate's own cues
};

class KinectTracker {
 public:
  /// The cameras' calibrations, in the order their frames come to Update.
  explicit KinectTracker(std::vector<PinholeCamera> cameras, KinectTrackerOptions options = {});
  /// One frame of every camera (same order) and the odometry's motion since
  /// the previous frame.
  KinectEstimate Update(const std::vector<KinectImage>& frames, const PlanarMotion& motion);
  /// Builds the maps of a set of frames without tracking (for Cues).
  void Prepare(const std::vector<KinectImage>& frames);
  /// The three cues and the weighted likelihood of one hypothesis on the
  /// last prepared frames.
  KinectCues Cues(const TrailState& x) const;
  /// The cues without the minimum-visible-area rule.
  KinectCues RawCues(const TrailState& x) const;
  double Likelihood(const TrailState& x) const;
  const KinectMaps& maps() const { return maps_; }
  const CueWeights& weights() const { return weights_; }
  /// The map's ground cells the cameras see (for Rasmussen et al. 2011's overlap).
  const std::vector<GroundLookup::Point>& ground_cells() const { return ground_cells_; }
  const std::vector<ArcParticle>& particles() const { return particles_; }
  const std::vector<PinholeCamera>& cameras() const { return cameras_; }
  const KinectTrackerOptions& options() const { return options_; }
  void Reset();

 private:
  KinectTrackerOptions options_;
  std::vector<PinholeCamera> cameras_;
  // Per camera and processing pixel: the ray in V scaled to unit camera z
  // (a point at depth z is origin + z ray) and the ground cell its ray meets
  // (-1: none in the map).
  std::vector<std::vector<Eigen::Vector3f>> rays_;
  std::vector<std::vector<int>> ground_cell_;
  std::vector<GroundLookup::Point> ground_cells_;
  Textonizer textonizer_;
  common::Rng rng_;
  KinectMaps maps_;
  CueWeights weights_;
  std::vector<ArcParticle> particles_;
  std::vector<double> particle_weights_;
};

/// The vertical component |n_z| of each point's normal, PCL's k-nearest-
/// neighbour estimate (the Kinect paper: "computed for each 3-D point using the
/// Point Cloud Library with k-nearest neighborhoods (k = 25)"); 0 where PCL
/// finds no normal.
std::vector<float> NormalVerticals(const std::vector<Eigen::Vector3f>& points, int k, int threads);
/// The same for an organised cloud (one camera's pixel grid, row-major,
/// width x height, NaN where a pixel has no point), with PCL's organised
/// nearest-neighbour search; 0 for pixels without a point.
std::vector<float> OrganizedNormalVerticals(const std::vector<Eigen::Vector3f>& grid, int width, int height, int k,
                                            int threads);

/// The same normals found without a search structure: each point's k
/// nearest (in 3-D, ties by pixel index) among the points of the
/// (2 reach + 1)^2 pixels around it, the plane through them by their
/// covariance's smallest eigenvector (PCL's computePointNormal), the
/// covariance summed in pixel order. Where the k nearest of the whole cloud lie
/// within the window, as on the surfaces a depth camera sees they nearly
/// always do, this is PCL's k-nearest-neighbour normal (a test compares);
/// it costs a tenth of PCL's organised search. 0 for pixels without a
/// point or with fewer than 3 neighbours. Deterministic for any threads.
/// With `wanted` (one flag per pixel) only the flagged pixels' normals are
/// found, the others left 0; each is the same as without it.
std::vector<float> WindowNormalVerticals(const std::vector<Eigen::Vector3f>& grid, int width, int height, int k,
                                         int reach, int threads, const std::vector<std::uint8_t>* wanted = nullptr);

}  // namespace trail::tracker
