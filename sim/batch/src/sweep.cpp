#include "trail/batch/sweep.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "trail/batch/population.hpp"
#include "trail/common/inference.hpp"
#include "trail/report/plot.hpp"
#include "trail/scenario/load.hpp"
#include "trail/report/markup.hpp"
#include "trail/scenario/strict_yaml.hpp"
#include "trail/common/json_text.hpp"
#include "trail/common/output.hpp"
#include "trail/common/random.hpp"
#include "trail/common/text.hpp"

namespace trail::batch {

using report::Plot;
using report::PlotPng;
using report::PlotSeries;
using report::PlotSvg;
using scenario::LoadScenario;
using scenario::ResolvedScenarioYaml;
namespace fs = std::filesystem;
using scenario::strict::CheckKeys;
using scenario::strict::Scalar;
using scenario::strict::Slurp;
using scenario::strict::Where;
using common::WriteFileAtomically;

namespace {

bool IsNumber(const std::string& text, double* value = nullptr) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v)) return false;
  if (value) *value = v;
  return true;
}

// Sets `key` (dotted) to the node `value` in the YAML map `root`.
void SetNode(YAML::Node root, const std::string& key, const YAML::Node& value) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
  // (reset() rebinds a node; assigning one would overwrite what it refers to.)
  YAML::Node node;
  node.reset(root);
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    if (!node[parts[i]] || !node[parts[i]].IsMap()) node[parts[i]] = YAML::Node(YAML::NodeType::Map);
    YAML::Node child = node[parts[i]];
    node.reset(child);
  }
  node[parts.back()] = value;
}

// The node at dotted `key` of `root`, or an undefined node.
YAML::Node Lookup(const YAML::Node& root, const std::string& key) {
  std::stringstream ss(key);
  YAML::Node node;
  node.reset(root);
  for (std::string p; std::getline(ss, p, '.');) {
    const YAML::Node& lookup = node;  // a const lookup never inserts
    if (!node.IsMap() || !lookup[p]) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node child = lookup[p];
    node.reset(child);
  }
  return node;
}

// Sets `key` (dotted) to the scalar `value` in the YAML map `root`.
void SetKey(YAML::Node root, const std::string& key, const std::string& value) {
  SetNode(root, key, YAML::Load(value));  // a number stays a number, a name a string
}

std::string LastKeyPart(const std::string& key) { return key.substr(key.find_last_of('.') + 1); }

// A sweep point's mean over its seeds (its worlds) with a 95 % bootstrap
// interval over them, from a stream of the sweep's and the point's own;
// one seed gives the value itself as both ends.
common::Interval MeanInterval(const std::vector<std::pair<std::uint64_t, double>>& samples, const std::string& sweep,
                              int point) {
  std::vector<double> v;
  for (const auto& [seed, x] : samples) v.push_back(x);
  return MeanWithInterval(v, common::StreamSeed(common::StreamSeed(common::StreamSeed(1, "sweep"), sweep), std::to_string(point)));
}

}  // namespace

SweepSpec LoadSweep(const std::string& path) {
  const YAML::Node root = scenario::strict::LoadMap(path, "sweep");
  CheckKeys(root, path, "", {"name", "scenario", "metric", "design", "samples", "seed", "seeds", "parameters", "overrides"});
  SweepSpec spec;
  spec.file = path;
  spec.name = scenario::strict::OutputName(root, path);
  if (!root["scenario"]) throw common::InputError(path + ": key 'scenario' is required (the base scenario file)");
  spec.scenario = scenario::strict::ScenarioPath(root["scenario"], path, "scenario");
  if (root["metric"]) spec.metric = scenario::strict::Metric(root["metric"], path, "metric");
  if (root["design"]) {
    spec.design = Scalar<std::string>(root["design"], path, "design", "grid or random");
    if (spec.design != "grid" && spec.design != "random")
      throw common::InputError(Where(path, root["design"]) + ": key 'design': '" + spec.design + "' is not one of: grid, random");
  }
  if (root["samples"]) {
    spec.samples = Scalar<int>(root["samples"], path, "samples", "an integer");
    if (spec.samples < 1 || spec.samples > 100000)
      throw common::InputError(Where(path, root["samples"]) + ": key 'samples' must be in [1, 100000]");
  }
  if (root["seed"]) spec.seed = Scalar<std::uint64_t>(root["seed"], path, "seed", "a non-negative integer");
  if (root["seeds"]) spec.seeds = scenario::strict::Seeds(root["seeds"], path);
  const YAML::Node params = root["parameters"];
  if (!params || !params.IsSequence() || params.size() == 0)
    throw common::InputError(Where(path, params ? params : root) +
                        ": key 'parameters' must be a non-empty list of {key, values} or {key, range, steps}");
  for (size_t i = 0; i < params.size(); ++i) {
    const YAML::Node p = params[i];
    const std::string item = "parameters[" + std::to_string(i) + "]";
    if (!p.IsMap()) throw common::InputError(Where(path, p) + ": key '" + item + "' must be a map {key, values} or {key, range, steps}");
    CheckKeys(p, path, item + ".", {"key", "values", "range", "steps"});
    SweepParameter sp;
    if (!p["key"]) throw common::InputError(Where(path, p) + ": key '" + item + ".key' is required (a scenario key)");
    sp.key = Scalar<std::string>(p["key"], path, item + ".key", "a dotted scenario key");
    if (sp.key == "seed" || sp.key == "name" || sp.key == "include")
      throw common::InputError(Where(path, p["key"]) + ": key '" + item + ".key': '" + sp.key +
                          "' cannot be swept (the seeds have their own key)");
    if (p["values"] && p["range"])
      throw common::InputError(Where(path, p) + ": key '" + item + "' has both values and range: give one");
    if (p["values"]) {
      const YAML::Node v = p["values"];
      if (!v.IsSequence() || v.size() == 0)
        throw common::InputError(Where(path, v) + ": key '" + item + ".values' must be a non-empty list");
      for (const auto& n : v) sp.values.push_back(Scalar<std::string>(n, path, item + ".values", "a number or a name"));
    } else if (p["range"]) {
      const YAML::Node r = p["range"];
      if (!r.IsSequence() || r.size() != 2)
        throw common::InputError(Where(path, r) + ": key '" + item + ".range' must be [low, high]");
      sp.has_range = true;
      sp.lo = Scalar<double>(r[0], path, item + ".range", "a number");
      sp.hi = Scalar<double>(r[1], path, item + ".range", "a number");
      if (!(sp.lo < sp.hi)) throw common::InputError(Where(path, r) + ": key '" + item + ".range': low must be below high");
      if (p["steps"]) sp.steps = Scalar<int>(p["steps"], path, item + ".steps", "an integer");
      if (sp.steps < 2 || sp.steps > 1000)
        throw common::InputError(Where(path, p["steps"] ? p["steps"] : p) + ": key '" + item + ".steps' must be in [2, 1000]");
      for (int k = 0; k < sp.steps; ++k) sp.values.push_back(common::Label(sp.lo + (sp.hi - sp.lo) * k / (sp.steps - 1)));
    } else {
      throw common::InputError(Where(path, p) + ": key '" + item + "' needs values or range");
    }
    sp.numeric = std::all_of(sp.values.begin(), sp.values.end(), [](const std::string& v) { return IsNumber(v); });
    spec.parameters.push_back(sp);
  }
  if (root["overrides"]) spec.overrides = scenario::strict::Overrides(root["overrides"], path);
  // Every point's scenario is checked before anything runs (WriteSweepScenarios).
  return spec;
}

std::vector<SweepRun> PlanSweep(const SweepSpec& spec) {
  std::vector<std::vector<std::string>> points;
  if (spec.design == "grid") {
    points.push_back({});
    for (const SweepParameter& p : spec.parameters) {
      std::vector<std::vector<std::string>> next;
      for (const auto& partial : points)
        for (const std::string& v : p.values) {
          next.push_back(partial);
          next.back().push_back(v);
        }
      points = std::move(next);
    }
  } else {
    common::Rng rng(common::StreamSeed(spec.seed, "sweep/" + spec.name));
    for (int i = 0; i < spec.samples; ++i) {
      std::vector<std::string> point;
      for (const SweepParameter& p : spec.parameters) {
        if (p.has_range)
          point.push_back(common::Label(rng.Uniform(p.lo, p.hi)));
        else
          point.push_back(p.values[static_cast<size_t>(rng.Bits() % p.values.size())]);
      }
      points.push_back(point);
    }
  }
  std::vector<SweepRun> plan;
  for (size_t i = 0; i < points.size(); ++i)
    for (std::uint64_t seed : spec.seeds) {
      char name[160];
      std::snprintf(name, sizeof name, "%s_%03zu_s%llu", spec.name.c_str(), i, static_cast<unsigned long long>(seed));
      plan.push_back({name, static_cast<int>(i), points[i], seed});
    }
  return plan;
}

std::string WriteOverrideScenario(const std::string& base, const std::string& dir, const std::string& name,
                                  std::optional<std::uint64_t> seed,
                                  const std::vector<std::pair<std::string, std::string>>& keys,
                                  const std::string& overrides, const std::string& origin, const std::string& comment) {
  fs::create_directories(dir);
  YAML::Node root = overrides.empty() ? YAML::Node(YAML::NodeType::Map) : YAML::Load(overrides);
  std::optional<YAML::Node> resolved;  // the base with its includes, read when a key names a list item
  for (const auto& [key, value] : keys) {
    const size_t open = key.find('[');
    if (open == std::string::npos) {
      SetKey(root, key, value);
      continue;
    }
    // `list[i].rest`: an include replaces a list whole, so the override
    // carries the base's list (or its own) with item i changed.
    const size_t close = key.find(']', open);
    const std::string list_key = key.substr(0, open);
    const std::string rest = close != std::string::npos && close + 2 <= key.size() ? key.substr(close + 2) : "";
    const long index = std::strtol(key.c_str() + open + 1, nullptr, 10);
    if (!resolved) resolved = YAML::Load(ResolvedScenarioYaml(base));
    YAML::Node list = Lookup(root, list_key);
    if (!list || !list.IsSequence()) list = YAML::Clone(Lookup(*resolved, list_key));
    if (close == std::string::npos || rest.empty() || !list.IsSequence() || index < 0 ||
        index >= static_cast<long>(list.size()))
      throw common::InputError(origin + ": key '" + key + "': the scenario " + base + " has no item " +
                          std::to_string(index) + " in '" + list_key + "' (a list key is written list[i].key)");
    YAML::Node item = list[static_cast<size_t>(index)];
    SetKey(item, rest, value);
    SetNode(root, list_key, list);
  }
  root["name"] = name;
  if (seed) {
    // One world, this seed's: a run of a sweep, a tuning or a suite's
    // population is never a population itself.
    root["seed"] = *seed;
    SetKey(root, "population.worlds", "1");
    SetKey(root, "population.first_seed", std::to_string(*seed));
  }
  root.SetStyle(YAML::EmitterStyle::Block);  // its keys follow the include line
  YAML::Emitter e;
  e << root;
  const fs::path file = fs::path(dir) / (name + ".yaml");
  const std::string include = fs::relative(fs::absolute(base), fs::absolute(dir)).string();
  WriteFileAtomically(file, "# " + comment + "\ninclude: " + include + "\n" + e.c_str() + "\n");
  try {
    LoadScenario(file.string());
  } catch (const common::InputError& err) {
    throw common::InputError(origin + ": " + name + " is not a valid scenario: " + err.what());
  }
  return file.string();
}

std::vector<std::string> WriteSweepScenarios(const SweepSpec& spec, const std::vector<SweepRun>& plan,
                                             const std::string& dir) {
  std::vector<std::string> files;
  for (const SweepRun& run : plan) {
    std::vector<std::pair<std::string, std::string>> keys;
    for (size_t k = 0; k < spec.parameters.size(); ++k) keys.emplace_back(spec.parameters[k].key, run.values[k]);
    files.push_back(WriteOverrideScenario(spec.scenario, dir, run.name, run.seed, keys, spec.overrides, spec.file,
                                          "Written by `trailbed sweep " + spec.file + "`: point " +
                                              std::to_string(run.point) + ", seed " + std::to_string(run.seed) + "."));
  }
  return files;
}

std::vector<SuiteCase> RunSweep(const SweepSpec& spec, SuiteOptions suite,
                                const std::function<void(const SuiteProgress&)>& progress) {
  const std::vector<SweepRun> plan = PlanSweep(spec);
  common::ClaimOutput(suite.out_dir, "sweep");
  suite.command = "sweep";
  suite.inputs = WriteSweepScenarios(spec, plan, (fs::path(suite.out_dir) / "scenarios").string());
  nlohmann::json params = nlohmann::json::array();
  for (const SweepParameter& p : spec.parameters)
    params.push_back({{"key", p.key}, {"values", p.values}, {"numeric", p.numeric}});
  nlohmann::json runs = nlohmann::json::array();
  for (const SweepRun& r : plan) runs.push_back({{"name", r.name}, {"point", r.point}, {"values", r.values}, {"seed", r.seed}});
  WriteFileAtomically(fs::path(suite.out_dir) / "sweep_plan.json",
            common::JsonText(nlohmann::json{{"name", spec.name}, {"file", spec.file}, {"metric", std::string(specs::Info(spec.metric).name)}, {"design", spec.design},
                           {"parameters", params}, {"runs", runs}}));
  std::vector<SuiteCase> cases = RunSuite(suite, progress);
  WriteSweepReport(cases, suite.out_dir);
  return cases;
}

void WriteSweepReport(const std::vector<SuiteCase>& cases, const std::string& out_dir) {
  const fs::path out(out_dir);
  const nlohmann::json plan = nlohmann::json::parse(Slurp(out / "sweep_plan.json"));
  const std::string metric = plan["metric"].get<std::string>();
  std::map<std::string, const SuiteCase*> by_name;
  for (const SuiteCase& c : cases) by_name[c.name] = &c;
  // Per design point: its values and each seed's metric (runs that erred
  // or that this shard did not run have none).
  struct Point {
    std::vector<std::string> values;
    std::vector<std::pair<std::uint64_t, double>> samples;
    std::vector<std::string> errors;
  };
  std::map<int, Point> points;
  for (const auto& r : plan["runs"]) {
    Point& p = points[r["point"].get<int>()];
    p.values = r["values"].get<std::vector<std::string>>();
    const auto it = by_name.find(r["name"].get<std::string>());
    if (it == by_name.end()) continue;
    const SuiteCase& c = *it->second;
    if (c.report_json.empty()) {
      p.errors.push_back(c.name + ": " + c.message);
      continue;
    }
    const nlohmann::json report = nlohmann::json::parse(c.report_json);
    if (report.contains(metric) && report[metric].is_number())
      p.samples.push_back({r["seed"].get<std::uint64_t>(), report[metric].get<double>()});
  }
  const auto& params = plan["parameters"];
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& [index, p] : points) {
    nlohmann::json row = {{"point", index}, {"values", p.values}};
    nlohmann::json seeds = nlohmann::json::object();
    double sum = 0, lo = 1e300, hi = -1e300;
    for (const auto& [seed, v] : p.samples) {
      seeds[std::to_string(seed)] = v;
      sum += v;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    row["by_seed"] = seeds;
    if (!p.samples.empty()) {
      row["mean"] = sum / static_cast<double>(p.samples.size());
      row["min"] = lo;
      row["max"] = hi;
      const common::Interval ci = MeanInterval(p.samples, plan["name"].get<std::string>(), index);
      row["mean_lo"] = ci.lo;
      row["mean_hi"] = ci.hi;
    }
    if (!p.errors.empty()) row["errors"] = p.errors;
    rows.push_back(row);
  }

  // One plot per parameter: the metric's mean over seeds (bars: its 95 %
  // interval, dots: each seed) against it; for a grid, a line per
  // combination of the other parameters.
  std::string figures;
  for (size_t k = 0; k < params.size(); ++k) {
    const std::string key = params[k]["key"].get<std::string>();
    const bool numeric = params[k]["numeric"].get<bool>();
    const auto values = params[k]["values"].get<std::vector<std::string>>();
    Plot plot;
    plot.title = metric + " against " + key;
    plot.x_label = key;
    plot.y_label = metric;
    if (!numeric) plot.x_categories = values;
    std::map<std::string, PlotSeries> series;
    const bool grid = plan["design"] == "grid";
    for (const auto& [index, p] : points) {
      if (p.samples.empty()) continue;
      double x = 0;
      if (numeric)
        IsNumber(p.values[k], &x);
      else
        x = static_cast<double>(std::find(values.begin(), values.end(), p.values[k]) - values.begin());
      std::string label;
      for (size_t j = 0; grid && j < params.size(); ++j)
        if (j != k) label += (label.empty() ? "" : ", ") + LastKeyPart(params[j]["key"].get<std::string>()) + "=" + p.values[j];
      if (label.empty()) label = grid ? "mean of seeds" : "each point";
      PlotSeries& s = series[label];
      s.label = label;
      for (const auto& [seed, v] : p.samples) {
        s.sample_x.push_back(x);
        s.sample_y.push_back(v);
      }
      const common::Interval ci = MeanInterval(p.samples, plan["name"].get<std::string>(), index);
      s.x.push_back(x);
      s.y.push_back(ci.estimate);
      s.lo.push_back(ci.lo);
      s.hi.push_back(ci.hi);
    }
    for (auto& [label, s] : series) {
      // In x order, for the line.
      std::vector<size_t> order(s.x.size());
      for (size_t i = 0; i < order.size(); ++i) order[i] = i;
      const std::vector<double>& xs = s.x;  // (clang 14 cannot capture a structured binding)
      std::sort(order.begin(), order.end(), [&xs](size_t a, size_t b) { return xs[a] < xs[b]; });
      PlotSeries sorted = s;
      for (size_t i = 0; i < order.size(); ++i) {
        sorted.x[i] = s.x[order[i]];
        sorted.y[i] = s.y[order[i]];
        sorted.lo[i] = s.lo[order[i]];
        sorted.hi[i] = s.hi[order[i]];
      }
      sorted.lines = grid;
      plot.series.push_back(sorted);
    }
    const std::string stem = "plot_" + key;
    if (!cv::imwrite((out / (stem + ".png")).string(), PlotPng(plot)))
      throw std::runtime_error((out / (stem + ".png")).string() + ": cannot write");
    WriteFileAtomically(out / (stem + ".svg"), PlotSvg(plot));
    figures += "<figure><img src=\"" + stem + ".png\" alt=\"" + metric + " against " + key +
               "\"><figcaption><a href=\"" + stem + ".svg\">SVG</a></figcaption></figure>\n";
  }

  const nlohmann::json result = {{"name", plan["name"]}, {"metric", metric}, {"parameters", params}, {"points", rows}};
  WriteFileAtomically(out / "sweep.json", common::JsonText(result));
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>sweep " << plan["name"].get<std::string>()
    << "</title>\n<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}"
       "td,th{border:1px solid #bbb;padding:3px 8px}figure{display:inline-block;margin:1em}</style>\n</head>\n<body>\n"
    << "<h1>sweep " << report::markup::Escape(plan["name"].get<std::string>()) << "</h1>\n<p>" << metric << " over " << points.size()
    << " points; every run's outcome: <a href=\"summary.html\">summary</a>.</p>\n"
    << figures << "<table>\n<tr><th>point</th>";
  for (const auto& p : params) h << "<th>" << report::markup::Escape(p["key"].get<std::string>()) << "</th>";
  h << "<th>mean</th><th>95 % interval of the mean</th><th>min</th><th>max</th><th>by seed</th></tr>\n";
  for (const auto& row : rows) {
    h << "<tr><td>" << row["point"].get<int>() << "</td>";
    for (const auto& v : row["values"]) h << "<td>" << report::markup::Escape(v.get<std::string>()) << "</td>";
    auto cell = [&row](const char* k) { return row.contains(k) ? common::Label(row[k].get<double>()) : std::string("-"); };
    h << "<td>" << cell("mean") << "</td><td>" << cell("mean_lo") << " &ndash; " << cell("mean_hi") << "</td><td>"
      << cell("min") << "</td><td>" << cell("max") << "</td><td>";
    for (const auto& [seed, v] : row["by_seed"].items()) h << "s" << seed << ": " << common::Label(v.get<double>()) << " ";
    if (row.contains("errors")) h << "(" << row["errors"].size() << " errors)";
    h << "</td></tr>\n";
  }
  h << "</table>\n</body>\n</html>\n";
  WriteFileAtomically(out / "sweep.html", h.str());
}

std::vector<SuiteCase> MergeShards(const std::vector<std::string>& dirs, const std::string& out, bool* sweep) {
  const std::vector<SuiteCase> cases = MergeSuites(dirs, out);
  if (sweep) *sweep = false;
  for (const std::string& d : dirs) {
    const fs::path plan = fs::path(d) / "sweep_plan.json";
    if (!fs::is_regular_file(plan)) continue;
    if (fs::weakly_canonical(plan) != fs::weakly_canonical(fs::path(out) / "sweep_plan.json"))
      fs::copy_file(plan, fs::path(out) / "sweep_plan.json", fs::copy_options::overwrite_existing);
    WriteSweepReport(cases, out);
    if (sweep) *sweep = true;
    break;
  }
  return cases;
}

}  // namespace trail::batch
