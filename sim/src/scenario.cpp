#include "trail/sim/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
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
      r("type", sec.type);
      r("length_m", sec.length_m);
      r("material", sec.material);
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
              [](Reader& r, worlds::ObstacleSpec& o) {
                r("type", o.type);
                r("s_m", o.s_m);
                r("lateral_m", o.lateral_m);
                r("yaw_deg", o.yaw_deg);
                r("height_m", o.height_m);
                r("scale", o.scale);
              });
  }
  void Parse(const YAML::Node& n, const std::string& key, std::vector<worlds::PropSpec>& out) const {
    ParseList(n, key, out, "props ({mesh, s_m, lateral_m, yaw_deg, scale, solid_radius_m, solid_height_m, solid_box_m})",
              "mesh",
              [](Reader& r, worlds::PropSpec& p) {
                r("mesh", p.mesh);
                r("s_m", p.s_m);
                r("lateral_m", p.lateral_m);
                r("yaw_deg", p.yaw_deg);
                r("scale", p.scale);
                r("solid_radius_m", p.solid_radius_m);
                r("solid_height_m", p.solid_height_m);
                r("solid_box_m", p.solid_box_m);
              });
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
  v("footprint_m", r.footprint_m);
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
  v.Section("limits", [&](auto& l) {
    l("w_min", t.limits.w_min);
    l("w_max", t.limits.w_max);
    l("kappa_max", t.limits.kappa_max);
    l("dx_max", t.limits.dx_max);
    l("theta_max", t.limits.theta_max);
  });
  v.Section("textons", [&](auto& s) { DescribeTextons(s, t.textons); });
  v.Section("ground", [&](auto& g) {
    g("max_range_m", t.ground.max_range_m);
    g("forward_half_only", t.ground.forward_half_only);
    g("body_min", t.ground.body_min);
    g("body_max", t.ground.body_max);
  });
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
}

void Scenario::Validate() const {
  world.Validate();
  light.Validate();
  camera.Validate();
  robot.Validate();
  proprioception.Validate();
  tracker.Validate();
  if (tracker_kind != "triangle" && tracker_kind != "arc")
    throw std::invalid_argument("tracker.kind = '" + tracker_kind + "' is invalid: must be one of: triangle, arc");
  arc_tracker.Validate();
  if (tracker_kind == "arc" && !fisheye.enabled)
    throw std::invalid_argument("tracker.kind = 'arc' needs fisheye.enabled: true (it tracks on the left fisheye)");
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
  if (run.start_s_m + run.end_margin_m >= world.trail.length_m)
    throw std::invalid_argument("run.start_s_m = " + std::to_string(run.start_s_m) +
                                " is invalid: start_s_m + end_margin_m must be below world.trail.length_m");
}

Scenario ParseScenario(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(source + ":" + std::to_string(e.mark.line + 1) + ":" +
                        std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg);
  }
  if (root && !root.IsNull() && !root.IsMap())
    throw ScenarioError(source + ": a scenario must be a map of keys to values");
  Scenario s;
  Reader top(root, "", source);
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
    Describe(v, s.tracker);
    v.Section("arc", [&](auto& a) { Describe(a, s.arc_tracker); });
  });
  top.Section("planner", [&](auto& v) { Describe(v, s.planner); });
  top.Section("run", [&](auto& v) { Describe(v, s.run); });
  top.Finish();
  // Streams not given a seed of their own derive theirs from the scenario's.
  const bool world_seeded = root && root.IsMap() && root["world"] && root["world"].IsMap() &&
                            root["world"]["seed"];
  const bool tracker_seeded = root && root.IsMap() && root["tracker"] && root["tracker"].IsMap() &&
                              root["tracker"]["seed"];
  if (!world_seeded) s.world.seed = s.seed;
  if (!tracker_seeded) s.tracker.seed = worlds::StreamSeed(s.seed, "tracker");
  const bool arc_seeded = root && root.IsMap() && root["tracker"] && root["tracker"].IsMap() && root["tracker"]["arc"] &&
                          root["tracker"]["arc"].IsMap() && root["tracker"]["arc"]["seed"];
  if (!arc_seeded) s.arc_tracker.seed = worlds::StreamSeed(s.seed, "tracker/arc");
  try {
    s.Validate();
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(source + ": " + e.what());
  }
  return s;
}

Scenario LoadScenario(const std::string& path) {
  if (!std::filesystem::is_regular_file(path))
    throw ScenarioError(path + ": scenario file not found");
  std::ifstream in(path);
  if (!in) throw ScenarioError(path + ": cannot read scenario file");
  std::ostringstream text;
  text << in.rdbuf();
  Scenario s = ParseScenario(text.str(), path);
  // A prop's mesh path is relative to the scenario file, and must exist.
  const std::filesystem::path base = std::filesystem::path(path).parent_path();
  for (size_t i = 0; i < s.world.props.size(); ++i) {
    std::filesystem::path mesh(s.world.props[i].mesh);
    if (mesh.is_relative()) mesh = base / mesh;
    if (!std::filesystem::is_regular_file(mesh))
      throw ScenarioError(path + ": key 'world.props[" + std::to_string(i) + "].mesh': mesh file '" +
                          s.world.props[i].mesh + "' not found (looked for " + mesh.string() + ")");
    s.world.props[i].mesh = mesh.lexically_normal().string();
  }
  return s;
}

const std::string& DefaultScenarioText() {
  static const std::string text(kDefaultScenarioYaml);
  return text;
}

Scenario DefaultScenario() { return ParseScenario(DefaultScenarioText(), "<embedded scenarios/default.yaml>"); }

}  // namespace trail::sim
