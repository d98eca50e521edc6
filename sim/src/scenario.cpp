#include "trail/sim/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <limits>
#include <filesystem>
#include <optional>
#include <fstream>
#include <sstream>
#include <vector>

#include "trail/worlds/random.hpp"

namespace trail::sim {

// Defined in the generated default_scenario.cpp (scenarios/default.yaml).
extern const char* const kDefaultScenarioYaml;

namespace {

std::string Where(const std::string& source, const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  if (mark.line < 0) return source;
  return source + ":" + std::to_string(mark.line + 1);
}

std::string Join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

template <class V>
void DescribeEffects(V& e, CameraEffectsSpec& fx);

// The keys of one item of each list (the documentation reads them too).
template <class V>
void DescribeItem(V& r, worlds::SectionSpec& sec) {
  r("type", sec.type);
  r("length_m", sec.length_m);
  r("material", sec.material);
}
template <class V>
void DescribeItem(V& r, worlds::ObstacleSpec& o) {
  r("type", o.type);
  r("s_m", o.s_m);
  r("lateral_m", o.lateral_m);
  r("yaw_deg", o.yaw_deg);
  r("height_m", o.height_m);
  r("scale", o.scale);
}
template <class V>
void DescribeItem(V& r, worlds::PropSpec& p) {
  r("mesh", p.mesh);
  r("s_m", p.s_m);
  r("lateral_m", p.lateral_m);
  r("yaw_deg", p.yaw_deg);
  r("scale", p.scale);
  r("solid_radius_m", p.solid_radius_m);
  r("solid_height_m", p.solid_height_m);
  r("solid_box_m", p.solid_box_m);
}
// A lidar's keys after its model (which chooses the preset they override).
template <class V>
void DescribeItem(V& r, LidarSpec& l) {
  r("name", l.name);
  r("position_m", l.position_m);
  r("roll_deg", l.roll_deg);
  r("pitch_deg", l.pitch_deg);
  r("yaw_deg", l.yaw_deg);
  r("fov_deg", l.fov_deg);
  r("step_deg", l.step_deg);
  r("min_range_m", l.min_range_m);
  r("max_range_m", l.max_range_m);
  r("rate_hz", l.rate_hz);
  r("noise_sigma_m", l.noise_sigma_m);
  r("noise_fraction", l.noise_fraction);
  r("resolution_m", l.resolution_m);
  r("beam_divergence_mrad", l.beam_divergence_mrad);
}
// A Kinect's keys after its side (which chooses the preset they override).
template <class V>
void DescribeItem(V& r, KinectSpec& k) {
  r("name", k.name);
  r("position_m", k.position_m);
  r("yaw_deg", k.yaw_deg);
  r("pitch_deg", k.pitch_deg);
  r("width", k.width);
  r("height", k.height);
  r("hfov_deg", k.hfov_deg);
  r("min_range_m", k.min_range_m);
  r("max_range_m", k.max_range_m);
  r("baseline_m", k.baseline_m);
  r("disparity_step_px", k.disparity_step_px);
  r("noise_a_m", k.noise_a_m);
  r("noise_b_per_m", k.noise_b_per_m);
  r("noise_z0_m", k.noise_z0_m);
  r("noise_angle_m", k.noise_angle_m);
  r("washout_half_irradiance", k.washout_half_irradiance);
  r("washout_steepness", k.washout_steepness);
  r("interference_dropout", k.interference_dropout);
  r("interference_noise_gain", k.interference_noise_gain);
  r("rate_hz", k.rate_hz);
  r.Section("effects", [&](auto& e) { DescribeEffects(e, k.effects); });
}

// Reads one YAML map into struct fields, remembering which keys it knows so
// that any other key is reported as unknown, with the allowed ones.
class Reader {
 public:
  Reader(const YAML::Node& node, std::string prefix, const std::string& source)
      : node_(node), prefix_(std::move(prefix)), source_(source) {
    if (node_ && !node_.IsNull() && !node_.IsMap())
      throw ScenarioError(Where(source_, node_) + ": key '" + Trim(prefix_) +
                          "' must be a map of keys to values");
  }

  template <class T>
  void operator()(const char* key, T& value) {
    known_.emplace_back(key);
    if (!node_ || node_.IsNull()) return;
    const YAML::Node child = Const()[key];
    if (!child) return;
    Parse(child, prefix_ + key, value);
  }

  template <class F>
  void Section(const char* key, F&& describe) {
    known_.emplace_back(key);
    // Copy-construct: assigning to a YAML::Node would assign its content.
    const YAML::Node child = node_ && node_.IsMap() ? Const()[key] : YAML::Node(YAML::NodeType::Undefined);
    Reader sub(child, prefix_ + key + ".", source_);
    describe(sub);
    sub.Finish();
  }

  // Lookups through a const node never insert the key they look for.
  const YAML::Node& Const() const { return node_; }

  void Finish() const {
    if (!node_ || !node_.IsMap()) return;
    for (const auto& kv : node_) {
      const std::string key = kv.first.as<std::string>();
      if (std::find(known_.begin(), known_.end(), key) == known_.end())
        throw ScenarioError(Where(source_, kv.first) + ": unknown key '" + prefix_ + key +
                            "' (allowed: " + Join(known_) + ")");
    }
  }

 private:
  static std::string Trim(const std::string& p) {
    return p.empty() ? "(top level)" : p.substr(0, p.size() - 1);
  }
  std::string Bad(const YAML::Node& n, const std::string& key, const char* expected) const {
    std::string text = n.IsScalar() ? "'" + n.Scalar() + "'" : n.IsSequence() ? "a list" : "a map";
    return Where(source_, n) + ": key '" + key + "': value " + text + " is not " + expected;
  }
  void Parse(const YAML::Node& n, const std::string& key, double& out) const {
    if (!n.IsScalar()) throw ScenarioError(Bad(n, key, "a number"));
    try {
      out = n.as<double>();
    } catch (const YAML::Exception&) {
      throw ScenarioError(Bad(n, key, "a number"));
    }
  }
  void Parse(const YAML::Node& n, const std::string& key, int& out) const {
    double v = 0;
    Parse(n, key, v);
    if (v != std::floor(v) || std::abs(v) > 1e9) throw ScenarioError(Bad(n, key, "an integer"));
    out = static_cast<int>(v);
  }
  void Parse(const YAML::Node& n, const std::string& key, std::uint64_t& out) const {
    if (!n.IsScalar()) throw ScenarioError(Bad(n, key, "a non-negative integer"));
    try {
      out = n.as<std::uint64_t>();
    } catch (const YAML::Exception&) {
      throw ScenarioError(Bad(n, key, "a non-negative integer"));
    }
  }
  void Parse(const YAML::Node& n, const std::string& key, bool& out) const {
    if (!n.IsScalar()) throw ScenarioError(Bad(n, key, "true or false"));
    try {
      out = n.as<bool>();
    } catch (const YAML::Exception&) {
      throw ScenarioError(Bad(n, key, "true or false"));
    }
  }
  void Parse(const YAML::Node& n, const std::string& key, std::string& out) const {
    if (!n.IsScalar()) throw ScenarioError(Bad(n, key, "a string"));
    out = n.Scalar();
  }
  void Parse(const YAML::Node& n, const std::string& key, std::optional<double>& out) const {
    double v = 0;
    Parse(n, key, v);
    out = v;
  }
  // `expect`: a map of metric -> {min, max}, and failure_reason -> [reasons].
  void Parse(const YAML::Node& n, const std::string& key, Expectations& out) const {
    if (!n.IsMap()) throw ScenarioError(Bad(n, key, "a map of metrics to bounds ({min, max})"));
    out = {};
    const std::vector<std::string>& metrics = ExpectableMetrics();
    for (const auto& kv : n) {
      const std::string metric = kv.first.as<std::string>();
      const std::string item = key + "." + metric;
      if (metric == "failure_reason") {
        const std::string allowed = "a list of reasons, each one of: " + Join(FailureReasons());
        if (!kv.second.IsSequence()) throw ScenarioError(Bad(kv.second, item, allowed.c_str()));
        for (const auto& reason : kv.second) {
          std::string name;
          Parse(reason, item, name);
          if (std::find(FailureReasons().begin(), FailureReasons().end(), name) == FailureReasons().end())
            throw ScenarioError(Bad(reason, item, allowed.c_str()));
          out.failure_reasons.push_back(name);
        }
        continue;
      }
      if (std::find(metrics.begin(), metrics.end(), metric) == metrics.end())
        throw ScenarioError(Where(source_, kv.first) + ": unknown key '" + item + "' (allowed: failure_reason, " +
                            Join(metrics) + ")");
      if (!kv.second.IsMap()) throw ScenarioError(Bad(kv.second, item, "a map {min, max}"));
      MetricBound bound{metric, std::nullopt, std::nullopt};
      Reader r(kv.second, item + ".", source_);
      r("min", bound.min);
      r("max", bound.max);
      r.Finish();
      if (!bound.min && !bound.max)
        throw ScenarioError(Where(source_, kv.second) + ": key '" + item + "' needs min, max or both");
      if (bound.min && bound.max && *bound.min > *bound.max)
        throw ScenarioError(Where(source_, kv.second) + ": key '" + item + "': min " + std::to_string(*bound.min) +
                            " is above max " + std::to_string(*bound.max));
      out.bounds.push_back(bound);
    }
  }
  template <int N>
  void Parse(const YAML::Node& n, const std::string& key, Eigen::Matrix<double, N, 1>& out) const {
    const std::string what = "a list of " + std::to_string(N) + " numbers";
    if (!n.IsSequence() || n.size() != N) throw ScenarioError(Bad(n, key, what.c_str()));
    for (int i = 0; i < N; ++i) Parse(n[i], key + "[" + std::to_string(i) + "]", out[i]);
  }
  void Parse(const YAML::Node& n, const std::string& key, std::array<double, 3>& out) const {
    Eigen::Vector3d v;
    Parse(n, key, v);
    out = {v.x(), v.y(), v.z()};
  }
  void Parse(const YAML::Node& n, const std::string& key, std::array<double, 5>& out) const {
    Eigen::Matrix<double, 5, 1> v;
    Parse(n, key, v);
    for (int i = 0; i < 5; ++i) out[static_cast<size_t>(i)] = v[i];
  }
  void Parse(const YAML::Node& n, const std::string& key, Eigen::Matrix4d& out) const {
    if (!n.IsSequence() || n.size() != 4)
      throw ScenarioError(Bad(n, key, "a 4x4 matrix (a list of 4 lists of 4 numbers)"));
    for (int r = 0; r < 4; ++r) {
      Eigen::Vector4d row;
      Parse(n[r], key + "[" + std::to_string(r) + "]", row);
      out.row(r) = row.transpose();
    }
  }
  void Parse(const YAML::Node& n, const std::string& key, cv::Size& out) const {
    Eigen::Vector2d v;
    Parse(n, key, v);
    if (v[0] != std::floor(v[0]) || v[1] != std::floor(v[1]))
      throw ScenarioError(Bad(n, key, "a list [width, height] of integers"));
    out = cv::Size(static_cast<int>(v[0]), static_cast<int>(v[1]));
  }
  template <class E>
  void ParseEnum(const YAML::Node& n, const std::string& key, E& out, std::optional<E> (*parse)(std::string_view)) const {
    std::string name;
    Parse(n, key, name);
    const auto value = parse(name);
    if (!value) throw ScenarioError(Bad(n, key, ("one of: " + worlds::AllowedNames<E>()).c_str()));
    out = *value;
  }
  void Parse(const YAML::Node& n, const std::string& key, LensModel& out) const {
    std::string name;
    Parse(n, key, name);
    for (LensModel m : {LensModel::kEquidistant, LensModel::kEquisolid, LensModel::kKannalaBrandt, LensModel::kScaramuzza})
      if (name == Name(m)) {
        out = m;
        return;
      }
    throw ScenarioError(Bad(n, key, "one of: equidistant, equisolid, kannala_brandt, scaramuzza"));
  }
  void Parse(const YAML::Node& n, const std::string& key, std::vector<double>& out) const {
    if (!n.IsSequence()) throw ScenarioError(Bad(n, key, "a list of numbers"));
    out.assign(n.size(), 0.0);
    for (size_t i = 0; i < n.size(); ++i) Parse(n[i], key + "[" + std::to_string(i) + "]", out[i]);
  }
  void Parse(const YAML::Node& n, const std::string& key, std::array<double, 4>& out) const {
    Eigen::Vector4d v;
    Parse(n, key, v);
    out = {v[0], v[1], v[2], v[3]};
  }
  void Parse(const YAML::Node& n, const std::string& key, worlds::Season& out) const {
    ParseEnum(n, key, out, worlds::ParseSeason);
  }
  void Parse(const YAML::Node& n, const std::string& key, worlds::SectionType& out) const {
    ParseEnum(n, key, out, worlds::ParseSectionType);
  }
  void Parse(const YAML::Node& n, const std::string& key, std::optional<worlds::Material>& out) const {
    worlds::Material m{};
    ParseEnum(n, key, m, worlds::ParseMaterial);
    out = m;
  }
  // A list of sections, each a map {type, length_m, material}.
  void Parse(const YAML::Node& n, const std::string& key, std::vector<worlds::SectionSpec>& out) const {
    if (!n.IsSequence())
      throw ScenarioError(Bad(n, key, "a list of sections ({type, length_m, material})"));
    out.clear();
    for (size_t i = 0; i < n.size(); ++i) {
      const std::string item = key + "[" + std::to_string(i) + "]";
      if (!n[i].IsMap()) throw ScenarioError(Bad(n[i], item, "a map {type, length_m, material}"));
      worlds::SectionSpec sec;
      Reader r(n[i], item + ".", source_);
      DescribeItem(r, sec);
      r.Finish();
      if (!n[i]["type"]) throw ScenarioError(Where(source_, n[i]) + ": key '" + item + ".type' is required (one of: " +
                                             worlds::AllowedNames<worlds::SectionType>() + ")");
      out.push_back(sec);
    }
  }
  void Parse(const YAML::Node& n, const std::string& key, worlds::ObstacleType& out) const {
    ParseEnum(n, key, out, worlds::ParseObstacleType);
  }
  // A list of maps, each read by `describe(reader, item)`; `required` must be given.
  template <class T, class F>
  void ParseList(const YAML::Node& n, const std::string& key, std::vector<T>& out, const char* what,
                 const char* required, F describe) const {
    if (!n.IsSequence()) throw ScenarioError(Bad(n, key, (std::string("a list of ") + what).c_str()));
    out.clear();
    for (size_t i = 0; i < n.size(); ++i) {
      const std::string item = key + "[" + std::to_string(i) + "]";
      if (!n[i].IsMap()) throw ScenarioError(Bad(n[i], item, what));
      T value;
      Reader r(n[i], item + ".", source_);
      describe(r, value);
      r.Finish();
      if (!n[i][required])
        throw ScenarioError(Where(source_, n[i]) + ": key '" + item + "." + required + "' is required");
      out.push_back(value);
    }
  }
  void Parse(const YAML::Node& n, const std::string& key, std::vector<worlds::ObstacleSpec>& out) const {
    ParseList(n, key, out, "obstacles ({type, s_m, lateral_m, yaw_deg, height_m, scale})", "type",
              [](Reader& r, worlds::ObstacleSpec& o) { DescribeItem(r, o); });
  }
  void Parse(const YAML::Node& n, const std::string& key, std::vector<worlds::PropSpec>& out) const {
    ParseList(n, key, out, "props ({mesh, s_m, lateral_m, yaw_deg, scale, solid_radius_m, solid_height_m, solid_box_m})",
              "mesh",
              [](Reader& r, worlds::PropSpec& p) { DescribeItem(r, p); });
  }
  // Each lidar starts from its model's preset; the other keys override it.
  void Parse(const YAML::Node& n, const std::string& key, std::vector<LidarSpec>& out) const {
    ParseList(n, key, out,
              "lidars ({model: sick_lms291 | hokuyo_urg04lx, name, position_m, roll_deg, pitch_deg, yaw_deg, "
              "fov_deg, step_deg, min_range_m, max_range_m, rate_hz, noise_sigma_m, noise_fraction, resolution_m, "
              "beam_divergence_mrad})",
              "model", [this, &key](Reader& r, LidarSpec& l) {
                std::string model;
                r("model", model);
                const YAML::Node m = r.Const()["model"];
                if (model == "sick_lms291") l = SickLms291();
                else if (model == "hokuyo_urg04lx") l = HokuyoUrg04lx();
                else if (m)
                  throw ScenarioError(Where(source_, m) + ": key '" + key + "[].model': value '" + model +
                                      "' is not one of: sick_lms291, hokuyo_urg04lx");
                DescribeItem(r, l);
              });
  }
  // Each Kinect starts from seed 002's left or right one; the other keys override it.
  void Parse(const YAML::Node& n, const std::string& key, std::vector<KinectSpec>& out) const {
    ParseList(n, key, out,
              "kinects ({side: left | right, name, position_m, yaw_deg, pitch_deg, width, height, hfov_deg, "
              "min_range_m, max_range_m, baseline_m, disparity_step_px, noise_a_m, noise_b_per_m, noise_z0_m, "
              "noise_angle_m, washout_half_irradiance, washout_steepness, interference_dropout, "
              "interference_noise_gain, rate_hz, effects})",
              "side", [this, &key](Reader& r, KinectSpec& k) {
                std::string side;
                r("side", side);
                const YAML::Node m = r.Const()["side"];
                if (side == "left") k = KinectLeft();
                else if (side == "right") k = KinectRight();
                else if (m)
                  throw ScenarioError(Where(source_, m) + ": key '" + key + "[].side': value '" + side +
                                      "' is not one of: left, right");
                DescribeItem(r, k);
              });
  }
  void Parse(const YAML::Node& n, const std::string& key, tracker::TrianglePrior::Kind& out) const {
    std::string s;
    Parse(n, key, s);
    if (s == "uniform")
      out = tracker::TrianglePrior::Kind::kUniform;
    else if (s == "gaussian")
      out = tracker::TrianglePrior::Kind::kGaussian;
    else
      throw ScenarioError(Bad(n, key, "one of: uniform, gaussian"));
  }

  YAML::Node node_;
  std::string prefix_;
  const std::string& source_;
  std::vector<std::string> known_;
};

template <class V>
void Describe(V& v, worlds::WorldSpec& w) {
  v("seed", w.seed);
  v.Section("terrain", [&](auto& t) {
    t("cell_size_m", w.terrain.cell_size_m);
    t("margin_m", w.terrain.margin_m);
    t("undulation_amplitude_m", w.terrain.undulation_amplitude_m);
    t("undulation_wavelength_m", w.terrain.undulation_wavelength_m);
    t("roughness_amplitude_m", w.terrain.roughness_amplitude_m);
    t("roughness_wavelength_m", w.terrain.roughness_wavelength_m);
    t("max_grade", w.terrain.max_grade);
    t("crests_per_km", w.terrain.crests_per_km);
    t("crest_height_m", w.terrain.crest_height_m);
    t("crest_length_m", w.terrain.crest_length_m);
    t("side_slope_max", w.terrain.side_slope_max);
    t("dropoff_depth_m", w.terrain.dropoff_depth_m);
    t("dropoff_offset_m", w.terrain.dropoff_offset_m);
    t("dropoff_width_m", w.terrain.dropoff_width_m);
    t("dropoff_fraction", w.terrain.dropoff_fraction);
  });
  v.Section("trail", [&](auto& t) {
    t("length_m", w.trail.length_m);
    t("sample_spacing_m", w.trail.sample_spacing_m);
    t("width_mean_m", w.trail.width_mean_m);
    t("width_min_m", w.trail.width_min_m);
    t("width_max_m", w.trail.width_max_m);
    t("width_wavelength_m", w.trail.width_wavelength_m);
    t("curvature_max_per_m", w.trail.curvature_max_per_m);
    t("curvature_wavelength_m", w.trail.curvature_wavelength_m);
    t("straight_start_m", w.trail.straight_start_m);
    t("trough_depth_m", w.trail.trough_depth_m);
    t("border_roughness_m", w.trail.border_roughness_m);
    t("border_raggedness_m", w.trail.border_raggedness_m);
    t("border_ragged_wavelength_m", w.trail.border_ragged_wavelength_m);
    t("straight_runs_per_km", w.trail.straight_runs_per_km);
    t("straight_run_length_m", w.trail.straight_run_length_m);
    t("sharp_turns_per_km", w.trail.sharp_turns_per_km);
    t("sharp_turn_radius_m", w.trail.sharp_turn_radius_m);
    t("sharp_turn_angle_deg", w.trail.sharp_turn_angle_deg);
    t("puddles_per_km", w.trail.puddles_per_km);
    t("mud_patches_per_km", w.trail.mud_patches_per_km);
  });
  v.Section("vegetation", [&](auto& g) {
    g("enabled", w.vegetation.enabled);
    g("tree_band_m", w.vegetation.tree_band_m);
    g("grass_band_m", w.vegetation.grass_band_m);
    const std::pair<const char*, worlds::VegetationSpec*> kinds[] = {
        {"field", &w.vegetation.field}, {"mixed", &w.vegetation.mixed}, {"forest", &w.vegetation.forest},
        {"campus", &w.vegetation.campus}, {"park", &w.vegetation.park}};
    for (const auto& [name, spec] : kinds)
      g.Section(name, [&](auto& k) {
        k("trees_per_ha", spec->trees_per_ha);
        k("bushes_per_ha", spec->bushes_per_ha);
        k("grass_tufts_per_m2", spec->grass_tufts_per_m2);
        k("tall_grass_per_m", spec->tall_grass_per_m);
        k("tree_clearance_m", spec->tree_clearance_m);
        k("bush_clearance_m", spec->bush_clearance_m);
      });
  });
  v.Section("bridge", [&](auto& b) {
    b("length_m", w.bridge.length_m);
    b("s_m", w.bridge.s_m);
    b("width_m", w.bridge.width_m);
    b("gully_depth_m", w.bridge.gully_depth_m);
    b("railing_height_m", w.bridge.railing_height_m);
    b("post_spacing_m", w.bridge.post_spacing_m);
  });
  v.Section("obstacle_scatter", [&](auto& o) {
    o("per_km", w.obstacle_scatter.per_km);
    o("min_offset_m", w.obstacle_scatter.min_offset_m);
    o("max_offset_m", w.obstacle_scatter.max_offset_m);
  });
  v("obstacles", w.obstacles);
  v("props", w.props);
  v("season", w.season);
  v("sections", w.sections);
  v("section_length_mean_m", w.section_length_mean_m);
  v.Section("appearance", [&](auto& a) {
    a("texture_contrast", w.appearance.texture_contrast);
    a("tread_contrast", w.appearance.tread_contrast);
    a("section_blend_m", w.appearance.section_blend_m);
  });
}

template <class V>
void Describe(V& v, LightSpec& l) {
  v("sun_azimuth_deg", l.sun_azimuth_deg);
  v("sun_elevation_deg", l.sun_elevation_deg);
  v("solar_time_h", l.solar_time_h);
  v("day_of_year", l.day_of_year);
  v("latitude_deg", l.latitude_deg);
  v("sky_model", l.sky_model);
  v("turbidity", l.turbidity);
  v("cloud_cover", l.cloud_cover);
  v("sun_intensity", l.sun_intensity);
  v("sky_intensity", l.sky_intensity);
  v("haze_distance_m", l.haze_distance_m);
  v("headlights", l.headlights);
  v("headlight_intensity", l.headlight_intensity);
  v("headlight_half_angle_deg", l.headlight_half_angle_deg);
  v("headlight_pitch_deg", l.headlight_pitch_deg);
  v("headlight_position_m", l.headlight_position_m);
}

template <class V>
void DescribeEffects(V& e, CameraEffectsSpec& fx) {
  e.Section("exposure", [&](auto& x) {
    x("automatic", fx.exposure.automatic);
    x("value", fx.exposure.value);
    x("target_level", fx.exposure.target_level);
    x("delay_frames", fx.exposure.delay_frames);
    x("gain", fx.exposure.gain);
    x("min", fx.exposure.min);
    x("max", fx.exposure.max);
    x("max_shutter_exposure", fx.exposure.max_shutter_exposure);
  });
  e("vignetting", fx.vignetting);
  e("full_well_electrons", fx.full_well_electrons);
  e("read_noise", fx.read_noise);
  e("auto_white_balance", fx.auto_white_balance);
  e("white_balance", fx.white_balance);
  e("white_balance_gain", fx.white_balance_gain);
  e("gamma", fx.gamma);
  e("motion_blur", fx.motion_blur);
  e("max_shutter_s", fx.max_shutter_s);
}

template <class V>
void Describe(V& v, CameraSpec& c) {
  v("width", c.width);
  v("height", c.height);
  v("hfov_deg", c.hfov_deg);
  v("position_m", c.position_m);
  v("pitch_deg", c.pitch_deg);
  v("rate_hz", c.rate_hz);
  v("near_m", c.near_m);
  v("far_m", c.far_m);
  v("distortion", c.distortion);
  v.Section("effects", [&](auto& e) { DescribeEffects(e, c.effects); });
}

template <class V>
void Describe(V& v, FisheyeRigSpec& f) {
  v("enabled", f.enabled);
  v.Section("lens", [&](auto& l) {
    l("model", f.lens.model);
    l("width", f.lens.width);
    l("height", f.lens.height);
    l("focal_px", f.lens.focal_px);
    l("cx", f.lens.cx);
    l("cy", f.lens.cy);
    l("fov_deg", f.lens.fov_deg);
    l("kb", f.lens.kb);
    l("pol", f.lens.pol);
  });
  v("position_m", f.position_m);
  v("baseline_m", f.baseline_m);
  v("rate_hz", f.rate_hz);
  v("cube_face_px", f.cube_face_px);
  v("near_m", f.near_m);
  v("far_m", f.far_m);
  v.Section("effects", [&](auto& e) { DescribeEffects(e, f.effects); });
}

template <class V>
void Describe(V& v, RobotSpec& r) {
  v("wheel_radius_m", r.wheel_radius_m);
  v("track_m", r.track_m);
  v("wheelbase_m", r.wheelbase_m);
  v("chassis_mass_kg", r.chassis_mass_kg);
  v("payload_mass_kg", r.payload_mass_kg);
  v("payload_height_m", r.payload_height_m);
  v("wheel_mass_kg", r.wheel_mass_kg);
  v("chassis_size_m", r.chassis_size_m);
  v("wheel_friction", r.wheel_friction);
  v("max_wheel_torque_nm", r.max_wheel_torque_nm);
  v("max_speed_mps", r.max_speed_mps);
  v("max_accel_mps2", r.max_accel_mps2);
  v("max_decel_mps2", r.max_decel_mps2);
  v("skid_track_factor", r.skid_track_factor);
  v("cornering_saturation_rad", r.cornering_saturation_rad);
  v("footprint_m", r.footprint_m);
}

template <class V>
void DescribeLimits(V& l, tracker::TrailStateLimits& t) {
  l("w_min", t.w_min);
  l("w_max", t.w_max);
  l("kappa_max", t.kappa_max);
  l("dx_max", t.dx_max);
  l("theta_max", t.theta_max);
}

template <class V>
void DescribeTextons(V& s, tracker::TextonOptions& t) {
  s("k", t.k);
  s("over_saturated", t.over_saturated);
  s("under_saturated", t.under_saturated);
  s("max_iterations", t.max_iterations);
  s("epsilon", t.epsilon);
}

template <class V>
void Describe(V& v, tracker::TriangleTrackerOptions& t) {
  v("processing_size", t.processing_size);
  v("particles", t.particles);
  v("iterations_per_generation", t.iterations_per_generation);
  v("single_image_iterations", t.single_image_iterations);
  v("sequence_iterations", t.sequence_iterations);
  v("confidence_threshold", t.confidence_threshold);
  v("weight_exponent", t.weight_exponent);
  v("diffusion", t.diffusion);
  v("reinit_fraction", t.reinit_fraction);
  v("seed", t.seed);
  v.Section("textons", [&](auto& s) { DescribeTextons(s, t.textons); });
  v.Section("appearance", [&](auto& s) {
    s("min_neighbour_fraction", t.appearance.min_neighbour_fraction);
    s("min_neighbour_pixels", t.appearance.min_neighbour_pixels);
    s("min_trail_pixels", t.appearance.min_trail_pixels);
  });
  v.Section("prior", [&](auto& s) {
    s("kind", t.prior.kind);
    s("mean", t.prior.mean);
    s("covariance", t.prior.covariance);
  });
}

template <class V>
void Describe(V& v, tracker::ArcTrackerOptions& t) {
  v("particles", t.particles);
  v("d_min", t.d_min);
  v("d_max", t.d_max);
  v("neighbour_width_factor", t.neighbour_width_factor);
  v("diffusion", t.diffusion);
  v("cue_switch_probability", t.cue_switch_probability);
  v("reinit_fraction", t.reinit_fraction);
  v("homogeneity_weight", t.homogeneity_weight);
  v("weight_exponent", t.weight_exponent);
  v("min_region_pixels", t.min_region_pixels);
  v("confidence_threshold", t.confidence_threshold);
  v("processing_size", t.processing_size);
  v("seed", t.seed);
  v("appearance_weight", t.appearance_weight);
  v("structure_weight", t.structure_weight);
  v("structure_scale_m", t.structure_scale_m);
  v("lidar_weight", t.lidar_weight);
  v("obstacle_radius_m", t.obstacle_radius_m);
  v.Section("stereo", [&](auto& st) {
    st("rectified_size", t.stereo.rectified_size);
    st("hfov_deg", t.stereo.hfov_deg);
    st("pitch_deg", t.stereo.pitch_deg);
    st("use_sgbm", t.stereo.use_sgbm);
    st("num_disparities", t.stereo.num_disparities);
    st("block_size", t.stereo.block_size);
    st("body_min", t.stereo.body_min);
    st("body_max", t.stereo.body_max);
    st("cell_m", t.stereo.cell_m);
    st("grid_ahead_m", t.stereo.grid_ahead_m);
    st("grid_half_width_m", t.stereo.grid_half_width_m);
    st("max_range_m", t.stereo.max_range_m);
  });
  v.Section("structure", [&](auto& st) {
    st("intervals", t.structure.intervals);
    st("edge_offset_m", t.structure.edge_offset_m);
    st("min_valid_fraction", t.structure.min_valid_fraction);
  });
  v.Section("limits", [&](auto& l) { DescribeLimits(l, t.limits); });
  v.Section("textons", [&](auto& s) { DescribeTextons(s, t.textons); });
  v.Section("ground", [&](auto& g) {
    g("max_range_m", t.ground.max_range_m);
    g("forward_half_only", t.ground.forward_half_only);
    g("body_min", t.ground.body_min);
    g("body_max", t.ground.body_max);
  });
}

template <class V>
void Describe(V& v, tracker::KinectTrackerOptions& t) {
  v("particles", t.particles);
  v("d_min", t.d_min);
  v("d_max", t.d_max);
  v("neighbour_width_factor", t.neighbour_width_factor);
  v("diffusion", t.diffusion);
  v("reinit_fraction", t.reinit_fraction);
  v("homogeneity_weight", t.homogeneity_weight);
  v("height_weight", t.height_weight);
  v("normal_weight", t.normal_weight);
  v("height_scale_m", t.height_scale_m);
  v("normal_scale", t.normal_scale);
  v("automatic_weighting", t.automatic_weighting);
  v("appearance_weight", t.appearance_weight);
  v("structure_weight", t.structure_weight);
  v("weight_exponent", t.weight_exponent);
  v("min_region_cells", t.min_region_cells);
  v("min_visible_fraction", t.min_visible_fraction);
  v("confidence_threshold", t.confidence_threshold);
  v("seed", t.seed);
  v.Section("weighting", [&](auto& w) {
    w("depth_low", t.weighting.depth_low);
    w("depth_high", t.weighting.depth_high);
    w("exposed_low", t.weighting.exposed_low);
    w("exposed_high", t.weighting.exposed_high);
  });
  v.Section("map", [&](auto& m) {
    m("cell_m", t.map.cell_m);
    m("x_min_m", t.map.x_min_m);
    m("x_max_m", t.map.x_max_m);
    m("y_max_m", t.map.y_max_m);
    m("processing_size", t.map.processing_size);
    m("height_window_m", t.map.height_window_m);
    m("normal_window_m", t.map.normal_window_m);
    m("normal_neighbours", t.map.normal_neighbours);
    m("normal_search", t.map.normal_search);
    m("normal_window_px", t.map.normal_window_px);
    m("min_window_points", t.map.min_window_points);
    m("max_height_m", t.map.max_height_m);
    m("threads", t.map.threads);
    m("dark_level", t.map.dark_level);
    m("bright_level", t.map.bright_level);
  });
  v.Section("limits", [&](auto& l) { DescribeLimits(l, t.limits); });
  v.Section("textons", [&](auto& s) { DescribeTextons(s, t.textons); });
}

template <class V>
void Describe(V& v, tracker::PlannerOptions& p) {
  v("speed_mps", p.speed_mps);
  v("lookahead_m", p.lookahead_m);
  v("max_range_m", p.max_range_m);
  v("max_turn_rate_radps", p.max_turn_rate_radps);
  v("full_speed_confidence", p.full_speed_confidence);
  v("min_speed_fraction", p.min_speed_fraction);
  v("clearance_half_width_m", p.clearance_half_width_m);
  v("stop_distance_m", p.stop_distance_m);
  v("edge_tolerance_m", p.edge_tolerance_m);
  v("avoid_lidar_obstacles", p.avoid_lidar_obstacles);
}

template <class V>
void Describe(V& v, RunSpec& r) {
  v("physics_rate_hz", r.physics_rate_hz);
  v("command_latency_s", r.command_latency_s);
  v("max_time_s", r.max_time_s);
  v("start_s_m", r.start_s_m);
  v("off_trail_margin_m", r.off_trail_margin_m);
  v("no_progress_time_s", r.no_progress_time_s);
  v("no_progress_distance_m", r.no_progress_distance_m);
  v("lost_time_s", r.lost_time_s);
  v("end_margin_m", r.end_margin_m);
  v("tip_over_deg", r.tip_over_deg);
  v("overlay_every_s", r.overlay_every_s);
  v("record_scans", r.record_scans);
  v("video", r.video);
  v("record", r.record);
  v("mode", r.mode);
  v("distance_m", r.distance_m);
  v("restart_advance_m", r.restart_advance_m);
  v("max_interventions", r.max_interventions);
}

// Every key of a scenario file (`include` is read before).
template <class V>
void DescribeScenario(V& top, Scenario& s) {
  top("name", s.name);
  top("seed", s.seed);
  top.Section("world", [&](auto& v) { Describe(v, s.world); });
  top.Section("light", [&](auto& v) { Describe(v, s.light); });
  top.Section("camera", [&](auto& v) { Describe(v, s.camera); });
  top.Section("fisheye", [&](auto& v) { Describe(v, s.fisheye); });
  top("kinects", s.kinects);
  top("lidars", s.lidars);
  top.Section("robot", [&](auto& v) { Describe(v, s.robot); });
  top.Section("proprioception", [&](auto& v) {
    v("encoder_counts_per_rev", s.proprioception.encoder_counts_per_rev);
    v("gyro_noise_radps", s.proprioception.gyro_noise_radps);
    v("gyro_bias_max_radps", s.proprioception.gyro_bias_max_radps);
  });
  top.Section("tracker", [&](auto& v) {
    v("kind", s.tracker_kind);
    v("rate_hz", s.tracker_rate_hz);
    Describe(v, s.tracker);
    v.Section("arc", [&](auto& a) { Describe(a, s.arc_tracker); });
    v.Section("kinect", [&](auto& k) { Describe(k, s.kinect_tracker); });
  });
  top.Section("planner", [&](auto& v) { Describe(v, s.planner); });
  top.Section("run", [&](auto& v) { Describe(v, s.run); });
  top("expect", s.expect);
}

}  // namespace

void RunSpec::Validate() const {
  auto check = [](bool ok, const char* key, double v, const char* rule) {
    if (!ok)
      throw std::invalid_argument(std::string("run.") + key + " = " + std::to_string(v) +
                                  " is invalid: must be " + rule);
  };
  check(physics_rate_hz >= 200 && physics_rate_hz <= 5000, "physics_rate_hz", physics_rate_hz,
        "in [200, 5000]");
  check(max_time_s > 0 && max_time_s <= 1e6, "max_time_s", max_time_s, "in (0, 1e6]");
  const double latency_steps = command_latency_s * physics_rate_hz;
  check(command_latency_s >= 0 && command_latency_s <= 2 &&
            std::abs(latency_steps - std::round(latency_steps)) < 1e-6,
        "command_latency_s", command_latency_s, "in [0, 2] and a multiple of 1 / physics_rate_hz");
  check(start_s_m >= 0 && std::isfinite(start_s_m), "start_s_m", start_s_m, ">= 0");
  check(off_trail_margin_m >= 0 && off_trail_margin_m < 100, "off_trail_margin_m", off_trail_margin_m, "in [0, 100)");
  check(no_progress_time_s > 0, "no_progress_time_s", no_progress_time_s, "> 0");
  check(no_progress_distance_m >= 0, "no_progress_distance_m", no_progress_distance_m, ">= 0");
  check(lost_time_s >= 0, "lost_time_s", lost_time_s, ">= 0");
  check(end_margin_m >= 0, "end_margin_m", end_margin_m, ">= 0");
  check(tip_over_deg > 0 && tip_over_deg <= 90, "tip_over_deg", tip_over_deg, "in (0, 90]");
  check(overlay_every_s >= 0, "overlay_every_s", overlay_every_s, ">= 0");
  if (mode != "until_failure" && mode != "restarts" && mode != "fixed_distance")
    throw std::invalid_argument("run.mode = '" + mode +
                                "' is invalid: must be one of: until_failure, restarts, fixed_distance");
  check(distance_m >= 0 && std::isfinite(distance_m), "distance_m", distance_m, ">= 0");
  if (mode == "fixed_distance") check(distance_m > 0, "distance_m", distance_m, "> 0 with mode fixed_distance");
  check(restart_advance_m >= 0 && restart_advance_m <= 50, "restart_advance_m", restart_advance_m, "in [0, 50]");
  check(max_interventions >= 1, "max_interventions", max_interventions, ">= 1");
}

void Scenario::Validate() const {
  world.Validate();
  light.Validate();
  camera.Validate();
  robot.Validate();
  proprioception.Validate();
  tracker.Validate();
  if (tracker_kind != "triangle" && tracker_kind != "arc" && tracker_kind != "kinect")
    throw std::invalid_argument("tracker.kind = '" + tracker_kind +
                                "' is invalid: must be one of: triangle, arc, kinect");
  arc_tracker.Validate();
  kinect_tracker.Validate();
  if (tracker_kind == "arc" && !fisheye.enabled)
    throw std::invalid_argument("tracker.kind = 'arc' needs fisheye.enabled: true (it tracks on the left fisheye)");
  if (tracker_kind == "kinect" && kinects.empty())
    throw std::invalid_argument("tracker.kind = 'kinect' needs at least one Kinect in kinects (seed 002's pair: "
                                "kinects: [{name: kinect_left}, {name: kinect_right}])");
  if (tracker_kind == "kinect")
    for (size_t i = 1; i < kinects.size(); ++i)
      if (kinects[i].rate_hz != kinects[0].rate_hz)
        throw std::invalid_argument("kinects[" + std::to_string(i) + "].rate_hz = " + std::to_string(kinects[i].rate_hz) +
                                    " is invalid: with tracker.kind 'kinect' every Kinect must run at kinects[0]'s rate (" +
                                    std::to_string(kinects[0].rate_hz) + " Hz), the tracker takes their frames together");
  planner.Validate();
  run.Validate();
  fisheye.Validate();
  if (fisheye.enabled) {
    const double fs = run.physics_rate_hz / fisheye.rate_hz;
    if (std::abs(fs - std::round(fs)) > 1e-9)
      throw std::invalid_argument("fisheye.rate_hz = " + std::to_string(fisheye.rate_hz) +
                                  " is invalid: must divide run.physics_rate_hz (" + std::to_string(run.physics_rate_hz) + ")");
  }
  for (size_t i = 0; i < kinects.size(); ++i) {
    kinects[i].Validate("kinects[" + std::to_string(i) + "]");
    const double ks = run.physics_rate_hz / kinects[i].rate_hz;
    if (std::abs(ks - std::round(ks)) > 1e-9)
      throw std::invalid_argument("kinects[" + std::to_string(i) + "].rate_hz = " + std::to_string(kinects[i].rate_hz) +
                                  " is invalid: must divide run.physics_rate_hz (" + std::to_string(run.physics_rate_hz) + ")");
    for (size_t j = 0; j < i; ++j)
      if (kinects[j].name == kinects[i].name)
        throw std::invalid_argument("kinects[" + std::to_string(i) + "].name = '" + kinects[i].name +
                                    "' is invalid: must differ from every other Kinect's name");
  }
  for (size_t i = 0; i < lidars.size(); ++i) {
    lidars[i].Validate("lidars[" + std::to_string(i) + "]");
    for (size_t j = 0; j < i; ++j)
      if (lidars[j].name == lidars[i].name)
        throw std::invalid_argument("lidars[" + std::to_string(i) + "].name = '" + lidars[i].name +
                                    "' is invalid: must differ from every other lidar's name");
  }
  const double steps = run.physics_rate_hz / camera.rate_hz;
  if (std::abs(steps - std::round(steps)) > 1e-9)
    throw std::invalid_argument("camera.rate_hz = " + std::to_string(camera.rate_hz) +
                                " is invalid: must divide run.physics_rate_hz (" +
                                std::to_string(run.physics_rate_hz) + ")");
  {
    const double camera_rate = tracker_kind == "arc"                          ? fisheye.rate_hz
                               : tracker_kind == "kinect" && !kinects.empty() ? kinects[0].rate_hz
                                                                              : camera.rate_hz;
    const double ts = run.physics_rate_hz / tracker_rate_hz;
    if (!(tracker_rate_hz > 0 && tracker_rate_hz <= camera_rate + 1e-9) || std::abs(ts - std::round(ts)) > 1e-9)
      throw std::invalid_argument("tracker.rate_hz = " + std::to_string(tracker_rate_hz) +
                                  " is invalid: must be positive, at most its camera's rate (" +
                                  std::to_string(camera_rate) + " Hz) and divide run.physics_rate_hz (" +
                                  std::to_string(run.physics_rate_hz) + ")");
  }
  if (run.distance_m > 0 && run.start_s_m + run.distance_m > world.trail.length_m - run.end_margin_m)
    throw std::invalid_argument("run.distance_m = " + std::to_string(run.distance_m) +
                                " is invalid: start_s_m + distance_m must be at most world.trail.length_m - end_margin_m");
  if (run.start_s_m + run.end_margin_m >= world.trail.length_m)
    throw std::invalid_argument("run.start_s_m = " + std::to_string(run.start_s_m) +
                                " is invalid: start_s_m + end_margin_m must be below world.trail.length_m");
}

const std::vector<std::string>& ExpectableMetrics() {
  static const std::vector<std::string> names{"autonomous_distance_m",
                                              "total_autonomous_distance_m",
                                              "longest_segment_m",
                                              "interventions",
                                              "interventions_per_km",
                                              "median_overlap",
                                              "trail_reported_fraction",
                                              "odometry_drift_per_m",
                                              "sim_time_s",
                                              "frames",
                                              "kinect_valid_depth_fraction",
                                              "kinect_structure_weight_mean"};
  return names;
}

const std::vector<std::string>& FailureReasons() {
  static const std::vector<std::string> names{"off_trail",    "collision",  "no_progress",       "tracker_lost",
                                              "tipped_over",  "end_of_trail", "time_limit", "intervention_limit"};
  return names;
}

namespace {

// One file of a scenario: its own keys, before its includes are merged in.
struct Document {
  YAML::Node root;
  std::string source;
};

YAML::Node LoadYaml(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(source + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                        ": YAML syntax error: " + e.msg);
  }
  if (root && !root.IsNull() && !root.IsMap()) throw ScenarioError(source + ": a scenario must be a map of keys to values");
  return root;
}

std::string ReadText(const std::string& path, const std::string& what) {
  if (!std::filesystem::is_regular_file(path)) throw ScenarioError(what + " not found");
  std::ifstream in(path);
  if (!in) throw ScenarioError(what + " cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// `over` on top of `base`: maps merge key by key, anything else replaces.
YAML::Node Merge(const YAML::Node& base, const YAML::Node& over) {
  if (!base || base.IsNull()) return over;
  if (!over || over.IsNull()) return base;
  if (!base.IsMap() || !over.IsMap()) return over;
  YAML::Node merged(YAML::NodeType::Map);
  for (const auto& kv : base) merged[kv.first.as<std::string>()] = kv.second;
  for (const auto& kv : over) {
    const std::string key = kv.first.as<std::string>();
    const YAML::Node& lookup = merged;  // a const lookup never inserts
    const YAML::Node existing = lookup[key];
    merged[key] = existing ? Merge(existing, kv.second) : kv.second;
  }
  return merged;
}

// The keys of one document read into a scenario (types and names checked,
// nothing validated yet).
Scenario ReadKeys(const YAML::Node& root, const std::string& source) {
  Scenario s;
  Reader top(root, "", source);
  DescribeScenario(top, s);
  top.Finish();
  return s;
}

// The document's own keys without `include`.
YAML::Node WithoutInclude(const YAML::Node& root) {
  if (!root || !root.IsMap() || !root["include"]) return root;
  YAML::Node own(YAML::NodeType::Map);
  for (const auto& kv : root)
    if (kv.first.as<std::string>() != "include") own[kv.first.as<std::string>()] = kv.second;
  return own;
}

// `root` (read from `source`) with its includes merged under it; every file
// read is checked on its own first, so that an error names its own file and
// line, and is appended to `docs`.
YAML::Node Resolve(const YAML::Node& root, const std::string& source, std::vector<std::string>& chain,
                   std::vector<Document>& docs) {
  const YAML::Node own = WithoutInclude(root);
  ReadKeys(own, source);
  docs.push_back({own, source});
  // A prop's mesh is named relative to the file that names it.
  const std::filesystem::path folder = std::filesystem::path(source).parent_path();
  if (const YAML::Node props = own && own.IsMap() && own["world"] && own["world"].IsMap() ? own["world"]["props"] : YAML::Node();
      props && props.IsSequence())
    for (YAML::Node prop : props)
      if (prop.IsMap() && prop["mesh"] && std::filesystem::path(prop["mesh"].Scalar()).is_relative())
        prop["mesh"] = (folder / prop["mesh"].Scalar()).lexically_normal().string();
  const YAML::Node& lookup = root;
  const YAML::Node include = root && root.IsMap() ? lookup["include"] : YAML::Node(YAML::NodeType::Undefined);
  if (!include) return own;
  std::vector<YAML::Node> names;
  if (include.IsScalar())
    names.push_back(include);
  else if (include.IsSequence())
    for (const auto& n : include) names.push_back(n);
  if (names.empty() || std::any_of(names.begin(), names.end(), [](const YAML::Node& n) { return !n.IsScalar(); }))
    throw ScenarioError(Where(source, include) + ": key 'include' must be a scenario file or a list of them");
  YAML::Node merged;
  for (const YAML::Node& name : names) {
    const std::string path = (folder / name.Scalar()).lexically_normal().string();
    if (std::find(chain.begin(), chain.end(), path) != chain.end())
      throw ScenarioError(Where(source, name) + ": key 'include': '" + name.Scalar() + "' includes itself (through " +
                          Join(chain) + ")");
    const std::string what = Where(source, name) + ": key 'include': scenario file '" + name.Scalar() + "'";
    if (!std::filesystem::is_regular_file(path)) throw ScenarioError(what + " not found (looked for " + path + ")");
    const std::string text = ReadText(path, what);
    chain.push_back(path);
    merged = Merge(merged, Resolve(LoadYaml(text, path), path, chain, docs));
    chain.pop_back();
  }
  return Merge(merged, own);
}

// Where the key a validation message starts with ("camera.width = ...",
// "lidars[1].rate_hz = ...") is set: the nearest file that sets it, with
// its line; `fallback` when no file does.
std::string KeyLocation(const std::string& message, const std::vector<Document>& docs, const std::string& fallback) {
  const std::string path = message.substr(0, message.find(' '));
  for (const Document& doc : docs) {
    YAML::Node node = doc.root;
    bool found = true;
    size_t i = 0;
    while (found && i < path.size()) {
      if (path[i] == '.') {
        ++i;
        continue;
      }
      if (path[i] == '[') {
        const size_t close = path.find(']', i);
        if (close == std::string::npos || !node.IsSequence()) {
          found = false;
          break;
        }
        const size_t index = std::strtoul(path.c_str() + i + 1, nullptr, 10);
        if (index >= node.size()) found = false;
        else node = YAML::Node(node[index]);
        i = close + 1;
        continue;
      }
      const size_t end = path.find_first_of(".[", i);
      const std::string key = path.substr(i, end == std::string::npos ? std::string::npos : end - i);
      const YAML::Node& lookup = node;
      if (!node.IsMap() || !lookup[key]) found = false;
      else node = YAML::Node(lookup[key]);
      i = end == std::string::npos ? path.size() : end;
    }
    if (found && node) return Where(doc.source, node);
  }
  return fallback;
}

Scenario ParseDocument(const YAML::Node& root, const std::string& source, bool name_from_file) {
  std::vector<std::string> chain{std::filesystem::path(source).lexically_normal().string()};
  std::vector<Document> docs;
  const YAML::Node merged = Resolve(root, source, chain, docs);
  Scenario s = ReadKeys(merged, source);
  for (const Document& d : docs) s.files.push_back(d.source);
  if (name_from_file && !(root && root.IsMap() && root["name"])) s.name = std::filesystem::path(source).stem().string();
  // Streams not given a seed of their own derive theirs from the scenario's.
  auto has = [&merged](std::initializer_list<const char*> keys) {
    YAML::Node n = merged;
    for (const char* k : keys) {
      const YAML::Node& lookup = n;
      if (!n || !n.IsMap() || !lookup[k]) return false;
      n = YAML::Node(lookup[k]);
    }
    return true;
  };
  if (!has({"world", "seed"})) s.world.seed = s.seed;
  if (!has({"tracker", "seed"})) s.tracker.seed = worlds::StreamSeed(s.seed, "tracker");
  if (!has({"tracker", "arc", "seed"})) s.arc_tracker.seed = worlds::StreamSeed(s.seed, "tracker/arc");
  if (!has({"tracker", "kinect", "seed"})) s.kinect_tracker.seed = worlds::StreamSeed(s.seed, "tracker/kinect");
  try {
    s.Validate();
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(KeyLocation(e.what(), docs, source) + ": " + e.what());
  }
  return s;
}

}  // namespace

Scenario ParseScenario(const std::string& yaml_text, const std::string& source) {
  return ParseDocument(LoadYaml(yaml_text, source), source, false);
}

std::string ResolvedScenarioYaml(const std::string& path) {
  const std::string text = ReadText(path, path + ": scenario file");
  std::vector<std::string> chain{std::filesystem::path(path).lexically_normal().string()};
  std::vector<Document> docs;
  YAML::Node merged = Resolve(LoadYaml(text, path), path, chain, docs);
  if (merged && merged.IsMap() && merged["world"] && merged["world"].IsMap() && merged["world"]["props"] &&
      merged["world"]["props"].IsSequence())
    for (YAML::Node prop : merged["world"]["props"])
      if (prop.IsMap() && prop["mesh"]) prop["mesh"] = std::filesystem::absolute(prop["mesh"].Scalar()).string();
  YAML::Emitter e;
  e << merged;
  return e.c_str();
}

Scenario LoadScenario(const std::string& path) {
  const std::string text = ReadText(path, path + ": scenario file");
  Scenario s = ParseDocument(LoadYaml(text, path), path, true);
  // A prop's mesh (named relative to the file that names it) must exist.
  for (size_t i = 0; i < s.world.props.size(); ++i)
    if (!std::filesystem::is_regular_file(s.world.props[i].mesh))
      throw ScenarioError(path + ": key 'world.props[" + std::to_string(i) + "].mesh': mesh file '" +
                          s.world.props[i].mesh + "' not found");
  return s;
}

namespace {

// One row of the scenario reference.
struct KeyDoc {
  std::string key, type, default_value, unit, allowed;
};

std::string Format(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// The unit a key's suffix names (STYLE: SI, any other unit in the name).
std::string UnitOf(const std::string& key) {
  static const std::pair<const char*, const char*> suffixes[] = {
      {"_per_m2", "1/m²"}, {"_per_km", "1/km"}, {"_per_ha", "1/ha"}, {"_per_m", "1/m"},  {"_per_rev", "1/rev"},
      {"_mps2", "m/s²"},   {"_mps", "m/s"},     {"_radps", "rad/s"}, {"_mrad", "mrad"},  {"_deg", "deg"},
      {"_rad", "rad"},     {"_hz", "Hz"},       {"_kg", "kg"},       {"_nm", "N m"},     {"_px", "px"},
      {"_m", "m"},         {"_s", "s"},         {"_h", "h"}};
  for (const auto& [suffix, unit] : suffixes) {
    const std::string s(suffix);
    if (key.size() > s.size() && key.compare(key.size() - s.size(), s.size(), s) == 0) return unit;
  }
  return "";
}

// Writes the reference by visiting a probe scenario (every optional part
// present): each value's type and default, and what Validate() says of a
// value it cannot accept (NaN for numbers, the extremes for integers), so
// the allowed ranges are the ones the code enforces.
class Documenter {
 public:
  Documenter(std::string prefix, std::vector<KeyDoc>& rows, Scenario& probe)
      : prefix_(std::move(prefix)), rows_(rows), probe_(probe) {}

  template <class T>
  void operator()(const char* key, T& value) {
    const std::string path = prefix_ + key;
    KeyDoc row{path, TypeOf(value), Show(value), UnitOf(key), ""};
    row.allowed = Allowed(path, value);
    rows_.push_back(row);
    Items(path, value);
  }
  template <class F>
  void Section(const char* key, F&& describe) {
    Documenter sub(prefix_ + key + ".", rows_, probe_);
    describe(sub);
  }

 private:
  // What Validate() says when `value` is `bad`; "" when it accepts it.
  template <class T>
  std::string Rejection(const std::string& path, T& value, const T& bad) {
    const T good = value;
    value = bad;
    // The prior's mean and covariance are used (and checked) only by the
    // Gaussian prior.
    const auto kind = probe_.tracker.prior.kind;
    if (path.rfind("tracker.prior.", 0) == 0) probe_.tracker.prior.kind = tracker::TrianglePrior::Kind::kGaussian;
    std::string message;
    try {
      probe_.Validate();
    } catch (const std::invalid_argument& e) {
      message = e.what();
    }
    probe_.tracker.prior.kind = kind;
    value = good;
    if (message.empty()) return "";
    const std::string said = message.substr(0, message.find(' '));
    const size_t must = message.find("is invalid: ");
    std::string rule = must == std::string::npos ? message : message.substr(must + 12);
    if (said.rfind(path, 0) != 0 && path.find("[]") == std::string::npos) rule += " (checked as " + said + ")";
    return rule;
  }
  static std::string OrAny(const std::string& rule, const char* any) { return rule.empty() ? any : rule; }

  std::string Allowed(const std::string& path, double& v) {
    return OrAny(Rejection(path, v, std::numeric_limits<double>::quiet_NaN()), "any number");
  }
  std::string Allowed(const std::string& path, int& v) {
    std::string rule = Rejection(path, v, std::numeric_limits<int>::min());
    if (rule.empty()) rule = Rejection(path, v, std::numeric_limits<int>::max());
    return OrAny(rule, "any integer");
  }
  std::string Allowed(const std::string&, std::uint64_t&) { return "an integer in [0, 2^64)"; }
  std::string Allowed(const std::string&, bool&) { return "true, false"; }
  std::string Allowed(const std::string& path, std::string& v) {
    if (path.size() > 5 && path.compare(path.size() - 5, 5, ".mesh") == 0)
      return "a mesh file assimp reads (OBJ, PLY, glTF, ...), named relative to the scenario file that names it";
    return OrAny(Rejection(path, v, std::string("\x01")), "any text");
  }
  template <int N>
  std::string Allowed(const std::string& path, Eigen::Matrix<double, N, 1>& v) {
    return OrAny(Rejection(path, v, Eigen::Matrix<double, N, 1>::Constant(std::numeric_limits<double>::quiet_NaN()).eval()),
                 "any numbers");
  }
  std::string Allowed(const std::string& path, Eigen::Matrix4d& v) {
    return OrAny(Rejection(path, v, Eigen::Matrix4d::Constant(std::numeric_limits<double>::quiet_NaN()).eval()),
                 "any numbers");
  }
  template <size_t N>
  std::string Allowed(const std::string& path, std::array<double, N>& v) {
    std::array<double, N> bad;
    bad.fill(std::numeric_limits<double>::quiet_NaN());
    return OrAny(Rejection(path, v, bad), "any numbers");
  }
  std::string Allowed(const std::string& path, std::vector<double>& v) {
    return OrAny(Rejection(path, v, std::vector<double>(std::max<size_t>(v.size(), 1), std::numeric_limits<double>::quiet_NaN())),
                 "any numbers");
  }
  std::string Allowed(const std::string& path, cv::Size& v) {
    return OrAny(Rejection(path, v, cv::Size(-1, -1)), "any sizes");
  }
  std::string Allowed(const std::string&, worlds::Season&) { return "one of: " + worlds::AllowedNames<worlds::Season>(); }
  std::string Allowed(const std::string&, worlds::SectionType&) {
    return "one of: " + worlds::AllowedNames<worlds::SectionType>();
  }
  std::string Allowed(const std::string&, std::optional<worlds::Material>&) {
    return "one of: " + worlds::AllowedNames<worlds::Material>();
  }
  std::string Allowed(const std::string&, worlds::ObstacleType&) {
    return "one of: " + worlds::AllowedNames<worlds::ObstacleType>();
  }
  std::string Allowed(const std::string&, LensModel&) { return "one of: equidistant, equisolid, kannala_brandt, scaramuzza"; }
  std::string Allowed(const std::string&, tracker::TrianglePrior::Kind&) { return "one of: uniform, gaussian"; }
  template <class T>
  std::string Allowed(const std::string&, std::vector<T>&) {
    return "a list of maps with the keys below";
  }
  std::string Allowed(const std::string&, Expectations&) { return "see Expectations below"; }

  static std::string TypeOf(double) { return "number"; }
  static std::string TypeOf(int) { return "integer"; }
  static std::string TypeOf(std::uint64_t) { return "integer"; }
  static std::string TypeOf(bool) { return "bool"; }
  static std::string TypeOf(const std::string&) { return "string"; }
  template <int N>
  static std::string TypeOf(const Eigen::Matrix<double, N, 1>&) {
    return N == 3 ? "[x, y, z]" : "list of " + std::to_string(N) + " numbers";
  }
  static std::string TypeOf(const Eigen::Matrix4d&) { return "4x4 matrix"; }
  template <size_t N>
  static std::string TypeOf(const std::array<double, N>&) {
    return "list of " + std::to_string(N) + " numbers";
  }
  static std::string TypeOf(const std::vector<double>&) { return "list of numbers"; }
  static std::string TypeOf(const cv::Size&) { return "[width, height]"; }
  template <class T>
  static std::string TypeOf(const std::vector<T>&) {
    return "list of maps";
  }
  static std::string TypeOf(const Expectations&) { return "map"; }
  template <class T>
  static std::string TypeOf(const T&) {
    return "name";
  }

  static std::string Show(double v) { return Format(v); }
  static std::string Show(int v) { return std::to_string(v); }
  static std::string Show(std::uint64_t v) { return std::to_string(v); }
  static std::string Show(bool v) { return v ? "true" : "false"; }
  static std::string Show(const std::string& v) { return v.empty() ? "(empty)" : "`" + v + "`"; }
  template <class M>
  static std::string ShowList(const M& v, long n) {
    std::string out = "[";
    for (long i = 0; i < n; ++i) out += (i ? ", " : "") + Format(v[static_cast<size_t>(i)]);
    return out + "]";
  }
  template <int N>
  static std::string Show(const Eigen::Matrix<double, N, 1>& v) {
    std::string out = "[";
    for (int i = 0; i < N; ++i) out += (i ? ", " : "") + Format(v[i]);
    return out + "]";
  }
  static std::string Show(const Eigen::Matrix4d& m) {
    std::string out = "[";
    for (int r = 0; r < 4; ++r) out += std::string(r ? ", " : "") + Show(Eigen::Vector4d(m.row(r).transpose()));
    return out + "]";
  }
  template <size_t N>
  static std::string Show(const std::array<double, N>& v) {
    return ShowList(v, static_cast<long>(N));
  }
  static std::string Show(const std::vector<double>& v) { return ShowList(v, static_cast<long>(v.size())); }
  static std::string Show(const cv::Size& v) { return "[" + std::to_string(v.width) + ", " + std::to_string(v.height) + "]"; }
  static std::string Show(worlds::Season v) { return "`" + std::string(worlds::Name(v)) + "`"; }
  static std::string Show(worlds::SectionType v) { return "`" + std::string(worlds::Name(v)) + "`"; }
  static std::string Show(const std::optional<worlds::Material>& v) {
    return v ? "`" + std::string(worlds::Name(*v)) + "`" : "the section type's";
  }
  static std::string Show(worlds::ObstacleType v) { return "`" + std::string(worlds::Name(v)) + "`"; }
  static std::string Show(LensModel v) { return "`" + std::string(Name(v)) + "`"; }
  static std::string Show(tracker::TrianglePrior::Kind v) {
    return v == tracker::TrianglePrior::Kind::kUniform ? "`uniform`" : "`gaussian`";
  }
  template <class T>
  static std::string Show(const std::vector<T>&) {
    return "none";
  }
  static std::string Show(const Expectations&) { return "none"; }

  // A list's item keys, probed on the probe's own items (a preset each).
  template <class T>
  void Items(const std::string&, T&) {}
  template <class T>
  void ItemRows(const std::string& path, std::vector<T>& items, const char* preset_key,
                const std::vector<std::string>& presets) {
    std::vector<std::vector<KeyDoc>> per_item(items.size());
    for (size_t i = 0; i < items.size(); ++i) {
      Documenter sub(path + "[" + std::to_string(i) + "].", per_item[i], probe_);
      DescribeItem(sub, items[i]);
    }
    if (preset_key)
      rows_.push_back({path + "[]." + preset_key, "name", "(required)", "",
                       "one of: " + [&] {
                         std::string all;
                         for (const auto& p : presets) all += (all.empty() ? "" : ", ") + p;
                         return all;
                       }() + "; the preset the other keys override"});
    for (size_t k = 0; k < per_item[0].size(); ++k) {
      KeyDoc row = per_item[0][k];
      row.key = path + "[]" + row.key.substr(row.key.find(']') + 1);
      // Presets that differ are shown side by side.
      bool same = true;
      for (size_t i = 1; i < items.size(); ++i) same = same && per_item[i][k].default_value == row.default_value;
      if (!same && !presets.empty()) {
        row.default_value.clear();
        for (size_t i = 0; i < items.size(); ++i)
          row.default_value += (i ? "; " : "") + presets[i] + ": " + per_item[i][k].default_value;
      }
      rows_.push_back(row);
    }
  }
  void Items(const std::string& path, std::vector<worlds::SectionSpec>& v) { ItemRows(path, v, nullptr, {}); }
  void Items(const std::string& path, std::vector<worlds::ObstacleSpec>& v) { ItemRows(path, v, nullptr, {}); }
  void Items(const std::string& path, std::vector<worlds::PropSpec>& v) { ItemRows(path, v, nullptr, {}); }
  void Items(const std::string& path, std::vector<LidarSpec>& v) {
    ItemRows(path, v, "model", {"sick_lms291", "hokuyo_urg04lx"});
  }
  void Items(const std::string& path, std::vector<KinectSpec>& v) { ItemRows(path, v, "side", {"left", "right"}); }

  std::string prefix_;
  std::vector<KeyDoc>& rows_;
  Scenario& probe_;
};

// The intent of each top-level key, where the structs' own comments are.
const std::pair<const char*, const char*> kSections[] = {
    {"name", "The run's name (reports, the output folder). A file that does not set it is named after the file."},
    {"seed", "Seed of every random stream of the run; each stream (world, each sensor, the tracker) derives its own."},
    {"world", "The procedural world: terrain, trail, sections, vegetation, bridge, obstacles, props "
              "(`worlds/include/trail/worlds/world.hpp`, `objects.hpp`)."},
    {"light", "Sun, sky, twilight and night, headlights (`sim/include/trail/sim/renderer.hpp`, LightSpec)."},
    {"camera", "Seed 000's forward perspective camera and its effects stages (`camera.hpp`, `camera_effects.hpp`)."},
    {"fisheye", "Seed 001's downward fisheye stereo pair (`fisheye.hpp`, FisheyeRigSpec); off unless enabled."},
    {"kinects", "Seed 002's Kinect-style RGB-D cameras, each from the left or right preset (`kinect.hpp`)."},
    {"lidars", "Laser scanners, each from the SICK LMS 291 or Hokuyo URG-04LX preset (`lidar.hpp`)."},
    {"robot", "The Segway RMP 400 in Bullet (`robot.hpp`, RobotSpec)."},
    {"proprioception", "Wheel encoders and the yaw-rate gyro (`proprioception.hpp`)."},
    {"tracker", "Which tracker steers (`kind`), seed 000's triangle tracker's options "
                "(`tracker/include/trail/tracker/triangle_tracker.hpp`) and seed 001's arc tracker's (`tracker.arc`, "
                "`arc_tracker.hpp`)."},
    {"planner", "The planner that turns the estimate into (v, omega) (`triangle_planner.hpp`, PlannerOptions)."},
    {"run", "Stepping, failure rules, run mode and outputs (`sim/include/trail/sim/scenario.hpp`, RunSpec)."},
    {"expect", "What the run must achieve to pass (see Expectations below)."}};

}  // namespace

std::string ScenarioReference() {
  // The probe is a scenario of defaults (what a missing key gives) with
  // every optional part: the pair, both Kinects, both lidar presets, a
  // section, an obstacle and a prop.
  Scenario probe;
  probe.fisheye.enabled = true;
  probe.kinects = {KinectLeft(), KinectRight()};
  probe.lidars = {SickLms291(), HokuyoUrg04lx()};
  probe.world.sections = {worlds::SectionSpec{}};
  probe.world.sections[0].length_m = probe.world.trail.length_m;
  probe.world.obstacles = {worlds::ObstacleSpec{}};
  probe.world.props = {worlds::PropSpec{}};
  probe.world.props[0].mesh = "meshes/stump.obj";
  probe.Validate();
  std::vector<KeyDoc> rows;
  Documenter doc("", rows, probe);
  DescribeScenario(doc, probe);
  std::ostringstream md;
  md << "# Scenario reference\n\n"
        "Generated by `trailbed scenario-reference` from the scenario structs and their validation "
        "(`sim/src/scenario.cpp`); do not edit by hand: a test checks that this file matches the build.\n\n"
        "A scenario is a YAML map. Every key is optional and has the default below; an unknown key, a value of "
        "the wrong type or out of range is an error naming the file, the line, the key and what is allowed. "
        "Units are SI unless the key's suffix names another (`_deg`, `_hz`, `_mps`, ...). The *allowed* column "
        "is what the validation says of a value it cannot take.\n\n"
        "`include: BASE.yaml` (or a list of files) makes a file an override of its bases, named relative to the "
        "including file: maps merge key by key, any other value (a number, a list) replaces the base's. The "
        "structs' comments in the headers named below say what each key does.\n\n";
  std::string section;
  for (size_t i = 0; i < rows.size(); ++i) {
    const KeyDoc& r = rows[i];
    const std::string top = r.key.substr(0, r.key.find_first_of(".["));
    if (top != section) {
      section = top;
      md << "\n## `" << top << "`\n\n";
      for (const auto& [name, text] : kSections)
        if (top == name) md << text << "\n\n";
      md << "| key | type | default | unit | allowed |\n|---|---|---|---|---|\n";
    }
    std::string allowed = r.allowed;
    for (char& c : allowed)
      if (c == '|') c = '/';
    md << "| `" << r.key << "` | " << r.type << " | " << r.default_value << " | " << r.unit << " | " << allowed << " |\n";
  }
  md << "\n## Expectations\n\n"
        "`expect` maps a metric of the run's report to bounds, `{min: A}`, `{max: B}` or both; "
        "`failure_reason: [..]` lists the reasons the run may end with. A run that misses one exits with code 3 "
        "(`trailbed run`), and is a failure in `trailbed suite` (junit.xml, summary.html).\n\n"
        "| metric | meaning |\n|---|---|\n";
  const std::pair<const char*, const char*> meanings[] = {
      {"autonomous_distance_m", "arc length (m) driven on its own before the first failure"},
      {"total_autonomous_distance_m", "the sum over the segments between restarts (m)"},
      {"longest_segment_m", "the longest segment (m)"},
      {"interventions", "restarts (run.mode restarts or fixed_distance)"},
      {"interventions_per_km", "restarts per km of autonomous distance"},
      {"median_overlap", "median per-frame overlap of the estimate with the true trail, in [0, 1]"},
      {"trail_reported_fraction", "fraction of frames in which the tracker reported a trail"},
      {"odometry_drift_per_m", "wheel odometry's position error per metre driven"},
      {"sim_time_s", "simulated time (s) when the run ended"},
      {"frames", "tracker frames"},
      {"kinect_valid_depth_fraction", "mean valid-depth fraction of the Kinects' frames"},
      {"kinect_structure_weight_mean",
       "mean weight seed 002's tracker gave its structural cues (0: colour alone, 1: structure alone)"}};
  for (const std::string& metric : ExpectableMetrics()) {
    const char* meaning = "";
    for (const auto& [name, text] : meanings)
      if (metric == name) meaning = text;
    md << "| `" << metric << "` | " << meaning << " |\n";
  }
  md << "\n`failure_reason` names: ";
  for (size_t i = 0; i < FailureReasons().size(); ++i) md << (i ? ", " : "") << "`" << FailureReasons()[i] << "`";
  md << ".\n";
  return md.str();
}

const std::string& DefaultScenarioText() {
  static const std::string text(kDefaultScenarioYaml);
  return text;
}

Scenario DefaultScenario() { return ParseScenario(DefaultScenarioText(), "<embedded scenarios/default.yaml>"); }

}  // namespace trail::sim
