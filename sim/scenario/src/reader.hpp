#pragma once
// Reads one YAML map of a scenario file into its spec struct (see keys.hpp),
// every error naming the file, the line, the key and what is allowed.
// Private to trail::scenario.

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "trail/common/text.hpp"
#include "trail/common/validation.hpp"
#include "keys.hpp"
#include "trail/specs/scenario.hpp"

namespace trail::scenario::detail {

using namespace trail::specs;
using common::InputError;

std::string Where(const std::string& source, const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  if (mark.line < 0) return source;
  return source + ":" + std::to_string(mark.line + 1);
}

using common::Join;

// Reads one YAML map into struct fields, remembering which keys it knows so
// that any other key is reported as unknown, with the allowed ones.
class Reader {
 public:
  Reader(const YAML::Node& node, std::string prefix, const std::string& source)
      : node_(node), prefix_(std::move(prefix)), source_(source) {
    if (node_ && !node_.IsNull() && !node_.IsMap())
      throw InputError(Where(source_, node_) + ": key '" + Trim(prefix_) +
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
        throw InputError(Where(source_, kv.first) + ": unknown key '" + prefix_ + key +
                            "' (allowed: " + Join(known_) + ")");
    }
  }

 private:
  static std::string Trim(const std::string& p) {
    return p.empty() ? "(top level)" : p.substr(0, p.size() - 1);
  }
  std::string Bad(const YAML::Node& n, const std::string& key, const char* expected) const {
    std::string text = n.IsScalar()     ? "'" + n.Scalar() + "'"
                       : n.IsSequence() ? "a list"
                       : n.IsMap()      ? "a map"
                                        : "null (~ or nothing)";
    return Where(source_, n) + ": key '" + key + "': value " + text + " is not " + expected;
  }
  void Parse(const YAML::Node& n, const std::string& key, double& out) const {
    if (!n.IsScalar()) throw InputError(Bad(n, key, "a number"));
    try {
      out = n.as<double>();
    } catch (const YAML::Exception&) {
      throw InputError(Bad(n, key, "a number"));
    }
    if (!std::isfinite(out)) throw InputError(Bad(n, key, "a finite number"));
  }
  void Parse(const YAML::Node& n, const std::string& key, int& out) const {
    double v = 0;
    Parse(n, key, v);
    if (v != std::floor(v) || std::abs(v) > 1e9) throw InputError(Bad(n, key, "an integer"));
    out = static_cast<int>(v);
  }
  void Parse(const YAML::Node& n, const std::string& key, std::uint64_t& out) const {
    if (!n.IsScalar()) throw InputError(Bad(n, key, "a non-negative integer"));
    try {
      out = n.as<std::uint64_t>();
    } catch (const YAML::Exception&) {
      throw InputError(Bad(n, key, "a non-negative integer"));
    }
  }
  void Parse(const YAML::Node& n, const std::string& key, bool& out) const {
    if (!n.IsScalar()) throw InputError(Bad(n, key, "true or false"));
    try {
      out = n.as<bool>();
    } catch (const YAML::Exception&) {
      throw InputError(Bad(n, key, "true or false"));
    }
  }
  void Parse(const YAML::Node& n, const std::string& key, std::string& out) const {
    if (!n.IsScalar()) throw InputError(Bad(n, key, "a string"));
    out = n.Scalar();
  }
  void Parse(const YAML::Node& n, const std::string& key, std::optional<double>& out) const {
    double v = 0;
    Parse(n, key, v);
    out = v;
  }
  // `robot_software.config`: any map, as JSON (numbers stay numbers, true
  // and false booleans, null null; everything else a string).
  static nlohmann::json AsJson(const YAML::Node& n) {
    if (n.IsMap()) {
      nlohmann::json j = nlohmann::json::object();
      for (const auto& kv : n) j[kv.first.as<std::string>()] = AsJson(kv.second);
      return j;
    }
    if (n.IsSequence()) {
      nlohmann::json j = nlohmann::json::array();
      for (const auto& item : n) j.push_back(AsJson(item));
      return j;
    }
    if (!n.IsScalar() || (n.Tag() != "!" && (n.Scalar() == "~" || n.Scalar() == "null"))) return nullptr;
    const std::string& text = n.Scalar();
    if (n.Tag() != "!") {
      if (text == "true") return true;
      if (text == "false") return false;
      try {
        size_t used = 0;
        const double v = std::stod(text, &used);
        if (used == text.size() && std::isfinite(v)) {
          if (v == std::floor(v) && std::abs(v) < 9e15 && text.find_first_of(".eE") == std::string::npos)
            return static_cast<long long>(v);
          return v;
        }
      } catch (const std::exception&) {
      }
    }
    return text;
  }
  void Parse(const YAML::Node& n, const std::string& key, PluginConfig& out) const {
    if (!n.IsMap()) throw InputError(Bad(n, key, "a map of settings (handed to the plugin as JSON)"));
    out.json = AsJson(n).dump();
  }
  // `expect`: a map of metric -> {min, max}, and failure_reason -> [reasons].
  void Parse(const YAML::Node& n, const std::string& key, Expectations& out) const {
    if (!n.IsMap()) throw InputError(Bad(n, key, "a map of metrics to bounds ({min, max})"));
    out = {};
    std::vector<std::string> metrics;
    for (const MetricInfo& m : Metrics()) metrics.emplace_back(m.name);
    for (const auto& kv : n) {
      const std::string metric = kv.first.as<std::string>();
      const std::string item = key + "." + metric;
      if (metric == "failure_reason") {
        const std::string allowed = "a list of reasons, each one of: " + Join(Names<FailureReason>());
        if (!kv.second.IsSequence()) throw InputError(Bad(kv.second, item, allowed.c_str()));
        for (const auto& reason : kv.second) {
          std::string name;
          Parse(reason, item, name);
          const std::optional<FailureReason> r = specs::Parse<FailureReason>(name);
          if (!r) throw InputError(Bad(reason, item, allowed.c_str()));
          out.failure_reasons.push_back(*r);
        }
        continue;
      }
      const std::optional<Metric> which = ParseMetric(metric);
      if (!which)
        throw InputError(Where(source_, kv.first) + ": unknown key '" + item + "' (allowed: failure_reason, " +
                         Join(metrics) + ")");
      if (!kv.second.IsMap()) throw InputError(Bad(kv.second, item, "a map {min, max}"));
      MetricBound bound{*which, std::nullopt, std::nullopt};
      Reader r(kv.second, item + ".", source_);
      r("min", bound.min);
      r("max", bound.max);
      r.Finish();
      if (!bound.min && !bound.max)
        throw InputError(Where(source_, kv.second) + ": key '" + item + "' needs min, max or both");
      if (bound.min && bound.max && *bound.min > *bound.max)
        throw InputError(Where(source_, kv.second) + ": key '" + item + "': min " + common::ValueText(*bound.min) +
                         " is above max " + common::ValueText(*bound.max));
      out.bounds.push_back(bound);
    }
  }
  // One of the named values of a specs enum.
  template <class E>
  void ParseNamed(const YAML::Node& n, const std::string& key, E& out) const {
    std::string name;
    Parse(n, key, name);
    const std::optional<E> value = specs::Parse<E>(name);
    if (!value) throw InputError(Bad(n, key, ("one of: " + Join(Names<E>())).c_str()));
    out = *value;
  }
  void Parse(const YAML::Node& n, const std::string& key, TrackerKind& out) const { ParseNamed(n, key, out); }
  void Parse(const YAML::Node& n, const std::string& key, RunMode& out) const { ParseNamed(n, key, out); }
  void Parse(const YAML::Node& n, const std::string& key, SkyModel& out) const { ParseNamed(n, key, out); }
  template <int N>
  void Parse(const YAML::Node& n, const std::string& key, Eigen::Matrix<double, N, 1>& out) const {
    const std::string what = "a list of " + std::to_string(N) + " numbers";
    if (!n.IsSequence() || n.size() != N) throw InputError(Bad(n, key, what.c_str()));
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
      throw InputError(Bad(n, key, "a 4x4 matrix (a list of 4 lists of 4 numbers)"));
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
      throw InputError(Bad(n, key, "a list [width, height] of integers"));
    out = cv::Size(static_cast<int>(v[0]), static_cast<int>(v[1]));
  }
  template <class E>
  void ParseEnum(const YAML::Node& n, const std::string& key, E& out, std::optional<E> (*parse)(std::string_view)) const {
    std::string name;
    Parse(n, key, name);
    const auto value = parse(name);
    if (!value) throw InputError(Bad(n, key, ("one of: " + worlds::AllowedNames<E>()).c_str()));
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
    throw InputError(Bad(n, key, "one of: equidistant, equisolid, kannala_brandt, scaramuzza"));
  }
  void Parse(const YAML::Node& n, const std::string& key, std::vector<double>& out) const {
    if (!n.IsSequence()) throw InputError(Bad(n, key, "a list of numbers"));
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
      throw InputError(Bad(n, key, "a list of sections ({type, length_m, material})"));
    out.clear();
    for (size_t i = 0; i < n.size(); ++i) {
      const std::string item = key + "[" + std::to_string(i) + "]";
      if (!n[i].IsMap()) throw InputError(Bad(n[i], item, "a map {type, length_m, material}"));
      worlds::SectionSpec sec;
      Reader r(n[i], item + ".", source_);
      DescribeItem(r, sec);
      r.Finish();
      if (!n[i]["type"]) throw InputError(Where(source_, n[i]) + ": key '" + item + ".type' is required (one of: " +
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
    if (!n.IsSequence()) throw InputError(Bad(n, key, (std::string("a list of ") + what).c_str()));
    out.clear();
    for (size_t i = 0; i < n.size(); ++i) {
      const std::string item = key + "[" + std::to_string(i) + "]";
      if (!n[i].IsMap()) throw InputError(Bad(n[i], item, what));
      T value;
      Reader r(n[i], item + ".", source_);
      describe(r, value);
      r.Finish();
      if (!n[i][required])
        throw InputError(Where(source_, n[i]) + ": key '" + item + "." + required + "' is required");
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
                  throw InputError(Where(source_, m) + ": key '" + key + "[].model': value '" + model +
                                      "' is not one of: sick_lms291, hokuyo_urg04lx");
                DescribeItem(r, l);
              });
  }
  // Each Kinect starts from the Kinect paper's left or right one; the other keys override it.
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
                  throw InputError(Where(source_, m) + ": key '" + key + "[].side': value '" + side +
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
      throw InputError(Bad(n, key, "one of: uniform, gaussian"));
  }

  YAML::Node node_;
  std::string prefix_;
  const std::string& source_;
  std::vector<std::string> known_;
};

}  // namespace trail::scenario::detail
