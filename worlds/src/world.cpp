#include "trail/common/angles.hpp"
#include "trail/worlds/world.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <sstream>
#include <tuple>
#include <stdexcept>

#include "trail/common/random.hpp"
#include "trail/common/validation.hpp"

namespace trail::worlds {
namespace {

using common::kPi;

// The rules of WorldSpec, keys relative to it (the scenario puts "world."
// in front).
void Require(bool ok, const std::string& key, double value, const std::string& rule) {
  common::Require(ok, key, value, "must be " + rule);
}

bool In(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

// A smooth, bounded random function of one variable: a normalised sum of
// sinusoids with wavelengths spread around `wavelength`. Values in [-1, 1].
class SmoothProcess {
 public:
  SmoothProcess(common::Rng& rng, double wavelength) {
    for (auto& term : terms_) {
      const double lambda = wavelength * std::exp2(rng.Uniform(-1.0, 1.0));
      term = {2.0 * kPi / lambda, rng.Uniform(0.0, 2.0 * kPi), rng.Uniform(0.5, 1.0)};
      norm_ += term.amplitude;
    }
  }
  double operator()(double t) const {
    double v = 0;
    for (const auto& term : terms_) v += term.amplitude * std::sin(term.omega * t + term.phase);
    return v / norm_;
  }

 private:
  struct Term {
    double omega, phase, amplitude;
  };
  Term terms_[4];
  double norm_{0};
};

// Value noise on an integer lattice, hashed from the seed: smooth, in [-1, 1].
double LatticeValue(std::uint64_t seed, std::int64_t ix, std::int64_t iy) {
  std::uint64_t h = seed ^ (static_cast<std::uint64_t>(ix) * 0x9e3779b97f4a7c15ull) ^
                    (static_cast<std::uint64_t>(iy) * 0xc2b2ae3d27d4eb4full);
  h = (h ^ (h >> 31)) * 0xbf58476d1ce4e5b9ull;
  h = (h ^ (h >> 29)) * 0x94d049bb133111ebull;
  h ^= h >> 32;
  return static_cast<double>(h & 0xffffffull) / static_cast<double>(0xffffff) * 2.0 - 1.0;
}

double ValueNoise(std::uint64_t seed, double x, double y) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  const double tx = x - fx, ty = y - fy;
  // Quintic fade keeps slopes continuous across lattice cells.
  const double ux = tx * tx * tx * (tx * (tx * 6 - 15) + 10);
  const double uy = ty * ty * ty * (ty * (ty * 6 - 15) + 10);
  const double a = LatticeValue(seed, ix, iy), b = LatticeValue(seed, ix + 1, iy);
  const double c = LatticeValue(seed, ix, iy + 1), d = LatticeValue(seed, ix + 1, iy + 1);
  return (a + (b - a) * ux) * (1 - uy) + (c + (d - c) * ux) * uy;
}

// Fractal sum of `octaves` value-noise layers, normalised to about [-1, 1].
double Fbm(std::uint64_t seed, double x, double y, int octaves) {
  double sum = 0, amp = 1, norm = 0, freq = 1;
  for (int o = 0; o < octaves; ++o) {
    sum += amp * ValueNoise(seed + static_cast<std::uint64_t>(o) * 7919u, x * freq, y * freq);
    norm += amp;
    amp *= 0.5;
    freq *= 2.03;
  }
  return sum / norm;
}


template <class E, size_t N>
std::optional<E> ParseName(std::string_view name, const E (&values)[N]) {
  for (E v : values)
    if (Name(v) == name) return v;
  return std::nullopt;
}

constexpr SectionType kSectionTypes[] = {SectionType::kField, SectionType::kMixed, SectionType::kForest,
                                         SectionType::kCampus, SectionType::kPark};
constexpr Material kMaterials[] = {Material::kDirt, Material::kGravel, Material::kAsphalt,
                                   Material::kLeafLitter, Material::kSnow, Material::kSand};
constexpr Season kSeasons[] = {Season::kSummer, Season::kWinter, Season::kSpring};

// A stretch of arc length [s0, s1] forced straight (the bridge), with
// `ramp` metres outside it over which the curvature fades out.
struct StraightZone {
  double s0, s1, ramp;
  double Weight(double s) const {
    if (s >= s0 && s <= s1) return 1.0;
    const double d = s < s0 ? s0 - s : s - s1;
    const double u = std::clamp(1.0 - d / ramp, 0.0, 1.0);
    return u * u * (3 - 2 * u);
  }
};

// Sharp turns around a tree: where they begin, spaced at least 30 m apart,
// clear of the start, the end and any straight zone.
std::vector<SharpTurn> PlanSharpTurns(const TrailSpec& spec, const std::vector<StraightZone>& zones, common::Rng& rng) {
  std::vector<SharpTurn> turns;
  if (spec.sharp_turns_per_km <= 0) return turns;
  const double arc = spec.sharp_turn_radius_m * spec.sharp_turn_angle_deg * kPi / 180.0;
  const double mean_gap = 1000.0 / spec.sharp_turns_per_km;
  for (double s = spec.straight_start_m + 25 + mean_gap * rng.Uniform(); s + arc < spec.length_m - 25;
       s += arc + std::max(30.0, 2 * mean_gap * rng.Uniform())) {
    const double sign = rng.Uniform() < 0.5 ? -1.0 : 1.0;
    bool clear = true;
    for (const auto& z : zones) clear = clear && (s + arc < z.s0 - z.ramp - 5 || s > z.s1 + z.ramp + 5);
    if (!clear) continue;
    SharpTurn t;
    t.s_begin = s;
    t.s_end = s + arc;
    t.curvature = sign / spec.sharp_turn_radius_m;
    turns.push_back(t);
  }
  return turns;
}

Trail MakeTrail(const TrailSpec& spec, common::Rng& rng, const std::vector<StraightZone>& zones,
                const std::vector<SharpTurn>& turns) {
  const SmoothProcess curvature(rng, spec.curvature_wavelength_m);
  const SmoothProcess width(rng, spec.width_wavelength_m);
  const int n = static_cast<int>(std::ceil(spec.length_m / spec.sample_spacing_m)) + 1;
  const double ds = spec.length_m / (n - 1);
  std::vector<Eigen::Vector2d> points(static_cast<size_t>(n));
  std::vector<double> widths(static_cast<size_t>(n));
  const double half_range = 0.5 * (spec.width_max_m - spec.width_min_m);
  double heading = 0;
  Eigen::Vector2d p(0, 0);
  for (int i = 0; i < n; ++i) {
    const double s = i * ds;
    points[i] = p;
    // The width wanders around its mean and stays in [min, max].
    widths[i] = std::clamp(spec.width_mean_m + half_range * width(s), spec.width_min_m,
                           spec.width_max_m);
    // Curvature ramps in smoothly after the straight start (10 m blend), so
    // the robot begins on a straight trail.
    const double ramp = std::clamp((s - spec.straight_start_m) / 10.0, 0.0, 1.0);
    double kappa = spec.curvature_max_per_m * curvature(s) * ramp * ramp * (3 - 2 * ramp);
    for (const auto& z : zones) kappa *= 1.0 - z.Weight(s);
    // A sharp turn's curvature takes over within 1 m of its ends.
    for (const auto& t : turns) {
      const double d = std::max(t.s_begin - s, s - t.s_end);
      const double w = std::clamp(0.5 - d, 0.0, 1.0);
      if (w > 0) kappa = (1 - w) * kappa + w * t.curvature;
    }
    // Midpoint integration of the heading keeps the spacing exact.
    const double mid = heading + 0.5 * kappa * ds;
    p += ds * Eigen::Vector2d(std::cos(mid), std::sin(mid));
    heading += kappa * ds;
  }
  // Each border wanders about its nominal line: value noise along s, one
  // stream per side.
  std::vector<double> ragged_left(static_cast<size_t>(n)), ragged_right(static_cast<size_t>(n));
  const std::uint64_t left_seed = rng.Bits(), right_seed = rng.Bits();
  for (int i = 0; i < n; ++i) {
    const double u = i * ds / spec.border_ragged_wavelength_m;
    ragged_left[i] = spec.border_raggedness_m * Fbm(left_seed, u, 0.5, 3);
    ragged_right[i] = spec.border_raggedness_m * Fbm(right_seed, u, 0.5, 3);
  }
  return Trail(std::move(points), std::move(widths), ds, std::move(ragged_left), std::move(ragged_right));
}

// Per heightfield vertex: signed distance to the (ragged) trail border,
// negative on the tread, and the arc length of the nearest centreline point;
// by splatting every segment into the vertices within radius_m of it.
World::TrailField FieldOf(const Heightfield& hf, const Trail& trail, double radius_m) {
  const int nx = hf.nx(), ny = hf.ny();
  const size_t n = static_cast<size_t>(nx) * ny;
  World::TrailField field;
  field.edge_distance_m.assign(n, static_cast<float>(radius_m));
  field.s_m.assign(n, -1.0f);
  field.lateral_m.assign(n, static_cast<float>(radius_m));
  field.beyond_end_m.assign(n, -1.0f);
  std::vector<double> best(n, radius_m * radius_m);
  const auto& pts = trail.points();
  const double cell = hf.cell();
  const Eigen::Vector2d origin = hf.origin();
  const size_t last = pts.size() - 2;
  for (size_t k = 0; k <= last; ++k) {
    const Eigen::Vector2d a = pts[k], d = pts[k + 1] - a;
    const double len2 = d.squaredNorm();
    const Eigen::Vector2d lo = a.cwiseMin(pts[k + 1]).array() - radius_m;
    const Eigen::Vector2d hi = a.cwiseMax(pts[k + 1]).array() + radius_m;
    const int i0 = std::max(0, static_cast<int>(std::floor((lo.x() - origin.x()) / cell)));
    const int i1 = std::min(nx - 1, static_cast<int>(std::ceil((hi.x() - origin.x()) / cell)));
    const int j0 = std::max(0, static_cast<int>(std::floor((lo.y() - origin.y()) / cell)));
    const int j1 = std::min(ny - 1, static_cast<int>(std::ceil((hi.y() - origin.y()) / cell)));
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        const Eigen::Vector2d p(origin.x() + i * cell, origin.y() + j * cell);
        const double t_raw = (p - a).dot(d) / len2;
        const double t = std::clamp(t_raw, 0.0, 1.0);
        const double dist2 = (a + t * d - p).squaredNorm();
        const size_t idx = static_cast<size_t>(j) * nx + i;
        if (dist2 >= best[idx]) continue;
        best[idx] = dist2;
        const double s = (static_cast<double>(k) + t) * trail.spacing();
        // Distance from the centreline, and how far the point lies beyond an
        // end of the trail (square ends, as IsOnTrail).
        const double seg_len = std::sqrt(len2);
        const double cross = d.x() * (p - a).y() - d.y() * (p - a).x();
        double lateral = std::sqrt(dist2);
        double beyond = -std::numeric_limits<double>::infinity();
        if ((k == 0 && t_raw < 0) || (k == last && t_raw > 1)) {
          lateral = std::abs(cross) / seg_len;
          beyond = (t_raw < 0 ? -t_raw : t_raw - 1) * seg_len;
        }
        const auto [left, right] = trail.EdgesAt(s);
        const double edge = std::max(lateral - (cross >= 0 ? left : right), beyond);
        field.edge_distance_m[idx] = static_cast<float>(std::min(edge, radius_m));
        field.s_m[idx] = static_cast<float>(s);
        field.lateral_m[idx] = static_cast<float>(cross >= 0 ? lateral : -lateral);
        field.beyond_end_m[idx] = static_cast<float>(std::max(beyond, -1.0));
      }
    }
  }
  return field;
}

// Terrain features that follow the trail: the along-trail grade limit, crests
// across the trail, a wandering side slope and ditches beside it.
void ShapeAlongTrail(const TerrainSpec& spec, const Trail& trail, std::uint64_t seed, Heightfield& hf) {
  // Scale the undulations about their mean until the steepest 4 m stretch of
  // the trail is within max_grade.
  double steepest = 0;
  for (double s = 0; s + 4 <= trail.length(); s += 1) {
    const Eigen::Vector2d a = trail.PointAt(s), b = trail.PointAt(s + 4);
    steepest = std::max(steepest, std::abs(hf.HeightAt(b.x(), b.y()) - hf.HeightAt(a.x(), a.y())) / 4.0);
  }
  // Crests add up to pi * height / length of grade: leave them room.
  const double crest_grade = spec.crests_per_km > 0 ? std::numbers::pi * spec.crest_height_m / spec.crest_length_m : 0;
  const double budget = std::max(0.2 * spec.max_grade, spec.max_grade - crest_grade);
  if (steepest > budget) {
    const double mean = 0.5 * (hf.min_height() + hf.max_height());
    const float scale = static_cast<float>(budget / steepest);
    for (int j = 0; j < hf.ny(); ++j)
      for (int i = 0; i < hf.nx(); ++i) hf.at(i, j) = static_cast<float>(mean + (hf.at(i, j) - mean) * scale);
  }
  common::Rng rng(seed);
  // Crest positions: spaced crest_length_m at least, Poisson-like in between.
  std::vector<std::pair<double, double>> crests;  // (s, height)
  if (spec.crests_per_km > 0 && spec.crest_height_m > 0) {
    const double mean_gap = 1000.0 / spec.crests_per_km;
    for (double s = 15 + mean_gap * rng.Uniform(); s < trail.length() - 5;
         s += spec.crest_length_m + (mean_gap - spec.crest_length_m) * 2 * rng.Uniform())
      crests.emplace_back(s, spec.crest_height_m * rng.Uniform(0.5, 1.0));
  }
  const SmoothProcess side(rng, 60.0);
  const SmoothProcess ditch(rng, 80.0);
  // The side slope and ditch fade in after the start, like the curvature.
  constexpr double kReach = 12.0;  // m from the centreline that these reach
  const World::TrailField field = FieldOf(hf, trail, kReach);
  const double ditch_threshold = 1.0 - 2.0 * spec.dropoff_fraction;  // of a process in [-1, 1]
  for (int j = 0; j < hf.ny(); ++j) {
    for (int i = 0; i < hf.nx(); ++i) {
      const size_t idx = static_cast<size_t>(j) * hf.nx() + i;
      const double s = field.s_m[idx];
      if (s < 0) continue;
      const double lateral = field.lateral_m[idx];
      // Everything fades out towards kReach (from the centreline, or from an
      // end of the trail) so the far terrain is untouched.
      const double beyond = std::max(0.0, static_cast<double>(field.beyond_end_m[idx]));
      const double fade = std::clamp((kReach - std::hypot(lateral, beyond)) / 4.0, 0.0, 1.0);
      const double ramp = std::clamp((s - 10.0) / 10.0, 0.0, 1.0);
      double dz = 0;
      for (const auto& [sc, height] : crests) {
        const double u = (s - sc) / spec.crest_length_m;
        if (std::abs(u) < 0.5) dz += height * 0.5 * (1 + std::cos(2 * std::numbers::pi * u));
      }
      // Cross grade, + raising the left side.
      dz += ramp * spec.side_slope_max * side(s) * std::clamp(lateral, -kReach + 4, kReach - 4);
      // Ditch on the right where the ditch process is high.
      const double presence = std::clamp((ditch(s) - ditch_threshold) / 0.1, 0.0, 1.0) * ramp;
      if (presence > 0 && lateral < -spec.dropoff_offset_m) {
        const double into = -lateral - spec.dropoff_offset_m;  // m into the ditch
        const double wall = 0.3;  // m over which its sides fall
        const double u = std::clamp(std::min(into, spec.dropoff_width_m - into) / wall, 0.0, 1.0);
        dz -= presence * spec.dropoff_depth_m * u * u * (3 - 2 * u);
      }
      hf.at(i, j) += static_cast<float>(fade * dz);
    }
  }
}

// Sections from the spec, or a random sequence of field, mixed and forest.
std::vector<SectionRun> MakeSections(const WorldSpec& spec, double length, common::Rng& rng) {
  std::vector<SectionRun> runs;
  double s = 0;
  if (!spec.sections.empty()) {
    for (size_t i = 0; i < spec.sections.size() && s < length; ++i) {
      const SectionSpec& sec = spec.sections[i];
      const double end = i + 1 == spec.sections.size() ? length : std::min(length, s + sec.length_m);
      runs.push_back({s, end, sec.type, sec.material.value_or(DefaultMaterial(sec.type, spec.season)),
                      sec.width_m ? *sec.width_m / spec.trail.width_mean_m : 1.0});
      s = end;
    }
    return runs;
  }
  const SectionType kinds[] = {SectionType::kField, SectionType::kMixed, SectionType::kForest};
  int previous = -1;
  while (s < length) {
    // A different kind from the previous section, of length 0.5-1.5 x mean.
    int kind = static_cast<int>(rng.Uniform() * 3);
    if (kind == previous) kind = (kind + 1 + static_cast<int>(rng.Uniform() * 2)) % 3;
    previous = kind;
    const double end = std::min(length, s + spec.section_length_mean_m * rng.Uniform(0.5, 1.5));
    const SectionType type = kinds[kind];
    runs.push_back({s, end, type, DefaultMaterial(type, spec.season)});
    s = end;
  }
  return runs;
}

// The gully the bridge spans: up to `depth` below the straight line between
// the deck's ends, zero at the ends, fading out 6-25 m to either side.
void CutGully(const Trail& trail, const Bridge& bridge, double depth, Heightfield& hf) {
  if (depth <= 0) return;
  const Eigen::Vector2d p0 = trail.PointAt(bridge.s_begin), p1 = trail.PointAt(bridge.s_end);
  const double length = (p1 - p0).norm();
  const Eigen::Vector2d d = (p1 - p0) / length;
  constexpr double kFull = 6.0, kReach = 25.0;
  const Eigen::Vector2d lo = p0.cwiseMin(p1).array() - kReach, hi = p0.cwiseMax(p1).array() + kReach;
  const int i0 = std::max(0, static_cast<int>((lo.x() - hf.origin().x()) / hf.cell()));
  const int i1 = std::min(hf.nx() - 1, static_cast<int>((hi.x() - hf.origin().x()) / hf.cell()) + 1);
  const int j0 = std::max(0, static_cast<int>((lo.y() - hf.origin().y()) / hf.cell()));
  const int j1 = std::min(hf.ny() - 1, static_cast<int>((hi.y() - hf.origin().y()) / hf.cell()) + 1);
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const Eigen::Vector3d v = hf.Vertex(i, j);
      const Eigen::Vector2d r = v.head<2>() - p0;
      const double u = r.dot(d) / length;
      const double lateral = std::abs(d.x() * r.y() - d.y() * r.x());
      if (u <= 0 || u >= 1 || lateral >= kReach) continue;
      const double bump = std::pow(std::sin(kPi * u), 0.6);
      const double f = std::clamp((kReach - lateral) / (kReach - kFull), 0.0, 1.0);
      const double fade = f * f * (3 - 2 * f);
      const double floor = bridge.deck_z_begin + u * (bridge.deck_z_end - bridge.deck_z_begin) - depth * bump;
      hf.at(i, j) -= static_cast<float>(fade * std::max(0.0, v.z() - floor));
    }
}

Heightfield MakeTerrain(const TerrainSpec& spec, const Trail& trail, std::uint64_t seed) {
  Eigen::Vector2d lo = trail.points().front(), hi = lo;
  for (const auto& p : trail.points()) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  lo.array() -= spec.margin_m;
  hi.array() += spec.margin_m;
  const double cell = spec.cell_size_m;
  const int nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / cell)) + 1;
  const int ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / cell)) + 1;
  Heightfield hf(lo, cell, nx, ny);
  const std::uint64_t long_seed = common::StreamSeed(seed, "undulation");
  const std::uint64_t rough_seed = common::StreamSeed(seed, "roughness");
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const double x = lo.x() + i * cell, y = lo.y() + j * cell;
      const double big = Fbm(long_seed, x / spec.undulation_wavelength_m,
                             y / spec.undulation_wavelength_m, 3);
      const double fine = Fbm(rough_seed, x / spec.roughness_wavelength_m,
                              y / spec.roughness_wavelength_m, 2);
      hf.at(i, j) = static_cast<float>(spec.undulation_amplitude_m * big +
                                       spec.roughness_amplitude_m * fine);
    }
  }
  return hf;
}

}  // namespace

std::string_view Name(SectionType type) {
  switch (type) {
    case SectionType::kField: return "field";
    case SectionType::kMixed: return "mixed";
    case SectionType::kForest: return "forest";
    case SectionType::kCampus: return "campus";
    case SectionType::kPark: return "park";
  }
  return "?";
}

std::string_view Name(Material material) {
  switch (material) {
    case Material::kDirt: return "dirt";
    case Material::kGravel: return "gravel";
    case Material::kAsphalt: return "asphalt";
    case Material::kLeafLitter: return "leaf_litter";
    case Material::kSnow: return "snow";
    case Material::kSand: return "sand";
  }
  return "?";
}

std::string_view Name(Season season) {
  switch (season) {
    case Season::kSummer: return "summer";
    case Season::kWinter: return "winter";
    case Season::kSpring: return "spring";
  }
  return "?";
}

std::optional<SectionType> ParseSectionType(std::string_view name) { return ParseName(name, kSectionTypes); }
std::optional<Material> ParseMaterial(std::string_view name) { return ParseName(name, kMaterials); }
std::optional<Season> ParseSeason(std::string_view name) { return ParseName(name, kSeasons); }

namespace {
template <class E, size_t N>
std::string JoinNames(const E (&values)[N]) {
  std::string out;
  for (E v : values) out += (out.empty() ? "" : ", ") + std::string(Name(v));
  return out;
}
}  // namespace

template <>
std::string AllowedNames<SectionType>() { return JoinNames(kSectionTypes); }
template <>
std::string AllowedNames<Material>() { return JoinNames(kMaterials); }
template <>
std::string AllowedNames<Season>() { return JoinNames(kSeasons); }

Material DefaultMaterial(SectionType type, Season season) {
  switch (type) {
    case SectionType::kCampus: return Material::kAsphalt;
    case SectionType::kPark: return Material::kGravel;
    // Leaf fall covers forest trails in winter (Rasmussen et al. 2011) and
    // until the spring's growth.
    case SectionType::kForest: return season == Season::kSummer ? Material::kDirt : Material::kLeafLitter;
    default: return Material::kDirt;
  }
}

Eigen::Vector3d MaterialAlbedo(Material material) {
  switch (material) {
    case Material::kDirt: return {0.34, 0.26, 0.18};
    case Material::kGravel: return {0.42, 0.40, 0.36};
    case Material::kAsphalt: return {0.11, 0.11, 0.12};
    case Material::kLeafLitter: return {0.30, 0.20, 0.11};
    case Material::kSnow: return {0.80, 0.82, 0.86};
    // Ochre loam (sRGB about 165, 115, 75 in the open): the photographs'
    // field tracks, measured against their sky (docs/validation.md).
    case Material::kSand: return {0.36, 0.17, 0.065};
  }
  return {0.3, 0.3, 0.3};
}

// Judged from photographs of such trails: packed dirt and gravel show
// stones and grit; asphalt a fine even aggregate; leaf litter blotches of
// leaves, no stones; old snow is smooth; a sandy track is grit and
// pebbles, worn to its grey bed in a third of it.
MaterialTexture TextureOf(Material material) {
  switch (material) {
    case Material::kDirt: return {1.0, 1.6};
    case Material::kGravel: return {1.0, 1.8};
    case Material::kAsphalt: return {0.0, 1.0};
    case Material::kLeafLitter: return {0.0, 1.6};
    case Material::kSnow: return {0.0, 0.6};
    case Material::kSand: return {1.0, 1.6, 0.3};
  }
  return {0.0, 1.0};
}

Eigen::Vector3d BorderAlbedo(SectionType type, Season season) {
  const bool winter = season == Season::kWinter;
  if (season == Season::kSpring) {
    // Before the grass grows again: last year's dormant grass, an olive
    // brown (the Freiburg photographs' meadows in March, measured against
    // their sky), new green coming through in patches (GroundAlbedoAt at a
    // point); under bare trees last autumn's leaves.
    switch (type) {
      case SectionType::kField:
      case SectionType::kPark: return {0.10, 0.062, 0.016};
      case SectionType::kMixed: return {0.11, 0.065, 0.022};
      case SectionType::kForest: return {0.20, 0.14, 0.08};
      case SectionType::kCampus: return {0.09, 0.10, 0.03};  // a mown lawn greens first
    }
  }
  switch (type) {
    case SectionType::kField:
    case SectionType::kPark:
      return winter ? Eigen::Vector3d(0.26, 0.22, 0.13) : Eigen::Vector3d(0.10, 0.19, 0.05);
    case SectionType::kMixed:
      return winter ? Eigen::Vector3d(0.20, 0.17, 0.11) : Eigen::Vector3d(0.08, 0.15, 0.05);
    case SectionType::kForest:
      return winter ? Eigen::Vector3d(0.22, 0.16, 0.10) : Eigen::Vector3d(0.11, 0.12, 0.06);
    case SectionType::kCampus:
      return winter ? Eigen::Vector3d(0.16, 0.18, 0.09) : Eigen::Vector3d(0.09, 0.21, 0.05);
  }
  return {0.1, 0.2, 0.05};
}

void WorldSpec::Validate() const {
  Require(In(terrain.cell_size_m, 0.05, 2.0), "terrain.cell_size_m", terrain.cell_size_m,
          "in [0.05, 2]");
  Require(In(terrain.margin_m, 5.0, 1000.0), "terrain.margin_m", terrain.margin_m, "in [5, 1000]");
  Require(In(terrain.undulation_amplitude_m, 0, 20), "terrain.undulation_amplitude_m",
          terrain.undulation_amplitude_m, "in [0, 20]");
  Require(In(terrain.undulation_wavelength_m, 10, 1000), "terrain.undulation_wavelength_m",
          terrain.undulation_wavelength_m, "in [10, 1000]");
  Require(In(terrain.roughness_amplitude_m, 0, 0.5), "terrain.roughness_amplitude_m",
          terrain.roughness_amplitude_m, "in [0, 0.5]");
  Require(In(terrain.roughness_wavelength_m, 0.5, 20), "terrain.roughness_wavelength_m",
          terrain.roughness_wavelength_m, "in [0.5, 20]");
  Require(In(terrain.max_grade, 1e-3, 1), "terrain.max_grade", terrain.max_grade, "in (0, 1]");
  Require(In(terrain.crests_per_km, 0, 100), "terrain.crests_per_km", terrain.crests_per_km, "in [0, 100]");
  Require(In(terrain.crest_height_m, 0, 5), "terrain.crest_height_m", terrain.crest_height_m, "in [0, 5]");
  Require(In(terrain.crest_length_m, 2, 200), "terrain.crest_length_m", terrain.crest_length_m, "in [2, 200]");
  Require(In(terrain.side_slope_max, 0, 1), "terrain.side_slope_max", terrain.side_slope_max, "in [0, 1]");
  Require(In(terrain.dropoff_depth_m, 0, 5), "terrain.dropoff_depth_m", terrain.dropoff_depth_m, "in [0, 5]");
  Require(In(terrain.dropoff_offset_m, 0, 8), "terrain.dropoff_offset_m", terrain.dropoff_offset_m, "in [0, 8]");
  Require(In(terrain.dropoff_width_m, 0.5, 4), "terrain.dropoff_width_m", terrain.dropoff_width_m, "in [0.5, 4]");
  Require(In(terrain.dropoff_fraction, 0, 1), "terrain.dropoff_fraction", terrain.dropoff_fraction, "in [0, 1]");
  Require(trail.width_max_m / 2 + 0.3 <= terrain.dropoff_offset_m || terrain.dropoff_depth_m == 0,
          "terrain.dropoff_offset_m", terrain.dropoff_offset_m, "at least width_max_m / 2 + 0.3 (off the trail)");
  Require(In(trail.length_m, 10, 20000), "trail.length_m", trail.length_m, "in [10, 20000]");
  Require(In(trail.sample_spacing_m, 0.05, 2), "trail.sample_spacing_m", trail.sample_spacing_m,
          "in [0.05, 2]");
  Require(In(trail.width_min_m, 1e-3, 10), "trail.width_min_m", trail.width_min_m,
          "positive and at most 10");
  Require(In(trail.width_max_m, trail.width_min_m, 10), "trail.width_max_m", trail.width_max_m,
          "in [width_min_m, 10]");
  Require(In(trail.width_mean_m, trail.width_min_m, trail.width_max_m), "trail.width_mean_m",
          trail.width_mean_m, "in [width_min_m, width_max_m]");
  Require(In(trail.width_wavelength_m, 1, 1000), "trail.width_wavelength_m",
          trail.width_wavelength_m, "in [1, 1000]");
  Require(In(trail.curvature_max_per_m, 0, 1), "trail.curvature_max_per_m",
          trail.curvature_max_per_m, "in [0, 1]");
  Require(In(trail.curvature_wavelength_m, 5, 2000), "trail.curvature_wavelength_m",
          trail.curvature_wavelength_m, "in [5, 2000]");
  Require(In(trail.straight_start_m, 0, trail.length_m), "trail.straight_start_m",
          trail.straight_start_m, "in [0, length_m]");
  Require(In(appearance.texture_contrast, 0, 1), "appearance.texture_contrast",
          appearance.texture_contrast, "in [0, 1]");
  Require(In(appearance.tread_contrast, 0, 1), "appearance.tread_contrast", appearance.tread_contrast, "in [0, 1]");
  Require(In(appearance.crown_openness, 0, 0.95), "appearance.crown_openness", appearance.crown_openness,
          "in [0, 0.95]");
  Require(In(appearance.section_blend_m, 0, 100), "appearance.section_blend_m",
          appearance.section_blend_m, "in [0, 100]");
  Require(In(trail.trough_depth_m, 0, 0.5), "trail.trough_depth_m", trail.trough_depth_m, "in [0, 0.5]");
  Require(In(trail.border_roughness_m, 0, 0.2), "trail.border_roughness_m", trail.border_roughness_m, "in [0, 0.2]");
  Require(In(trail.border_raggedness_m, 0, std::min(0.5, 0.25 * trail.width_min_m)),
          "trail.border_raggedness_m", trail.border_raggedness_m, "in [0, min(0.5, width_min_m / 4)]");
  Require(In(trail.border_ragged_wavelength_m, 0.2, 20), "trail.border_ragged_wavelength_m",
          trail.border_ragged_wavelength_m, "in [0.2, 20]");
  Require(In(section_length_mean_m, 5, 20000), "section_length_mean_m", section_length_mean_m,
          "in [5, 20000]");
  common::Require(sections.size() <= 10000, "sections", static_cast<double>(sections.size()), "must list at most 10000 sections");
  for (size_t i = 0; i < sections.size(); ++i) {
    const std::string key = "sections[" + std::to_string(i) + "].length_m";
    Require(In(sections[i].length_m, 1e-3, 20000), key, sections[i].length_m, "in (0, 20000]");
    if (sections[i].width_m)
      Require(In(*sections[i].width_m, 0.2, trail.width_mean_m), "sections[" + std::to_string(i) + "].width_m",
              *sections[i].width_m, "in [0.2, trail.width_mean_m]");
  }
  Require(In(trail.sharp_turns_per_km, 0, 50), "trail.sharp_turns_per_km", trail.sharp_turns_per_km, "in [0, 50]");
  Require(In(trail.straight_runs_per_km, 0, 50), "trail.straight_runs_per_km", trail.straight_runs_per_km, "in [0, 50]");
  Require(In(trail.straight_run_length_m, 2, 500), "trail.straight_run_length_m", trail.straight_run_length_m,
          "in [2, 500]");
  Require(In(trail.sharp_turn_radius_m, std::max(2.0, trail.width_max_m), 50), "trail.sharp_turn_radius_m",
          trail.sharp_turn_radius_m, "in [max(2, width_max_m), 50]");
  Require(In(trail.sharp_turn_angle_deg, 10, 180), "trail.sharp_turn_angle_deg", trail.sharp_turn_angle_deg,
          "in [10, 180]");
  Require(In(trail.puddles_per_km, 0, 500), "trail.puddles_per_km", trail.puddles_per_km, "in [0, 500]");
  Require(In(trail.mud_patches_per_km, 0, 500), "trail.mud_patches_per_km", trail.mud_patches_per_km, "in [0, 500]");
  const std::pair<const char*, const VegetationSpec*> veg[] = {
      {"field", &vegetation.field}, {"mixed", &vegetation.mixed}, {"forest", &vegetation.forest},
      {"campus", &vegetation.campus}, {"park", &vegetation.park}};
  for (const auto& [name, v] : veg) {
    const std::string k = std::string("vegetation.") + name + ".";
    Require(In(v->trees_per_ha, 0, 2500), (k + "trees_per_ha"), v->trees_per_ha,
            "in [0, 2500] (at most one tree per 4 m^2)");
    Require(In(v->bushes_per_ha, 0, 10000), (k + "bushes_per_ha"), v->bushes_per_ha,
            "in [0, 10000] (at most one bush per m^2)");
    Require(In(v->grass_tufts_per_m2, 0, 30), (k + "grass_tufts_per_m2"), v->grass_tufts_per_m2, "in [0, 30]");
    Require(In(v->tall_grass_per_m, 0, 50), (k + "tall_grass_per_m"), v->tall_grass_per_m, "in [0, 50]");
    Require(In(v->tree_clearance_m, 0, 50), (k + "tree_clearance_m"), v->tree_clearance_m, "in [0, 50]");
    Require(In(v->bush_clearance_m, 0, 50), (k + "bush_clearance_m"), v->bush_clearance_m, "in [0, 50]");
    Require(In(v->hedge_fraction, 0, 1), (k + "hedge_fraction"), v->hedge_fraction, "in [0, 1]");
    Require(In(v->hedge_offset_m, 0.3, 20), (k + "hedge_offset_m"), v->hedge_offset_m, "in [0.3, 20]");
    Require(In(v->verge_width_m, 0, 5), (k + "verge_width_m"), v->verge_width_m, "in [0, 5]");
    Require(In(v->leaf_litter_fraction, 0, 1), (k + "leaf_litter_fraction"), v->leaf_litter_fraction, "in [0, 1]");
    Require(In(v->tread_litter_m, 0, 1), (k + "tread_litter_m"), v->tread_litter_m, "in [0, 1]");
    Require(In(v->conifer_fraction, 0, 1), (k + "conifer_fraction"), v->conifer_fraction, "in [0, 1]");
  }
  Require(In(vegetation.tree_band_m, 5, 500), "vegetation.tree_band_m", vegetation.tree_band_m, "in [5, 500]");
  Require(In(vegetation.grass_band_m, 1, 100), "vegetation.grass_band_m", vegetation.grass_band_m, "in [1, 100]");
  Require(In(bridge.length_m, 0, 500), "bridge.length_m", bridge.length_m, "in [0, 500]");
  Require(bridge.s_m < 0 || In(bridge.s_m + bridge.length_m, 0, trail.length_m - 5), "bridge.s_m", bridge.s_m,
          "negative (automatic) or such that the deck ends 5 m before the trail's end");
  Require(In(bridge.width_m, 1, 5), "bridge.width_m", bridge.width_m, "in [1, 5]");
  Require(In(bridge.gully_depth_m, 0, 20), "bridge.gully_depth_m", bridge.gully_depth_m, "in [0, 20]");
  Require(In(bridge.railing_height_m, 0.5, 2), "bridge.railing_height_m", bridge.railing_height_m, "in [0.5, 2]");
  Require(In(bridge.post_spacing_m, 0.5, 10), "bridge.post_spacing_m", bridge.post_spacing_m, "in [0.5, 10]");
  Require(In(obstacle_scatter.per_km, 0, 1000), "obstacle_scatter.per_km", obstacle_scatter.per_km, "in [0, 1000]");
  Require(In(obstacle_scatter.min_offset_m, 0, 20), "obstacle_scatter.min_offset_m", obstacle_scatter.min_offset_m,
          "in [0, 20]");
  Require(In(obstacle_scatter.max_offset_m, obstacle_scatter.min_offset_m, 50), "obstacle_scatter.max_offset_m",
          obstacle_scatter.max_offset_m, "in [min_offset_m, 50]");
  // Counts bound a world's memory and its set-up time.
  common::Require(obstacles.size() <= 10000, "obstacles", static_cast<double>(obstacles.size()), "must list at most 10000 obstacles");
  common::Require(props.size() <= 1000, "props", static_cast<double>(props.size()), "must list at most 1000 props");
  for (size_t i = 0; i < obstacles.size(); ++i) {
    const ObstacleSpec& o = obstacles[i];
    const std::string k = "obstacles[" + std::to_string(i) + "].";
    Require(In(o.s_m, 0, trail.length_m), (k + "s_m"), o.s_m, "in [0, trail.length_m]");
    Require(In(o.lateral_m, -50, 50), (k + "lateral_m"), o.lateral_m, "in [-50, 50]");
    Require(In(o.yaw_deg, -360, 360), (k + "yaw_deg"), o.yaw_deg, "in [-360, 360]");
    Require(In(o.height_m, -1, 2), (k + "height_m"), o.height_m, "in [-1, 2] (negative: the type's default)");
    Require(In(o.scale, 0.2, 5), (k + "scale"), o.scale, "in [0.2, 5]");
  }
  for (size_t i = 0; i < props.size(); ++i) {
    const PropSpec& p = props[i];
    const std::string k = "props[" + std::to_string(i) + "].";
    common::Require(!p.mesh.empty(), k + "mesh", p.mesh, "must name a mesh file");
    Require(In(p.s_m, 0, trail.length_m), (k + "s_m"), p.s_m, "in [0, trail.length_m]");
    Require(In(p.lateral_m, -100, 100), (k + "lateral_m"), p.lateral_m, "in [-100, 100]");
    Require(In(p.yaw_deg, -360, 360), (k + "yaw_deg"), p.yaw_deg, "in [-360, 360]");
    Require(In(p.scale, 1e-6, 100), (k + "scale"), p.scale, "in (0, 100]");
    Require(In(p.solid_radius_m, 0, 50), (k + "solid_radius_m"), p.solid_radius_m, "in [0, 50]");
    Require(In(p.solid_height_m, 0, 50), (k + "solid_height_m"), p.solid_height_m, "in [0, 50]");
    for (int a = 0; a < 3; ++a)
      Require(In(p.solid_box_m[a], 0, 50), (k + "solid_box_m"), p.solid_box_m[a], "each in [0, 50]");
    const bool box = p.solid_box_m.maxCoeff() > 0;
    if (box && p.solid_box_m.minCoeff() <= 0)
      throw common::ValidationError(k + "solid_box_m", "", "has a zero side: give all three sizes or none");
    if (box && p.solid_radius_m > 0)
      throw common::ValidationError(k + "solid_box_m", "", "and solid_radius_m are both set: a prop has one solid");
  }
}

// ---------------------------------------------------------------- Heightfield

Heightfield::Heightfield(Eigen::Vector2d origin, double cell, int nx, int ny)
    : origin_(origin), cell_(cell), nx_(nx), ny_(ny),
      heights_(static_cast<size_t>(nx) * static_cast<size_t>(ny), 0.0f) {}

float Heightfield::min_height() const { return *std::min_element(heights_.begin(), heights_.end()); }
float Heightfield::max_height() const { return *std::max_element(heights_.begin(), heights_.end()); }

Eigen::Vector3d Heightfield::Vertex(int i, int j) const {
  return {origin_.x() + i * cell_, origin_.y() + j * cell_, at(i, j)};
}

double Heightfield::HeightAt(double x, double y) const {
  const double gx = std::clamp((x - origin_.x()) / cell_, 0.0, nx_ - 1.000001);
  const double gy = std::clamp((y - origin_.y()) / cell_, 0.0, ny_ - 1.000001);
  const int i = static_cast<int>(gx), j = static_cast<int>(gy);
  const double fx = gx - i, fy = gy - j;
  const double h00 = at(i, j), h10 = at(i + 1, j), h01 = at(i, j + 1), h11 = at(i + 1, j + 1);
  // Split along the (i+1, j)-(i, j+1) diagonal, as Bullet does.
  if (fx + fy <= 1.0) return h00 + fx * (h10 - h00) + fy * (h01 - h00);
  return h11 + (1 - fx) * (h01 - h11) + (1 - fy) * (h10 - h11);
}

Eigen::Vector3d Heightfield::NormalAt(double x, double y) const {
  const double gx = std::clamp((x - origin_.x()) / cell_, 0.0, nx_ - 1.000001);
  const double gy = std::clamp((y - origin_.y()) / cell_, 0.0, ny_ - 1.000001);
  const int i = static_cast<int>(gx), j = static_cast<int>(gy);
  const double fx = gx - i, fy = gy - j;
  const double h00 = at(i, j), h10 = at(i + 1, j), h01 = at(i, j + 1), h11 = at(i + 1, j + 1);
  double dzdx, dzdy;
  if (fx + fy <= 1.0) {
    dzdx = (h10 - h00) / cell_;
    dzdy = (h01 - h00) / cell_;
  } else {
    dzdx = (h11 - h01) / cell_;
    dzdy = (h11 - h10) / cell_;
  }
  return Eigen::Vector3d(-dzdx, -dzdy, 1.0).normalized();
}

// ---------------------------------------------------------------------- Trail

Trail::Trail(std::vector<Eigen::Vector2d> points, std::vector<double> widths, double spacing,
             std::vector<double> ragged_left, std::vector<double> ragged_right)
    : points_(std::move(points)), widths_(std::move(widths)), ragged_left_(std::move(ragged_left)),
      ragged_right_(std::move(ragged_right)), spacing_(spacing) {
  if (points_.size() < 2 || widths_.size() != points_.size() || !(spacing_ > 0))
    throw std::invalid_argument("Trail: needs >= 2 points, one width per point, spacing > 0");
  if (ragged_left_.empty()) ragged_left_.assign(points_.size(), 0.0);
  if (ragged_right_.empty()) ragged_right_.assign(points_.size(), 0.0);
  if (ragged_left_.size() != points_.size() || ragged_right_.size() != points_.size())
    throw std::invalid_argument("Trail: needs one border offset per point on each side");
}

Trail::LocalState Trail::StateSeenFrom(const TrailPoint& here, double yaw_rad) const {
  const double a = std::max(0.0, here.s - 0.5), b = std::min(length(), here.s + 0.5);
  LocalState x;
  x.w_m = here.width;
  x.kappa_per_m = b > a ? std::remainder(HeadingAt(b) - HeadingAt(a), 2 * kPi) / (b - a) : 0.0;
  x.dx_m = -here.lateral;
  x.theta_rad = -std::remainder(yaw_rad - here.heading, 2 * kPi);
  return x;
}

std::pair<double, double> Trail::EdgesAt(double s) const {
  const double g = std::clamp(s / spacing_, 0.0, static_cast<double>(points_.size() - 1));
  const size_t i = std::min(static_cast<size_t>(g), points_.size() - 2);
  const double t = g - static_cast<double>(i);
  const double half = 0.5 * (widths_[i] + t * (widths_[i + 1] - widths_[i]));
  return {half + ragged_left_[i] + t * (ragged_left_[i + 1] - ragged_left_[i]),
          half + ragged_right_[i] + t * (ragged_right_[i + 1] - ragged_right_[i])};
}

Eigen::Vector2d Trail::PointAt(double s) const {
  const double g = std::clamp(s / spacing_, 0.0, static_cast<double>(points_.size() - 1));
  const size_t i = std::min(static_cast<size_t>(g), points_.size() - 2);
  const double t = g - static_cast<double>(i);
  return points_[i] + t * (points_[i + 1] - points_[i]);
}

double Trail::HeadingAt(double s) const {
  const double g = std::clamp(s / spacing_, 0.0, static_cast<double>(points_.size() - 1));
  const size_t i = std::min(static_cast<size_t>(g), points_.size() - 2);
  const Eigen::Vector2d d = points_[i + 1] - points_[i];
  return std::atan2(d.y(), d.x());
}

double Trail::WidthAt(double s) const {
  const double g = std::clamp(s / spacing_, 0.0, static_cast<double>(points_.size() - 1));
  const size_t i = std::min(static_cast<size_t>(g), points_.size() - 2);
  const double t = g - static_cast<double>(i);
  return widths_[i] + t * (widths_[i + 1] - widths_[i]);
}

std::vector<Eigen::Vector2d> Trail::Polygon(double s0, double s1, double step) const {
  s0 = std::clamp(s0, 0.0, length());
  s1 = std::clamp(s1, 0.0, length());
  if (!(s1 > s0) || !(step > 0)) return {};
  const int n = std::max(1, static_cast<int>(std::ceil((s1 - s0) / step)));
  std::vector<Eigen::Vector2d> left, right;
  for (int k = 0; k <= n; ++k) {
    const double s = s0 + (s1 - s0) * k / n;
    const double h = HeadingAt(s);
    const Eigen::Vector2d normal(-std::sin(h), std::cos(h));
    const auto [l, r] = EdgesAt(s);
    left.push_back(PointAt(s) + l * normal);
    right.push_back(PointAt(s) - r * normal);
  }
  // Right border forward, then the left border back: counter-clockwise.
  std::vector<Eigen::Vector2d> polygon(right);
  polygon.insert(polygon.end(), left.rbegin(), left.rend());
  return polygon;
}

void Trail::ScaleWidths(const std::function<double(double)>& scale_at) {
  for (size_t i = 0; i < points_.size(); ++i) {
    const double k = scale_at(static_cast<double>(i) * spacing_);
    widths_[i] *= k;
    ragged_left_[i] *= k;
    ragged_right_[i] *= k;
  }
}

void Trail::SetStraightWidth(double s0, double s1, double width) {
  for (size_t i = 0; i < points_.size(); ++i) {
    const double s = static_cast<double>(i) * spacing_;
    const double d = std::max(s0 - s, s - s1);
    const double w = std::clamp(1.0 - d, 0.0, 1.0);
    if (w <= 0) continue;
    widths_[i] = (1 - w) * widths_[i] + w * width;
    ragged_left_[i] *= 1 - w;
    ragged_right_[i] *= 1 - w;
  }
}

TrailPoint Trail::Nearest(const Eigen::Vector2d& p) const { return Nearest(p, 0.0, length()); }

TrailPoint Trail::Nearest(const Eigen::Vector2d& p, double s_lo, double s_hi) const {
  const long last = static_cast<long>(points_.size()) - 2;
  const long i_lo = std::clamp(static_cast<long>(std::floor(s_lo / spacing_)), 0L, last);
  const long i_hi = std::clamp(static_cast<long>(std::ceil(s_hi / spacing_)), i_lo, last);
  double best = std::numeric_limits<double>::infinity();
  long best_i = i_lo;
  double best_t = 0;
  for (long i = i_lo; i <= i_hi; ++i) {
    const Eigen::Vector2d a = points_[i], d = points_[i + 1] - a;
    const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
    const double dist2 = (a + t * d - p).squaredNorm();
    if (dist2 < best) {
      best = dist2;
      best_i = i;
      best_t = t;
    }
  }
  const Eigen::Vector2d a = points_[best_i], d = points_[best_i + 1] - a;
  TrailPoint out;
  out.s = (static_cast<double>(best_i) + best_t) * spacing_;
  out.centre = a + best_t * d;
  out.heading = std::atan2(d.y(), d.x());
  const Eigen::Vector2d r = p - out.centre;
  const double cross = d.x() * r.y() - d.y() * r.x();
  out.lateral = (cross >= 0 ? 1.0 : -1.0) * r.norm();
  out.width = WidthAt(out.s);
  std::tie(out.left_edge, out.right_edge) = EdgesAt(out.s);
  return out;
}

bool Trail::IsOnTrail(const Eigen::Vector2d& p) const {
  const TrailPoint tp = Nearest(p);
  // Past either end the nearest point is an end point and the offset is not
  // perpendicular to the trail: such points are not on it.
  const Eigen::Vector2d r = p - tp.centre;
  const Eigen::Vector2d t(std::cos(tp.heading), std::sin(tp.heading));
  if ((tp.s <= 0.0 || tp.s >= length()) && std::abs(r.dot(t)) > 1e-9) return false;
  return tp.lateral >= 0 ? tp.lateral <= tp.left_edge : -tp.lateral <= tp.right_edge;
}

// ---------------------------------------------------------------------- World

World::World(WorldSpec spec, Heightfield terrain, Trail trail, std::vector<SectionRun> sections)
    : spec_(std::move(spec)), terrain_(std::move(terrain)), trail_(std::move(trail)),
      sections_(std::move(sections)) {
  if (sections_.empty()) sections_.push_back({0.0, trail_.length(), SectionType::kField, Material::kDirt, 1.0});
  for (const auto& a : BuiltinAssets()) asset_names_.emplace_back(a.name);
  for (const auto& prop : spec_.props) asset_names_.push_back(prop.mesh);
}

namespace {
// Where the bridge goes: [s_begin, s_end], or nullopt.
std::optional<std::pair<double, double>> BridgeSpan(const WorldSpec& spec, const std::vector<SectionRun>& sections) {
  const BridgeSpec& b = spec.bridge;
  if (b.length_m <= 0) return std::nullopt;
  if (b.s_m >= 0) return std::make_pair(b.s_m, b.s_m + b.length_m);
  for (const auto& r : sections)
    if (r.type == SectionType::kPark && r.s_end - r.s_begin >= b.length_m + 20) {
      const double mid = 0.5 * (r.s_begin + r.s_end);
      return std::make_pair(mid - 0.5 * b.length_m, mid + 0.5 * b.length_m);
    }
  return std::nullopt;
}
}  // namespace

namespace {

// The trail and what shapes it, before any ground is made.
struct TrailPlan {
  std::vector<SectionRun> sections;
  std::optional<std::pair<double, double>> span;
  std::vector<StraightZone> zones;
  std::vector<SharpTurn> turns;
  Trail trail;
};

// The section holding s (the last for s at or past the end).
size_t SectionIndex(const std::vector<SectionRun>& runs, double s) {
  const auto it = std::upper_bound(runs.begin(), runs.end(), s, [](double v, const SectionRun& r) { return v < r.s_end; });
  return it == runs.end() ? runs.size() - 1 : static_cast<size_t>(it - runs.begin());
}

// `of(section)` at s, blended linearly with the neighbouring section over
// `blend` metres centred on each boundary.
template <class F>
Eigen::Vector3d Blend(const std::vector<SectionRun>& runs, double s, double blend, F of) {
  const size_t i = SectionIndex(runs, s);
  const SectionRun& here = runs[i];
  const Eigen::Vector3d a = of(here);
  if (blend <= 0) return a;
  if (i + 1 < runs.size() && s > here.s_end - 0.5 * blend) {
    const double u = (s - (here.s_end - 0.5 * blend)) / blend;
    return (1 - u) * a + u * of(runs[i + 1]);
  }
  if (i > 0 && s < here.s_begin + 0.5 * blend) {
    const double u = ((here.s_begin + 0.5 * blend) - s) / blend;
    return (1 - u) * a + u * of(runs[i - 1]);
  }
  return a;
}

TrailPlan PlanTrail(const WorldSpec& spec) {
  // Sections depend only on the trail's length, so they come first: the
  // bridge they hold keeps the trail straight under its deck.
  common::Rng section_rng(common::StreamSeed(spec.seed, "sections"));
  std::vector<SectionRun> sections = MakeSections(spec, spec.trail.length_m, section_rng);
  const auto span = BridgeSpan(spec, sections);
  std::vector<StraightZone> zones;
  if (span) zones.push_back({span->first - 3, span->second + 3, 8});
  // Straight runs, spaced like the sharp turns, clear of the bridge.
  if (spec.trail.straight_runs_per_km > 0) {
    common::Rng run_rng(common::StreamSeed(spec.seed, "straight_runs"));
    const double mean_gap = 1000.0 / spec.trail.straight_runs_per_km;
    const double run = spec.trail.straight_run_length_m;
    for (double s = spec.trail.straight_start_m + 20 + mean_gap * run_rng.Uniform();
         s + run < spec.trail.length_m - 10; s += run + std::max(30.0, 2 * mean_gap * run_rng.Uniform())) {
      const bool clear = !span || s + run < span->first - 20 || s > span->second + 20;
      if (clear) zones.push_back({s, s + run, 8});
    }
  }
  common::Rng turn_rng(common::StreamSeed(spec.seed, "sharp_turns"));
  std::vector<SharpTurn> turns = PlanSharpTurns(spec.trail, zones, turn_rng);
  common::Rng trail_rng(common::StreamSeed(spec.seed, "trail"));
  Trail trail = MakeTrail(spec.trail, trail_rng, zones, turns);
  // Narrower sections: the width profile and the borders' raggedness
  // scaled there, blended over the section boundaries as the albedos are.
  if (std::any_of(sections.begin(), sections.end(), [](const SectionRun& r) { return r.width_scale != 1.0; }))
    trail.ScaleWidths([&](double s) {
      return Blend(sections, s, spec.appearance.section_blend_m,
                   [](const SectionRun& r) { return Eigen::Vector3d::Constant(r.width_scale); })
          .x();
    });
  if (span) trail.SetStraightWidth(span->first, span->second, spec.bridge.width_m);
  return {std::move(sections), span, std::move(zones), std::move(turns), std::move(trail)};
}

// The ground's grid: the trail's bounding box plus the margin.
long long CellsFor(const TerrainSpec& spec, const Trail& trail) {
  Eigen::Vector2d lo = trail.points().front(), hi = lo;
  for (const auto& p : trail.points()) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double nx = std::ceil((hi.x() - lo.x() + 2 * spec.margin_m) / spec.cell_size_m) + 1;
  const double ny = std::ceil((hi.y() - lo.y() + 2 * spec.margin_m) / spec.cell_size_m) + 1;
  return static_cast<long long>(nx * ny);
}

void RequireBoundedTerrain(const WorldSpec& spec, const Trail& trail) {
  const long long cells = CellsFor(spec.terrain, trail);
  if (cells > kMaxTerrainCells)
    throw common::ValidationError(
        "trail.length_m", common::ValueText(spec.trail.length_m),
        "makes a ground grid of " + std::to_string(cells / 1000000) + " million cells (the trail's bounding box plus " +
            "terrain.margin_m at terrain.cell_size_m); at most " + std::to_string(kMaxTerrainCells / 1000000) +
            " million fit the memory a run may use: shorten the trail, or raise terrain.cell_size_m");
}

}  // namespace

long long World::TerrainCells(const WorldSpec& spec) {
  spec.Validate();
  return CellsFor(spec.terrain, PlanTrail(spec).trail);
}

void World::RequireBoundedSize(const WorldSpec& spec) {
  spec.Validate();
  RequireBoundedTerrain(spec, PlanTrail(spec).trail);
}

World World::Generate(const WorldSpec& spec) {
  spec.Validate();
  TrailPlan plan = PlanTrail(spec);
  RequireBoundedTerrain(spec, plan.trail);
  std::vector<SectionRun> sections = std::move(plan.sections);
  const auto span = plan.span;
  std::vector<StraightZone> zones = std::move(plan.zones);
  std::vector<SharpTurn> turns = std::move(plan.turns);
  Trail trail = std::move(plan.trail);
  Heightfield terrain = MakeTerrain(spec.terrain, trail, common::StreamSeed(spec.seed, "terrain"));
  ShapeAlongTrail(spec.terrain, trail, common::StreamSeed(spec.seed, "shape"), terrain);
  // The tread is worn a few centimetres into the ground; the trough's sides
  // slope over ~25 cm across the border.
  // Beside it, the ground cover's bumps (border_roughness_m), fading in
  // over the first 25 cm past the edge.
  if (spec.trail.trough_depth_m > 0 || spec.trail.border_roughness_m > 0) {
    // (Beyond the field's reach every vertex counts as 1 m off the tread.)
    const TrailField field = FieldOf(terrain, trail, std::max(1.0, 0.5 * spec.trail.width_max_m + 0.5));
    const std::uint64_t bump_seed = common::StreamSeed(spec.seed, "border_roughness");
    for (int j = 0; j < terrain.ny(); ++j)
      for (int i = 0; i < terrain.nx(); ++i) {
        const double d = field.edge_distance_m[static_cast<size_t>(j) * terrain.nx() + i];
        const double u = std::clamp((0.15 - d) / 0.25, 0.0, 1.0);
        terrain.at(i, j) -= static_cast<float>(spec.trail.trough_depth_m * u * u * (3 - 2 * u));
        if (spec.trail.border_roughness_m > 0) {
          const double b = std::clamp(d / 0.25, 0.0, 1.0);
          const Eigen::Vector3d v = terrain.Vertex(i, j);
          terrain.at(i, j) += static_cast<float>(spec.trail.border_roughness_m * b * b * (3 - 2 * b) *
                                                 Fbm(bump_seed, v.x() / 0.5, v.y() / 0.5, 2));
        }
      }
  }
  World world(spec, std::move(terrain), std::move(trail), std::move(sections));
  world.turns_ = std::move(turns);
  for (const auto& z : zones) world.straight_runs_.emplace_back(z.s0, z.s1);
  if (span) {
    Bridge b;
    b.s_begin = span->first;
    b.s_end = span->second;
    b.width_m = spec.bridge.width_m;
    // The deck's ends sit a few centimetres above the tread they join.
    const Eigen::Vector2d p0 = world.trail_.PointAt(b.s_begin), p1 = world.trail_.PointAt(b.s_end);
    b.deck_z_begin = world.terrain_.HeightAt(p0.x(), p0.y()) + 0.03;
    b.deck_z_end = world.terrain_.HeightAt(p1.x(), p1.y()) + 0.03;
    world.bridge_ = b;
    CutGully(world.trail_, b, spec.bridge.gully_depth_m, world.terrain_);
  }
  world.PlaceObjects();
  return world;
}

const SectionRun& World::SectionAt(double s) const { return sections_[SectionIndex(sections_, s)]; }

Eigen::Vector3d World::TreadAlbedoAt(double s) const {
  const Eigen::Vector3d tread = Blend(sections_, s, spec_.appearance.section_blend_m,
                                      [](const SectionRun& r) { return MaterialAlbedo(r.material); });
  const double contrast = spec_.appearance.tread_contrast;
  if (contrast == 1.0) return tread;  // exactly the material's
  const Eigen::Vector3d border = BorderAlbedoAt(s);
  return border + contrast * (tread - border);
}

MaterialTexture World::TreadTextureAt(double s) const {
  const Eigen::Vector3d t = Blend(sections_, s, spec_.appearance.section_blend_m, [](const SectionRun& r) {
    const MaterialTexture m = TextureOf(r.material);
    return Eigen::Vector3d(m.stones, m.amplitude, m.grit);
  });
  return {t.x(), t.y(), t.z()};
}

Eigen::Vector3d World::BorderAlbedoAt(double s) const {
  const Season season = spec_.season;
  return Blend(sections_, s, spec_.appearance.section_blend_m,
               [season](const SectionRun& r) { return BorderAlbedo(r.type, season); });
}

Eigen::Vector3d World::GroundAlbedoAt(double s, double edge_distance_m) const {
  const Eigen::Vector3d border = BorderAlbedoAt(s);
  if (edge_distance_m < 0) return border;
  const VegetationSpecs& veg = spec_.vegetation;
  const double mean = Blend(sections_, s, spec_.appearance.section_blend_m, [&veg](const SectionRun& r) {
                        return Eigen::Vector3d::Constant(veg.For(r.type).verge_width_m);
                      }).x();
  if (mean <= 0) return border;
  // The verge's width wanders along the trail (value noise over 2 m steps,
  // from the world's seed), 0.6-1.4 times its mean.
  const double width = mean * (1.0 + 0.4 * ValueNoise(common::StreamSeed(spec_.seed, "verge"), s / 2.0, 0.5));
  const double w = std::clamp((width - edge_distance_m) / (width / 3.0), 0.0, 1.0);
  // Dry yellow grass: the tread's own colour, a little yellower.
  const Eigen::Vector3d straw = TreadAlbedoAt(s).cwiseProduct(Eigen::Vector3d(1.0, 1.08, 0.85));
  return border + w * (straw - border);
}

namespace {
// 0 below `from`, 1 above `to`, smooth between.
double Smooth(double x, double from, double to) {
  const double u = std::clamp((x - from) / (to - from), 0.0, 1.0);
  return u * u * (3 - 2 * u);
}
}  // namespace

Eigen::Vector3d World::TreadAlbedoAt(double s, const Eigen::Vector2d& p) const {
  const Eigen::Vector3d tread = TreadAlbedoAt(s);
  const double grit = TreadTextureAt(s).grit;
  if (grit <= 0) return tread;
  // Patches of about a metre (value noise at 1.2 m), their share the
  // material's: the noise's quantile for that share, softened at the edge.
  const double n = ValueNoise(common::StreamSeed(spec_.seed, "grit"), p.x() / 1.2, p.y() / 1.2);
  const double threshold = 1.0 - 2.0 * grit;  // as if the noise were uniform on [-1, 1] (tested: within 0.15)
  const double w = Smooth(n, threshold - 0.15, threshold + 0.15);
  // Grit: a warm grey (limestone and sandstone chippings) a little
  // brighter than the loam.
  const double luma = tread.dot(Eigen::Vector3d(0.2126, 0.7152, 0.0722));
  return tread + w * (1.15 * luma * Eigen::Vector3d(1.08, 1.0, 0.85) - tread);
}

double World::LeafLitterAt(double s, const Eigen::Vector2d& p) const {
  const VegetationSpecs& veg = spec_.vegetation;
  const double share = Blend(sections_, s, spec_.appearance.section_blend_m, [&veg](const SectionRun& r) {
                         return Eigen::Vector3d::Constant(veg.For(r.type).leaf_litter_fraction);
                       }).x();
  if (share <= 0) return 0;
  if (share >= 1) return 1;
  // Patches of a few metres (value noise at 3 m) over the share, soft at
  // their edges, as the tread's grit.
  const double n = ValueNoise(common::StreamSeed(spec_.seed, "leaf_litter"), p.x() / 3.0, p.y() / 3.0);
  const double threshold = 1.0 - 2.0 * share;
  return Smooth(n, threshold - 0.15, threshold + 0.15);
}

Eigen::Vector3d World::TreadAlbedoAt(double s, double edge_distance_m, const Eigen::Vector2d& p) const {
  const Eigen::Vector3d tread = TreadAlbedoAt(s, p);
  const VegetationSpecs& veg = spec_.vegetation;
  const double reach = Blend(sections_, s, spec_.appearance.section_blend_m, [&veg](const SectionRun& r) {
                         return Eigen::Vector3d::Constant(veg.For(r.type).tread_litter_m);
                       }).x();
  if (reach <= 0 || edge_distance_m >= 0 || -edge_distance_m >= reach) return tread;
  const double w = (1.0 + edge_distance_m / reach) * LeafLitterAt(s, p);
  return tread + w * (BorderAlbedo(SectionType::kForest, Season::kSpring) - tread);
}

Eigen::Vector3d World::GroundAlbedoAt(double s, double edge_distance_m, const Eigen::Vector2d& p) const {
  Eigen::Vector3d ground = GroundAlbedoAt(s, edge_distance_m);
  const double litter = LeafLitterAt(s, p);
  if (litter > 0) ground += litter * (BorderAlbedo(SectionType::kForest, Season::kSpring) - ground);
  if (spec_.season != Season::kSpring) return ground;
  const SectionType type = SectionAt(s).type;
  if (type == SectionType::kForest) return ground;
  // New grass through the dormant in patches of a few metres, about a
  // third of the open ground: summer's green.
  const double n = ValueNoise(common::StreamSeed(spec_.seed, "new_grass"), p.x() / 4.0, p.y() / 4.0);
  const double w = 0.6 * Smooth(n, 0.0, 0.6);
  return ground + w * (BorderAlbedo(type, Season::kSummer) - ground);
}

Eigen::Vector3d World::GroundAt(const Eigen::Vector2d& p) const {
  return {p.x(), p.y(), terrain_.HeightAt(p.x(), p.y())};
}

World::TrailField World::ComputeTrailField(double radius_m) const {
  return FieldOf(terrain_, trail_, radius_m);
}

std::vector<float> World::ArcLengthEverywhere(const TrailField& field, int coarse) const {
  const int nx = terrain_.nx(), ny = terrain_.ny();
  const int cx = (nx - 1) / coarse + 1, cy = (ny - 1) / coarse + 1;
  std::vector<float> coarse_s(static_cast<size_t>(cx) * cy, -1.0f);
  std::vector<int> queue;
  for (int j = 0; j < cy; ++j)
    for (int i = 0; i < cx; ++i) {
      const float sv = field.s_m[static_cast<size_t>(j * coarse) * nx + i * coarse];
      if (sv >= 0) {
        coarse_s[static_cast<size_t>(j) * cx + i] = sv;
        queue.push_back(j * cx + i);
      }
    }
  // Breadth-first flood: each lattice node takes the arc length of the
  // nearest (in lattice steps) node that has one.
  for (size_t q = 0; q < queue.size(); ++q) {
    const int c = queue[q], i = c % cx, j = c / cx;
    const int next[4][2] = {{i + 1, j}, {i - 1, j}, {i, j + 1}, {i, j - 1}};
    for (const auto& nb : next) {
      if (nb[0] < 0 || nb[1] < 0 || nb[0] >= cx || nb[1] >= cy) continue;
      float& t = coarse_s[static_cast<size_t>(nb[1]) * cx + nb[0]];
      if (t < 0) {
        t = coarse_s[static_cast<size_t>(c)];
        queue.push_back(nb[1] * cx + nb[0]);
      }
    }
  }
  std::vector<float> out(field.s_m);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      float& v = out[static_cast<size_t>(j) * nx + i];
      if (v >= 0) continue;
      const int ci = std::min(cx - 1, (i + coarse / 2) / coarse), cj = std::min(cy - 1, (j + coarse / 2) / coarse);
      v = std::max(0.0f, coarse_s[static_cast<size_t>(cj) * cx + ci]);
    }
  return out;
}

std::uint64_t World::Hash() const {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const void* data, size_t n) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (size_t k = 0; k < n; ++k) {
      h ^= bytes[k];
      h *= 1099511628211ull;
    }
  };
  mix(terrain_.data().data(), terrain_.data().size() * sizeof(float));
  for (const auto& p : trail_.points()) mix(p.data(), 2 * sizeof(double));
  mix(trail_.widths().data(), trail_.widths().size() * sizeof(double));
  for (double s : {0.25, 0.5, 0.75}) {
    const auto edges = trail_.EdgesAt(s * trail_.length());
    mix(&edges.first, sizeof(double));
    mix(&edges.second, sizeof(double));
  }
  for (const auto& r : sections_) {
    mix(&r.s_end, sizeof(double));
    const int codes[2] = {static_cast<int>(r.type), static_cast<int>(r.material)};
    mix(codes, sizeof codes);
  }
  for (const auto& in : instances_) {
    mix(&in.asset, sizeof in.asset);
    mix(in.position.data(), 3 * sizeof(float));
    mix(&in.yaw, sizeof in.yaw);
    mix(in.scale.data(), 3 * sizeof(float));
  }
  for (const auto& p : patches_) {
    mix(p.centre.data(), 2 * sizeof(double));
    mix(&p.radius_along_m, sizeof(double));
  }
  return h;
}

}  // namespace trail::worlds
