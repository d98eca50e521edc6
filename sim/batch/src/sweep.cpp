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
#include "trail/scenario/overrides.hpp"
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
  spec.parameters = scenario::ReadVariedKeys(params, path, "parameters");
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
    for (int i = 0; i < spec.samples; ++i) points.push_back(scenario::DrawValues(spec.parameters, rng));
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
        scenario::IsNumber(p.values[k], &x);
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
