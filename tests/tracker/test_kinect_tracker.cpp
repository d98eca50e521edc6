// The Kinect tracker on synthetic RGB-D frames: a height field and
// a colour field ray-cast through two calibrated pinhole cameras mounted as
// on the Kinect paper's robot, so the true trail state is known exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <utility>

#include <Eigen/Eigenvalues>

#include "trail/tracker/kinect_tracker.hpp"
#include "../../tracker/src/select_nth.hpp"  // the maps' private selection, tested here

namespace trail::tracker {
namespace {

// The Kinect paper's mounts: 1.2 m up, yawed 30 degrees out, pitched 45 down, a
// 57-degree view at 320x240.
// (The tests' frames are cast at the tracker's processing size, 160x120,
// except where the sampling down from 320x240 is what is tested.)
PinholeCamera Kinect(double yaw_deg, int width = 160) {
  PinholeCamera c;
  c.width = width;
  c.height = width * 3 / 4;
  c.fx = c.fy = 0.5 * c.width / std::tan(0.5 * 57.0 * std::numbers::pi / 180.0);
  c.cx = 0.5 * c.width - 0.5;
  c.cy = 0.5 * c.height - 0.5;
  const double y = yaw_deg * std::numbers::pi / 180.0, p = 45.0 * std::numbers::pi / 180.0;
  const Eigen::Vector3d z(std::cos(p) * std::cos(y), std::cos(p) * std::sin(y), -std::sin(p));
  const Eigen::Vector3d x(std::sin(y), -std::cos(y), 0.0);
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  c.X_VC = Eigen::Isometry3d::Identity();
  c.X_VC.linear() = R;
  c.X_VC.translation() = Eigen::Vector3d(0.35, yaw_deg > 0 ? 0.1 : -0.1, 1.2);
  return c;
}

std::vector<PinholeCamera> Pair() { return {Kinect(30), Kinect(-30)}; }

// Deterministic value noise in [-1, 1] on a `cell` m lattice.
double Hash(long i, long j, std::uint64_t seed) {
  std::uint64_t h = static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint64_t>(j) * 0xC2B2AE3D27D4EB4Full ^ seed;
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 29;
  return static_cast<double>(h >> 11) * 0x1.0p-52 - 1.0;
}
double ValueNoise(double x, double y, double cell, std::uint64_t seed) {
  const double u = x / cell, v = y / cell;
  const long i = static_cast<long>(std::floor(u)), j = static_cast<long>(std::floor(v));
  const double a = u - static_cast<double>(i), b = v - static_cast<double>(j);
  const double sa = a * a * (3 - 2 * a), sb = b * b * (3 - 2 * b);
  return (1 - sa) * ((1 - sb) * Hash(i, j, seed) + sb * Hash(i, j + 1, seed)) +
         sa * ((1 - sb) * Hash(i + 1, j, seed) + sb * Hash(i + 1, j + 1, seed));
}

struct Scene {
  std::function<double(double, double)> height;        // ground height at (x, y), V
  std::function<cv::Vec3b(double, double)> colour;     // BGR at (x, y)
  bool depth{true};                                    // false: no depth anywhere (sunlight)
};

// Both cameras' frames of `scene`: each pixel's ray marched to the height
// field (depth along the optical axis), coloured where it lands.
std::vector<KinectImage> Capture(const std::vector<PinholeCamera>& cameras, const Scene& scene) {
  std::vector<KinectImage> frames;
  for (const PinholeCamera& c : cameras) {
    KinectImage f;
    f.bgr = cv::Mat(c.height, c.width, CV_8UC3, cv::Scalar(0, 0, 0));
    f.depth = cv::Mat(c.height, c.width, CV_32F, cv::Scalar(0));
    const Eigen::Vector3d o = c.X_VC.translation();
    for (int v = 0; v < c.height; ++v)
      for (int u = 0; u < c.width; ++u) {
        const Eigen::Vector3d ray = c.Ray({static_cast<double>(u), static_cast<double>(v)});
        const Eigen::Vector3d r = c.X_VC.linear() * (ray / ray.z());
        auto above = [&](double z) {
          const Eigen::Vector3d p = o + z * r;
          return p.z() - scene.height(p.x(), p.y());
        };
        double lo = 0.3, hi = -1;
        for (double z = 0.3; z <= 5.0; z += 0.02) {
          if (above(z) <= 0) {
            hi = z;
            break;
          }
          lo = z;
        }
        if (hi < 0) continue;  // nothing within 5 m (sky)
        for (int k = 0; k < 20; ++k) {
          const double mid = 0.5 * (lo + hi);
          (above(mid) > 0 ? lo : hi) = mid;
        }
        const Eigen::Vector3d p = o + hi * r;
        f.bgr.at<cv::Vec3b>(v, u) = scene.colour(p.x(), p.y());
        if (scene.depth) f.depth.at<float>(v, u) = static_cast<float>(hi);
      }
    frames.push_back(f);
  }
  return frames;
}

bool OnTrail(const TrailState& x, double px, double py) {
  return std::abs(ToArc(x, {px, py}).lateral) <= 0.5 * x.w;
}

cv::Vec3b Grey(double x, double y) {
  const auto g = static_cast<unsigned char>(120 + 12 * ValueNoise(x, y, 0.05, 7));
  return {g, g, g};
}

// Hypotheses around the truth: shifted, turned, narrowed and widened.
std::vector<TrailState> Around(const TrailState& t) {
  std::vector<TrailState> out;
  for (double d : {-0.6, -0.4, 0.4, 0.6}) out.push_back({t.w, t.kappa, t.dx + d, t.theta});
  for (double d : {-0.35, 0.35}) out.push_back({t.w, t.kappa, t.dx, t.theta + d});
  for (double f : {0.5, 2.0}) out.push_back({t.w * f, t.kappa, t.dx, t.theta});
  return out;
}

const TrailState kTruth{1.2, 0.1, 0.15, -0.05};

TEST(KinectCueWeighting, StructureAtNightAppearanceInSunAndMonotoneBetween) {
  const CueWeightingOptions o;
  // Night: depth everywhere, colour dark. Sun: no depth, colour well exposed.
  EXPECT_DOUBLE_EQ(WeighCues(0.9, 0.02, o).structure, 1.0);
  EXPECT_DOUBLE_EQ(WeighCues(0.0, 0.9, o).appearance, 1.0);
  const CueWeights none = WeighCues(0.0, 0.0, o);
  EXPECT_EQ(none.appearance + none.structure, 0.0);
  // From night to day the depth share falls and the exposed share rises:
  // the structure weight falls all the way.
  double last = 2;
  for (double light = 0; light <= 1.0001; light += 0.05) {
    const CueWeights w = WeighCues(0.9 * (1 - light), 0.02 + 0.9 * light, o);
    EXPECT_NEAR(w.appearance + w.structure, 1.0, 1e-12);
    EXPECT_LE(w.structure, last + 1e-12) << light;
    last = w.structure;
  }
  EXPECT_EQ(last, 0.0);
}

TEST(KinectNormals, APlaneGivesItsNormalWhateverTheThreads) {
  std::vector<Eigen::Vector3f> flat, tilted;
  const double slope = 30.0 * std::numbers::pi / 180.0;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) {
      const auto x = static_cast<float>(0.05 * i), y = static_cast<float>(0.05 * j);
      flat.emplace_back(x, y, 0.0f);
      tilted.emplace_back(x, y, static_cast<float>(std::tan(slope) * x));
    }
  for (float n : NormalVerticals(flat, 25, 2)) EXPECT_NEAR(n, 1.0, 1e-5);
  for (float n : NormalVerticals(tilted, 25, 2)) EXPECT_NEAR(n, std::cos(slope), 1e-4);
  std::vector<Eigen::Vector3f> rough = flat;
  for (size_t i = 0; i < rough.size(); ++i) rough[i].z() = static_cast<float>(0.03 * Hash(static_cast<long>(i), 3, 5));
  EXPECT_EQ(NormalVerticals(rough, 25, 1), NormalVerticals(rough, 25, 2));
}

TEST(KinectNormals, TheWindowSearchGivesPCLsKNearestNormals) {
  // One camera's cloud of a rough scene (bumps of a few centimetres, a
  // raised border: depth edges), organised by pixel.
  const PinholeCamera cam = Kinect(30);
  const Scene scene{[](double x, double y) {
                      return (OnTrail(kTruth, x, y) ? 0.0 : 0.1) + 0.02 * ValueNoise(x, y, 0.06, 13);
                    },
                    Grey};
  const KinectImage frame = Capture({cam}, scene)[0];
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<Eigen::Vector3f> grid(static_cast<size_t>(cam.width * cam.height), Eigen::Vector3f::Constant(nan));
  std::vector<Eigen::Vector3f> points;
  std::vector<size_t> pixel_of;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const float z = frame.depth.at<float>(v, u);
      if (z <= 0) continue;
      const Eigen::Vector3d r = cam.Ray({static_cast<double>(u), static_cast<double>(v)});
      const size_t i = static_cast<size_t>(v) * cam.width + u;
      grid[i] = (cam.X_VC * (r / r.z() * z)).cast<float>();
      points.push_back(grid[i]);
      pixel_of.push_back(i);
    }
  ASSERT_GT(points.size(), 15000u);
  const std::vector<float> pcl = NormalVerticals(points, 25, 2);
  const std::vector<float> window = WindowNormalVerticals(grid, cam.width, cam.height, 25, 4, 2);
  const std::vector<float> organised = OrganizedNormalVerticals(grid, cam.width, cam.height, 25, 2);
  int same = 0, same_organised = 0;
  for (size_t j = 0; j < points.size(); ++j) {
    same += std::abs(window[pixel_of[j]] - pcl[j]) < 1e-3f;
    same_organised += std::abs(organised[pixel_of[j]] - pcl[j]) < 1e-3f;
  }
  const double n = static_cast<double>(points.size());
  EXPECT_GT(same / n, 0.97);
  EXPECT_GT(same_organised / n, 0.97);
  // And the threads do not change it.
  EXPECT_EQ(window, WindowNormalVerticals(grid, cam.width, cam.height, 25, 4, 1));
  // Asked for every third pixel only: those bit for bit, the rest 0.
  std::vector<std::uint8_t> wanted(grid.size(), 0);
  for (size_t i = 0; i < wanted.size(); i += 3) wanted[i] = 1;
  const std::vector<float> some = WindowNormalVerticals(grid, cam.width, cam.height, 25, 4, 2, &wanted);
  ASSERT_EQ(some.size(), window.size());
  int found = 0;
  for (size_t i = 0; i < some.size(); ++i) {
    if (wanted[i]) {
      EXPECT_EQ(some[i], window[i]) << "pixel " << i;
      found += some[i] != 0;
    } else {
      EXPECT_EQ(some[i], 0.0f) << "pixel " << i;
    }
  }
  EXPECT_GT(found, 4000);
}

TEST(KinectMaps, SelectionGivesStdNthElementsValue) {
  // Heights with many ties (a flat stretch, points stacked on one value)
  // and distinct keys, every rank of every length up to 300.
  std::uint64_t state = 7;
  auto next = [&state] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return state >> 33;
  };
  int checked = 0;
  for (int n = 1; n <= 300; n += (n < 40 ? 1 : 13))
    for (int kind = 0; kind < 3; ++kind) {
      std::vector<float> values(static_cast<size_t>(n));
      for (float& v : values)
        v = kind == 0   ? static_cast<float>(next() % 1000) * 1e-3f
            : kind == 1 ? static_cast<float>(next() % 4)  // four values
                        : (next() % 3 == 0 ? 0.0f : static_cast<float>(next() % 100000) * 1e-5f - 0.5f);
      std::vector<std::uint64_t> keys(static_cast<size_t>(n));
      for (size_t i = 0; i < keys.size(); ++i) keys[i] = (next() % 5000) << 32 | i;
      for (int k = 0; k < n; ++k) {
        std::vector<float> a = values, b = values;
        std::nth_element(b.begin(), b.begin() + k, b.end());
        ASSERT_EQ(SelectNth(a.data(), n, k), b[static_cast<size_t>(k)]) << "n " << n << " k " << k << " kind " << kind;
        std::vector<std::uint64_t> c = keys, d = keys;
        std::nth_element(d.begin(), d.begin() + k, d.end());
        ASSERT_EQ(SelectNth(c.data(), n, k), d[static_cast<size_t>(k)]) << "n " << n << " k " << k;
        ++checked;
      }
    }
  EXPECT_GT(checked, 10000);
}

// The window search's normal by its definition: every point of the window
// ranked by (squared distance, pixel), the first k summed in pixel order.
float WindowNormalByDefinition(const std::vector<Eigen::Vector3f>& grid, int width, int height, int k, int reach,
                               int u, int v) {
  const Eigen::Vector3f& p = grid[static_cast<size_t>(v * width + u)];
  std::vector<std::pair<float, int>> all;
  for (int dv = std::max(0, v - reach); dv <= std::min(height - 1, v + reach); ++dv)
    for (int du = std::max(0, u - reach); du <= std::min(width - 1, u + reach); ++du) {
      const int j = dv * width + du;
      if (std::isfinite(grid[static_cast<size_t>(j)].x())) all.emplace_back((grid[static_cast<size_t>(j)] - p).squaredNorm(), j);
    }
  const size_t n = std::min(all.size(), static_cast<size_t>(k));
  if (n < 3) return 0;
  std::sort(all.begin(), all.end());
  std::vector<int> nearest;
  for (size_t c = 0; c < n; ++c) nearest.push_back(all[c].second);
  std::sort(nearest.begin(), nearest.end());
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  Eigen::Matrix3f outer = Eigen::Matrix3f::Zero();
  for (int j : nearest) {
    const Eigen::Vector3f d = grid[static_cast<size_t>(j)] - p;
    sum += d;
    outer.noalias() += d * d.transpose();
  }
  const Eigen::Vector3f mean = sum / static_cast<float>(n);
  const Eigen::Matrix3f cov = outer / static_cast<float>(n) - mean * mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> eig;
  eig.computeDirect(cov);
  return std::abs(eig.eigenvectors()(2, 0));
}

TEST(KinectNormals, TheWindowSearchTakesExactlyTheKNearestOfItsWindow) {
  // A rough cloud with holes (a pixel in seven has no depth, and a band of
  // rows none), so that windows have fewer points than k and central blocks
  // fewer than k.
  const PinholeCamera cam = Kinect(30, 96);
  const Scene scene{[](double x, double y) {
                      return (OnTrail(kTruth, x, y) ? 0.0 : 0.1) + 0.03 * ValueNoise(x, y, 0.05, 7);
                    },
                    Grey};
  const KinectImage frame = Capture({cam}, scene)[0];
  std::vector<Eigen::Vector3f> grid(static_cast<size_t>(cam.width * cam.height),
                                    Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  int points = 0;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const float z = frame.depth.at<float>(v, u);
      if (z <= 0 || (v * cam.width + u) % 7 == 3 || (v >= 30 && v < 33)) continue;
      const Eigen::Vector3d r = cam.Ray({static_cast<double>(u), static_cast<double>(v)});
      grid[static_cast<size_t>(v * cam.width + u)] = (cam.X_VC * (r / r.z() * z)).cast<float>();
      ++points;
    }
  ASSERT_GT(points, 4000);
  for (const auto& [k, reach] : {std::pair{25, 4}, std::pair{3, 1}, std::pair{9, 1}, std::pair{30, 3}, std::pair{81, 4}}) {
    const std::vector<float> window = WindowNormalVerticals(grid, cam.width, cam.height, k, reach, 2);
    int differ = 0, found = 0;
    for (int v = 0; v < cam.height; ++v)
      for (int u = 0; u < cam.width; ++u) {
        const size_t i = static_cast<size_t>(v * cam.width + u);
        if (!std::isfinite(grid[i].x())) continue;
        const float expected = WindowNormalByDefinition(grid, cam.width, cam.height, k, reach, u, v);
        differ += window[i] != expected;  // bit for bit
        found += expected != 0;
      }
    EXPECT_EQ(differ, 0) << "k " << k << ", reach " << reach;
    EXPECT_GT(found, points / 2) << "k " << k << ", reach " << reach;
  }
}

TEST(KinectMaps, PointsLandInTheirCellsAndTheCamerasSeeTheGroundAhead) {
  KinectTracker tracker({Kinect(30, 320), Kinect(-30, 320)});
  const Scene flat{[](double, double) { return 0.0; }, Grey};
  tracker.Prepare(Capture(tracker.cameras(), flat));
  const KinectMaps& m = tracker.maps();
  ASSERT_GT(m.points.size(), 20000u);  // most of the 2 x 160 x 120 pixels
  EXPECT_GT(m.valid_depth_fraction, 0.95);
  for (const Eigen::Vector3f& p : m.points) EXPECT_NEAR(p.z(), 0.0, 1e-3);
  // The pair's ground view: from about half a metre ahead, a wide fan.
  float x_lo = 1e9f, x_hi = -1e9f, y_lo = 1e9f, y_hi = -1e9f;
  for (const GroundLookup::Point& c : tracker.ground_cells()) {
    x_lo = std::min(x_lo, c.x);
    x_hi = std::max(x_hi, c.x);
    y_lo = std::min(y_lo, c.y);
    y_hi = std::max(y_hi, c.y);
  }
  EXPECT_NEAR(x_lo, 0.5, 0.2);
  EXPECT_GT(x_hi, 2.2);
  EXPECT_LT(y_lo, -1.5);
  EXPECT_GT(y_hi, 1.5);
  // Flat and uniform: no structure anywhere.
  for (size_t i = 0; i < m.structure_cells.size(); ++i) {
    EXPECT_LT(m.height_mad[i], 2e-3);
    EXPECT_LT(m.normal_mad[i], 2e-3);
  }
}

TEST(KinectCues, HeightPeaksAtTheTruthOnATrailBetweenRaisedBumpyBorders) {
  // No colour contrast at all; the borders 15 cm up and bumpy.
  const Scene scene{[](double x, double y) {
                      return OnTrail(kTruth, x, y) ? 0.0 : 0.15 + 0.08 * ValueNoise(x, y, 0.15, 11);
                    },
                    Grey};
  KinectTracker tracker(Pair());
  tracker.Prepare(Capture(tracker.cameras(), scene));
  const KinectCues at = tracker.Cues(kTruth);
  EXPECT_GT(at.height, 0.01) << "m of MAD";
  for (const TrailState& off : Around(kTruth))
    EXPECT_LT(tracker.Cues(off).height, at.height) << off.dx << " " << off.theta << " " << off.w;
}

TEST(KinectCues, NormalsPeakAtTheTruthOnASmoothTrailBetweenEqualHeightRoughBorders) {
  // The borders rough at 5 cm but as high as the tread on average.
  const Scene scene{[](double x, double y) { return OnTrail(kTruth, x, y) ? 0.0 : 0.025 * ValueNoise(x, y, 0.06, 13); },
                    Grey};
  KinectTracker tracker(Pair());
  tracker.Prepare(Capture(tracker.cameras(), scene));
  const KinectCues at = tracker.Cues(kTruth);
  EXPECT_GT(at.normal, 0.01);
  for (const TrailState& off : Around(kTruth))
    EXPECT_LT(tracker.Cues(off).normal, at.normal) << off.dx << " " << off.theta << " " << off.w;
}

TEST(KinectCues, StructureIsFlatWhereTheGroundIsAllAlike) {
  const Scene scene{[](double, double) { return 0.0; }, Grey};
  KinectTracker tracker(Pair());
  tracker.Prepare(Capture(tracker.cameras(), scene));
  for (TrailState x : Around(kTruth)) {
    const KinectCues c = tracker.Cues(x);
    EXPECT_NEAR(c.height, 0.0, 1e-3);
    EXPECT_NEAR(c.normal, 0.0, 1e-3);
  }
}

TEST(KinectCues, ColourPeaksAtTheTruthFromTheGroundPlaneWhenSunlightLeavesNoDepth) {
  // The Kinect paper Fig. 5: a bright scene without depth; the labels are put on
  // the ground plane.
  const Scene scene{[](double, double) { return 0.0; },
                    [](double x, double y) {
                      const double n = 10 * ValueNoise(x, y, 0.05, 3);
                      return OnTrail(kTruth, x, y) ? cv::Vec3b(static_cast<unsigned char>(90 + n), static_cast<unsigned char>(130 + n), static_cast<unsigned char>(170 + n))
                                                   : cv::Vec3b(static_cast<unsigned char>(60 + n), static_cast<unsigned char>(150 + n), static_cast<unsigned char>(80 + n));
                    },
                    false};
  KinectTracker tracker(Pair());
  tracker.Prepare(Capture(tracker.cameras(), scene));
  EXPECT_EQ(tracker.maps().valid_depth_fraction, 0.0);
  EXPECT_TRUE(tracker.maps().structure_cells.empty());
  EXPECT_DOUBLE_EQ(tracker.weights().appearance, 1.0);
  const double at = tracker.Likelihood(kTruth);
  EXPECT_GT(at, 0.5);
  for (const TrailState& off : Around(kTruth))
    EXPECT_LT(tracker.Likelihood(off), at) << off.dx << " " << off.theta << " " << off.w;
}

TEST(KinectTracker, FollowsACurvingTrailThroughASequenceWithOdometry) {
  // A trail of curvature 0.15 bending left from the start; the robot drives
  // straight on at 0.2 m a frame, so the trail drifts in the robot's frame:
  // from the robot at (s, 0) the circle (centre (0, 1 / kappa)) lies
  // sqrt(s^2 + 1 / kappa^2) - 1 / kappa to the left, turned atan(kappa s).
  // The odometry says how the robot moved; the tracker must follow.
  const double kappa = 0.15;
  const double step = 0.2;
  KinectTrackerOptions options;
  options.particles = 150;
  KinectTracker tracker(Pair(), options);
  int good = 0;
  TrailState truth;
  for (int frame = 0; frame < 12; ++frame) {
    const double s = frame * step;
    const Eigen::Vector2d centre(0, 1 / kappa);
    auto on_trail = [&](double x, double y) {
      return std::abs((Eigen::Vector2d(s + x, y) - centre).norm() - 1 / kappa) <= 0.6;
    };
    const Scene scene{[&](double x, double y) { return on_trail(x, y) ? 0.0 : 0.025 * ValueNoise(s + x, y, 0.06, 13); },
                      [&](double x, double y) { return Grey(s + x, y); }};
    const PlanarMotion motion = frame == 0 ? PlanarMotion{} : PlanarMotion{step, 0, 0};
    const KinectEstimate e = tracker.Update(Capture(tracker.cameras(), scene), motion);
    truth = TrailState{1.2, kappa, std::hypot(s, 1 / kappa) - 1 / kappa, std::atan(kappa * s)};
    if (frame < 4) continue;  // settling
    EXPECT_TRUE(e.arc.trail) << frame;
    EXPECT_GT(e.weights.structure, 0.4);  // depth nearly everywhere, the grey well exposed: both count
    good += RegionOverlap(tracker.ground_cells(), e.arc.state, truth, options.d_min, options.d_max) > 0.6;
  }
  // The trail moved in the robot's frame: an estimate left where it started
  // would overlap the last frame's truth by far less than 0.6.
  EXPECT_GT(truth.dx, 0.3);
  EXPECT_GT(truth.theta, 0.3);
  EXPECT_LT(RegionOverlap(tracker.ground_cells(), TrailState{1.2, kappa, 0, 0}, truth, options.d_min, options.d_max), 0.3);
  EXPECT_GE(good, 7) << "of 8 frames";
}

TEST(KinectTracker, TheSameFramesGiveTheSameEstimates) {
  const Scene scene{[](double x, double y) { return OnTrail(kTruth, x, y) ? 0.0 : 0.025 * ValueNoise(x, y, 0.06, 13); },
                    Grey};
  const std::vector<KinectImage> frames = Capture(Pair(), scene);
  KinectTracker a(Pair()), b(Pair());
  for (int i = 0; i < 3; ++i) {
    const KinectEstimate ea = a.Update(frames, {0.1, 0, 0}), eb = b.Update(frames, {0.1, 0, 0});
    EXPECT_EQ(ea.arc.state.w, eb.arc.state.w);
    EXPECT_EQ(ea.arc.state.dx, eb.arc.state.dx);
    EXPECT_EQ(ea.arc.likelihood, eb.arc.likelihood);
  }
}

TEST(KinectTracker, BadOptionsAndFramesAreNamed) {
  KinectTrackerOptions o;
  o.map.cell_m = 0;
  try {
    KinectTracker t(Pair(), o);
    FAIL() << "accepted cell_m 0";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("map.cell_m = "), std::string::npos) << e.what();
  }
  o = {};
  o.textons.k = 1;
  EXPECT_THROW(KinectTracker(Pair(), o), std::invalid_argument);
  KinectTracker t(Pair());
  EXPECT_THROW(t.Prepare({KinectImage{}}), std::invalid_argument);
}

}  // namespace
}  // namespace trail::tracker
