#include "trail/scenario/load.hpp"

#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "keys.hpp"
#include "trail/common/text.hpp"

namespace trail::scenario {

using namespace detail;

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
    std::optional<common::ValidationError> error;
    try {
      probe_.Validate();
    } catch (const common::ValidationError& e) {
      error = e;
    }
    probe_.tracker.prior.kind = kind;
    value = good;
    if (!error) return "";
    std::string rule = error->rule();
    if (error->key().rfind(path, 0) != 0 && path.find("[]") == std::string::npos)
      rule += " (checked as " + error->key() + ")";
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
  std::string Allowed(const std::string& path, std::optional<double>& v) {
    return OrAny(Rejection(path, v, std::optional<double>(std::numeric_limits<double>::quiet_NaN())), "any number");
  }
  std::string Allowed(const std::string&, std::optional<worlds::Material>&) {
    return "one of: " + worlds::AllowedNames<worlds::Material>();
  }
  std::string Allowed(const std::string&, worlds::ObstacleType&) {
    return "one of: " + worlds::AllowedNames<worlds::ObstacleType>();
  }
  std::string Allowed(const std::string&, LensModel&) { return "one of: equidistant, equisolid, kannala_brandt, scaramuzza"; }
  std::string Allowed(const std::string&, tracker::TrianglePrior::Kind&) { return "one of: uniform, gaussian"; }
  template <class E>
  static std::string Named() {
    return "one of: " + common::Join(Names<E>());
  }
  std::string Allowed(const std::string&, TrackerKind&) { return Named<TrackerKind>(); }
  std::string Allowed(const std::string&, RunMode&) { return Named<RunMode>(); }
  std::string Allowed(const std::string&, SkyModel&) { return Named<SkyModel>(); }
  template <class T>
  std::string Allowed(const std::string&, std::vector<T>&) {
    return "a list of maps with the keys below";
  }
  std::string Allowed(const std::string&, Expectations&) { return "see Expectations below"; }
  std::string Allowed(const std::string&, PluginConfig&) { return "any map (handed to the plugin as JSON)"; }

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
  static std::string TypeOf(const PluginConfig&) { return "map"; }
  static std::string TypeOf(const std::optional<double>&) { return "number"; }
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
  static std::string Show(const std::optional<double>& v) { return v ? Format(*v) : "none"; }
  static std::string Show(worlds::ObstacleType v) { return "`" + std::string(worlds::Name(v)) + "`"; }
  static std::string Show(LensModel v) { return "`" + std::string(Name(v)) + "`"; }
  static std::string Show(TrackerKind v) { return "`" + std::string(Name(v)) + "`"; }
  static std::string Show(RunMode v) { return "`" + std::string(Name(v)) + "`"; }
  static std::string Show(SkyModel v) { return "`" + std::string(Name(v)) + "`"; }
  static std::string Show(tracker::TrianglePrior::Kind v) {
    return v == tracker::TrianglePrior::Kind::kUniform ? "`uniform`" : "`gaussian`";
  }
  template <class T>
  static std::string Show(const std::vector<T>&) {
    return "none";
  }
  static std::string Show(const Expectations&) { return "none"; }
  static std::string Show(const PluginConfig& c) { return "`" + c.json + "`"; }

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
    {"light", "Sun, sky, twilight and night, headlights (`sim/specs/include/trail/specs/light.hpp`, LightSpec)."},
    {"camera", "The forward perspective camera (the triangle tracker's) and its effects stages "
               "(`sim/specs/include/trail/specs/camera.hpp`)."},
    {"fisheye", "The downward fisheye stereo pair of the arc tracker's rig (`fisheye.hpp`, FisheyeRigSpec); off "
                "unless enabled."},
    {"kinects", "Kinect-style RGB-D cameras (the Kinect tracker's pair), each from the left or right preset "
                "(`kinect.hpp`)."},
    {"lidars", "Laser scanners, each from the SICK LMS 291 or Hokuyo URG-04LX preset (`lidar.hpp`)."},
    {"robot", "The Segway RMP 400 in Bullet (`robot.hpp`, RobotSpec)."},
    {"proprioception", "Wheel encoders and the yaw-rate gyro (`proprioception.hpp`)."},
    {"tracker", "Which robot software steers (`kind`), the triangle tracker's options "
                "(`tracker/include/trail/tracker/triangle_tracker.hpp`), the arc tracker's (`tracker.arc`, "
                "`arc_tracker.hpp`) and the Kinect tracker's (`tracker.kinect`, `kinect_tracker.hpp`)."},
    {"planner", "The planner that turns the estimate into (v, omega) (`triangle_planner.hpp`, PlannerOptions)."},
    {"robot_software", "Your own robot software in place of the built-in tracker of `tracker.kind`, on its "
                       "sensor: a plugin library and its settings (docs/your-robot-software.md)."},
    {"run", "Stepping, failure rules, run mode and outputs (`sim/specs/include/trail/specs/run.hpp`, RunSpec)."},
    {"population", "The worlds a suite runs the scenario on, and the fraction of them that must pass "
                   "(`run.hpp`, PopulationSpec; docs/validation.md)."},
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
  // The probe turns the pair on to document its keys; a scenario's default is off.
  for (KeyDoc& r : rows)
    if (r.key == "fisheye.enabled") r.default_value = Scenario{}.fisheye.enabled ? "true" : "false";
  std::ostringstream md;
  md << "# Scenario reference\n\n"
        "Generated by `trailbed scenario-reference` from the scenario structs and their validation "
        "(`sim/specs`, read by `sim/scenario`); do not edit by hand: a test checks that this file matches the build.\n\n"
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
  for (const MetricInfo& m : Metrics())
    md << "| `" << m.name << "` | " << m.meaning << (m.unit.empty() ? "" : " (" + std::string(m.unit) + ")") << " |\n";
  md << "\n`failure_reason` names: ";
  for (size_t i = 0; i < Names<FailureReason>().size(); ++i)
    md << (i ? ", " : "") << "`" << Names<FailureReason>()[i] << "`";
  md << ".\n";
  return md.str();
}

}  // namespace trail::scenario
