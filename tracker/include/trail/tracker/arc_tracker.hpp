#pragma once
/// The arc tracker on a downward fisheye (III): particles over the
/// trail state X = (w, kappa, dx, theta) and a discrete cue (LAB / AB / L,
/// the characteristic histogrammed, as Rasmussen et al. 2011 describes after its ref.
/// [14]), predicted by odometry, weighed by the appearance likelihood of the
/// arc region and its neighbours projected into the image through the
/// camera's calibration.
///
/// The image is searched where the calibrated rays meet the ground plane:
/// every processing pixel's ray is intersected once with z = 0 in vehicle
/// coordinates (only the forward half, as Rasmussen et al. 2011 does for efficiency;
/// rays through the robot's own body masked), and a hypothesis' regions are
/// the pixels whose ground points fall in its arc.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>
#include <opencv2/core.hpp>

#include "trail/tracker/fisheye_model.hpp"
#include "trail/common/random.hpp"
#include "trail/tracker/stereo_structure.hpp"
#include "trail/tracker/textons.hpp"
#include "trail/tracker/trail_state.hpp"
#include "trail/tracker/triangle_planner.hpp"

namespace trail::tracker {

class BucketedPoints;  // the ground points bucketed for the likelihood (private)

struct GroundLookupOptions {
  /// Ground points farther than this from the vehicle origin are not
  /// searched (m). In (0, 100].
  double max_range_m{10.0};
  /// Only rays pointing forward (+x of the vehicle; Rasmussen et al. 2011: "we currently
  /// only search in the forward half of each omnidirectional image").
  bool forward_half_only{true};
  /// The robot's body (chassis, wheels) as a box in vehicle coordinates
  /// (m): rays that meet it before the ground are masked (Rasmussen et al. 2011 mask
  /// "the robot chassis, sensor mast"). The RMP 400 with its wheels.
  Eigen::Vector3d body_min{-0.56, -0.42, 0.0}, body_max{0.56, 0.42, 0.6};
  void Validate() const;
};

/// The ground point seen through each pixel of a processing image (the
/// camera image scaled to `processing`), flat ground z = 0 assumed.
class GroundLookup {
 public:
  struct Point {
    float x, y;  ///< on the ground, vehicle frame (m)
    int pixel;   ///< row-major index in the processing image
  };
  GroundLookup() = default;
  GroundLookup(const FisheyeModel& camera, cv::Size processing, const GroundLookupOptions& options);
  const std::vector<Point>& points() const { return points_; }
  cv::Size size() const { return size_; }

 private:
  std::vector<Point> points_;
  cv::Size size_;
};

struct ArcTrackerOptions {
  int particles{200};
  /// The region's arc range (m; Rasmussen et al. 2011's defaults 0.5-6, 2 for its Table I).
  double d_min{0.5}, d_max{6.0};
  /// Width of each neighbouring region as a fraction of the trail's (seed
  /// 000: neighbours as wide as the trail). In (0, 3].
  double neighbour_width_factor{1.0};
  TrailStateLimits limits;
  /// Per-frame random walk added to the odometry prediction: standard
  /// deviations of w (m), kappa (1/m), dx (m), theta (rad).
  Eigen::Vector4d diffusion{0.05, 0.02, 0.06, 0.04};
  /// Chance per frame that a particle's cue changes to another.
  double cue_switch_probability{0.1};
  /// Fraction of particles redrawn from the limits each frame (recovery).
  double reinit_fraction{0.05};
  /// L_appear = (1 - h) contrast + h homogeneity, contrast the mean chi^2
  /// distance to the neighbours, homogeneity 1 - the region's label entropy
  /// over log(labels) (Rasmussen et al. 2011, III: "a weighted combination of contrast
  /// ... and homogeneity"; Rasmussen et al. 2009 found homogeneity biases toward small
  /// regions, hence a small weight). In [0, 1].
  double homogeneity_weight{0.2};
  /// Particle weight = L^weight_exponent. In [1, 64].
  double weight_exponent{8.0};
  /// A region or neighbour needs this many ground pixels to count. >= 1.
  int min_region_pixels{40};
  /// The estimate is reported as trail when its likelihood reaches this.
  double confidence_threshold{0.15};
  cv::Size processing_size{160, 120};
  /// The likelihood as Rasmussen et al. 2011 combines its cues (IV: "a linear
  /// combination of its appearance and structure likelihood"):
  /// appearance_weight L_appear + structure_weight L_structure / structure_scale_m,
  /// floored at 0. Structure needs the right lens (Update with both
  /// pictures); weight 0 leaves it out (the live robot's setting: Rasmussen et al. 2011
  /// could not run both at 8 Hz). Weights in [0, 10]; scale in (0, 1] m.
  /// The paper gives no scale. Its appearance term is at most 1 (a tread
  /// unlike both flanks); its height snakes sum the steps at both edges,
  /// about 2 x 0.25 m for a tread between knee-high grass or bushes, so
  /// 0.5 m puts the two cues on the same footing, as a linear combination
  /// of two likelihoods the authors weighed alike would. (At 0.1 m the
  /// structure term ruled wherever the flanks stood tall, and the
  /// combination in a mixed wood fell below either cue alone; docs/validation.md.)
  double appearance_weight{1.0};
  double structure_weight{0.0};
  double structure_scale_m{0.5};
  /// Lidar obstacles in the likelihood (Rasmussen et al. 2009, III: hypotheses "that
  /// stray into obstacle regions" are penalised; it draws each hit as a
  /// circle in the image): each hit is a disc of obstacle_radius_m on the
  /// ground, and a hypothesis loses lidar_weight times the fraction of its
  /// trail region's pixels the discs cover. 0 by default, as on Rasmussen et al. 2011's
  /// robot, where "only ladar-detected obstacles are used to modify the
  /// default trail centerline-following behavior" (the planner's).
  /// Weight in [0, 10], radius in [0.01, 2].
  double lidar_weight{0.0};
  double obstacle_radius_m{0.15};
  TextonOptions textons;
  GroundLookupOptions ground;
  StereoOptions stereo;
  StructureOptions structure;
  std::uint64_t seed{1};
  /// Throws std::invalid_argument naming the key (tracker.arc.*) and the rule.
  void Validate() const;
};

struct ArcEstimate {
  TrailState state;
  Cue cue{Cue::kLab};
  double likelihood{0};
  bool trail{false};
};

/// Label histograms of a hypothesis' three regions on labelled ground
/// points; counts per region. Returns {left, trail, right} pixel counts.
std::array<int, 3> ArcHistograms(const TrailState& x, double d_min, double d_max, double neighbour_width,
                                 const std::vector<GroundLookup::Point>& points, const std::uint8_t* labels,
                                 int label_count, int* left, int* trail, int* right,
                                 const std::uint8_t* flags = nullptr, int* flagged_in_trail = nullptr);

/// Rasmussen et al. 2011's L_appear from the three histograms: (1 - h) (chi2(H, H_L) +
/// chi2(H, H_R)) / 2 + h (1 - entropy(H) / log(bins)); 0 when a region has
/// fewer than min_pixels.
double ArcAppearance(const int* left, const int* trail, const int* right, int label_count,
                     const std::array<int, 3>& pixels, double homogeneity_weight, int min_pixels);

/// Rasmussen et al. 2011's overlap of two hypotheses' trail regions as the camera sees
/// them, A(R1 n R2)^2 / (A(R1) A(R2)), the areas counted in ground pixels
/// of `ground` (Rasmussen et al. 2011 compare the estimate with the ground truth's state
/// reprojected over the same [d_min, d_max]). 0 when either is empty.
double RegionOverlap(const GroundLookup& ground, const TrailState& a, const TrailState& b, double d_min, double d_max);
/// The same over any set of ground points (e.g. a map's cells).
double RegionOverlap(const std::vector<GroundLookup::Point>& points, const TrailState& a, const TrailState& b,
                     double d_min, double d_max);

/// Rasmussen et al. 2011's planner (after its ref. [14]) for the arc estimate: pure
/// pursuit of the estimated centreline's point `lookahead_m` along it, at
/// the cruise speed scaled down with confidence as the triangle planner
/// does, a stop when no trail is reported. Lidar obstacles (vehicle frame)
/// inside the trail region: the aim moves to the side with room for the
/// robot; one nearer than stop_distance_m with no such room stops it, and
/// so does any obstacle nearer than that within the robot's half width plus
/// clearance of the arc it is about to drive.
Command PlanAlongArc(const ArcEstimate& estimate, const PlannerOptions& options, double confidence_threshold,
                     const std::vector<Eigen::Vector2d>& obstacles = {});

/// A hypothesis of the arc trackers' particle filters: a trail state and
/// the cue it is weighed with.
struct ArcParticle {
  TrailState state;
  Cue cue{Cue::kLab};
};

/// How the particles move from frame to frame (the ArcTrackerOptions of the
/// same names); `cues` is how many of the cues the particles draw from.
struct ArcDynamics {
  int particles{200};
  TrailStateLimits limits;
  Eigen::Vector4d diffusion{0.05, 0.02, 0.06, 0.04};
  double cue_switch_probability{0.1};
  double reinit_fraction{0.05};
  int cues{kCueCount};
};

/// Rasmussen et al. 2011's particle prior, one frame: with no particles yet (or no
/// weights for them), `dynamics.particles` drawn uniformly within the
/// limits; otherwise systematic resampling by `weights`, each survivor
/// predicted by the odometry's motion (Predict), a Gaussian random walk,
/// clamped to the limits, its cue changed now and then, and a fraction
/// redrawn from the limits (recovery).
void AdvanceParticles(std::vector<ArcParticle>& particles, const std::vector<double>& weights,
                      const PlanarMotion& motion, const ArcDynamics& dynamics, common::Rng& rng);

class ArcTracker {
 public:
  using Particle = ArcParticle;
  ArcTracker(const FisheyeModel& camera, ArcTrackerOptions options = {});
  /// With the right lens of the stereo pair too (for the structure cue).
  ArcTracker(const FisheyeModel& left, const FisheyeModel& right, ArcTrackerOptions options = {});
  /// One frame: `bgr` the camera's image (any size; scaled to the processing
  /// size), `motion` the odometry's motion since the previous frame.
  ArcEstimate Update(const cv::Mat& bgr, const PlanarMotion& motion);
  /// The same with the right lens' picture of the same moment: stereo
  /// heights for the structure cue (when its weight is above 0).
  ArcEstimate Update(const cv::Mat& left_bgr, const cv::Mat& right_bgr, const PlanarMotion& motion);
  /// The likelihood of one hypothesis on the last frame given to Update
  /// (or to Prepare).
  double Likelihood(const TrailState& x, Cue cue) const;
  /// Labels a frame (and with a right picture, computes its heights)
  /// without tracking (for Likelihood).
  void Prepare(const cv::Mat& bgr, const cv::Mat& right_bgr = cv::Mat());
  /// The last frame's stereo heights (empty without the structure cue).
  const HeightMap& heights() const { return heights_; }
  /// Lidar obstacles (x, y in the vehicle frame of the next frame given to
  /// Update) for the lidar penalty, until replaced.
  void SetObstacles(const std::vector<Eigen::Vector2d>& obstacles);
  void Reset();
  const std::vector<Particle>& particles() const { return particles_; }
  const GroundLookup& ground() const { return ground_; }
  const ArcTrackerOptions& options() const { return options_; }

 private:
  ArcTrackerOptions options_;
  GroundLookup ground_;
  std::shared_ptr<const BucketedPoints> buckets_;
  std::unique_ptr<StereoRig> stereo_;
  HeightMap heights_;
  // Per ground point, 1 where an obstacle's disc covers it.
  std::vector<std::uint8_t> obstacle_flags_;
  bool any_obstacle_{false};
  std::vector<std::uint8_t> unlabelled_;  // all 0, one per ground point
  Textonizer textonizer_;
  common::Rng rng_;
  // Per cue, the label of each ground point (in ground_.points() order).
  std::array<std::vector<std::uint8_t>, kCueCount> labels_;
  std::vector<Particle> particles_;
  std::vector<double> weights_;
};

}  // namespace trail::tracker
