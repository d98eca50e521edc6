#include "trail/batch/tune.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "trail/report/markup.hpp"
#include "trail/scenario/load.hpp"
#include "trail/scenario/strict_yaml.hpp"
#include "trail/report/plot.hpp"
#include "trail/batch/population.hpp"
#include "trail/batch/sweep.hpp"
#include "trail/common/random.hpp"
#include "trail/common/json_text.hpp"
#include "trail/common/output.hpp"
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
using scenario::strict::Where;

namespace {

const std::vector<std::string> kAlgorithms{"bobyqa", "cobyla", "neldermead", "sbplx", "direct"};

nlopt::algorithm AlgorithmOf(const std::string& name) {
  if (name == "bobyqa") return nlopt::LN_BOBYQA;
  if (name == "cobyla") return nlopt::LN_COBYLA;
  if (name == "neldermead") return nlopt::LN_NELDERMEAD;
  if (name == "sbplx") return nlopt::LN_SBPLX;
  return nlopt::GN_DIRECT_L;
}

// A parameter's value as the scenario gets it.
std::string ValueText(const TuneParameter& p, double x) {
  return p.integer ? std::to_string(static_cast<long long>(std::llround(x))) : common::Label(x);
}

std::string StopReason(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "success";
    case nlopt::STOPVAL_REACHED: return "stop value reached";
    case nlopt::FTOL_REACHED: return "objective tolerance reached";
    case nlopt::XTOL_REACHED: return "parameter tolerance reached";
    case nlopt::MAXEVAL_REACHED: return "max_evaluations reached";
    case nlopt::MAXTIME_REACHED: return "time limit reached";
    default: return "stopped (" + std::to_string(static_cast<int>(r)) + ")";
  }
}

}  // namespace

std::string HoldoutLine(const TuneSpec& spec, const TuneResult& r) {
  if (!r.holdout) return "Not checked on held-out worlds (no holdout_seeds): the best may fit the tuning's own worlds.";
  const HoldoutCheck& h = *r.holdout;
  char line[400];
  std::snprintf(line, sizeof line,
                "On %d held-out runs (seeds %s): start %.4g, best %.4g, difference %+.4g [%+.4g, %+.4g], signed-rank "
                "p %.3g: %s",
                h.pairs, [&] {
                  std::string s;
                  for (std::uint64_t seed : spec.holdout_seeds) s += (s.empty() ? "" : ", ") + std::to_string(seed);
                  return s;
                }().c_str(),
                h.start_mean, h.best_mean, h.difference.estimate, h.difference.lo, h.difference.hi, h.p_value,
                h.confirmed ? "confirmed, tuned scenarios written."
                            : "not better on held-out worlds, so no tuned scenario is written.");
  return line;
}

namespace {

nlohmann::json HoldoutJson(const TuneSpec& spec, const TuneResult& r) {
  if (!r.holdout) return nullptr;
  const HoldoutCheck& h = *r.holdout;
  return {{"seeds", spec.holdout_seeds},
          {"runs", h.pairs},
          {"start_mean", h.start_mean},
          {"best_mean", h.best_mean},
          {"difference", {{"estimate", h.difference.estimate}, {"lo", h.difference.lo}, {"hi", h.difference.hi}}},
          {"p_value", h.p_value},
          {"confirmed", h.confirmed}};
}

}  // namespace

TuneSpec LoadTune(const std::string& path) {
  const YAML::Node root = scenario::strict::LoadMap(path, "tuning");
  CheckKeys(root, path, "",
            {"name", "scenarios", "seeds", "holdout_seeds", "objective", "algorithm", "max_evaluations", "tolerance",
             "parameters", "overrides"});
  TuneSpec spec;
  spec.file = path;
  spec.name = scenario::strict::OutputName(root, path);
  const YAML::Node scenarios = root["scenarios"];
  if (!scenarios || !scenarios.IsSequence() || scenarios.size() == 0)
    throw common::InputError(Where(path, scenarios ? scenarios : root) + ": key 'scenarios' must be a non-empty list of scenario files");
  for (size_t i = 0; i < scenarios.size(); ++i)
    spec.scenarios.push_back(scenario::strict::ScenarioPath(scenarios[i], path, "scenarios[" + std::to_string(i) + "]"));
  if (root["seeds"]) spec.seeds = scenario::strict::Seeds(root["seeds"], path);
  if (root["holdout_seeds"]) {
    spec.holdout_seeds = scenario::strict::Seeds(root["holdout_seeds"], path);
    for (std::uint64_t seed : spec.holdout_seeds)
      if (std::find(spec.seeds.begin(), spec.seeds.end(), seed) != spec.seeds.end())
        throw common::InputError(Where(path, root["holdout_seeds"]) + ": key 'holdout_seeds': seed " +
                                 std::to_string(seed) + " is also in 'seeds' (held-out worlds must be new to the tuning)");
  }
  if (root["objective"]) spec.objective = scenario::strict::Metric(root["objective"], path, "objective");
  if (root["algorithm"]) {
    spec.algorithm = Scalar<std::string>(root["algorithm"], path, "algorithm", "an algorithm name");
    if (std::find(kAlgorithms.begin(), kAlgorithms.end(), spec.algorithm) == kAlgorithms.end())
      throw common::InputError(Where(path, root["algorithm"]) + ": key 'algorithm': '" + spec.algorithm +
                          "' is not one of: " + scenario::strict::JoinNames(kAlgorithms));
  }
  if (root["max_evaluations"]) {
    spec.max_evaluations = Scalar<int>(root["max_evaluations"], path, "max_evaluations", "an integer");
    if (spec.max_evaluations < 1 || spec.max_evaluations > 10000)
      throw common::InputError(Where(path, root["max_evaluations"]) + ": key 'max_evaluations' must be in [1, 10000]");
  }
  if (root["tolerance"]) {
    spec.tolerance = Scalar<double>(root["tolerance"], path, "tolerance", "a number");
    if (!(spec.tolerance >= 0)) throw common::InputError(Where(path, root["tolerance"]) + ": key 'tolerance' must be >= 0");
  }
  const YAML::Node params = root["parameters"];
  if (!params || !params.IsSequence() || params.size() == 0)
    throw common::InputError(Where(path, params ? params : root) +
                        ": key 'parameters' must be a non-empty list of {key, start, min, max, integer}");
  for (size_t i = 0; i < params.size(); ++i) {
    const YAML::Node p = params[i];
    const std::string item = "parameters[" + std::to_string(i) + "]";
    if (!p.IsMap()) throw common::InputError(Where(path, p) + ": key '" + item + "' must be a map {key, start, min, max}");
    CheckKeys(p, path, item + ".", {"key", "start", "min", "max", "integer"});
    for (const char* required : {"key", "start", "min", "max"})
      if (!p[required]) throw common::InputError(Where(path, p) + ": key '" + item + "." + required + "' is required");
    TuneParameter tp;
    tp.key = Scalar<std::string>(p["key"], path, item + ".key", "a dotted scenario key");
    tp.start = Scalar<double>(p["start"], path, item + ".start", "a number");
    tp.min = Scalar<double>(p["min"], path, item + ".min", "a number");
    tp.max = Scalar<double>(p["max"], path, item + ".max", "a number");
    if (p["integer"]) tp.integer = Scalar<bool>(p["integer"], path, item + ".integer", "true or false");
    if (!(tp.min < tp.max && tp.start >= tp.min && tp.start <= tp.max))
      throw common::InputError(Where(path, p) + ": key '" + item + "': needs min < max and start in [min, max]");
    spec.parameters.push_back(tp);
  }
  if (root["overrides"]) spec.overrides = scenario::strict::Overrides(root["overrides"], path);
  return spec;
}

TuneResult Maximise(const std::vector<TuneParameter>& parameters, const std::string& algorithm, int max_evaluations,
                    double tolerance, const std::function<double(const std::vector<double>&)>& objective) {
  // The optimiser works on the unit box (every key scaled to [0, 1] over
  // its bounds), so that one step size suits keys of any unit.
  const size_t n = parameters.size();
  auto to_x = [&parameters](const std::vector<double>& u) {
    std::vector<double> x(u.size());
    for (size_t i = 0; i < u.size(); ++i)
      x[i] = parameters[i].min + std::clamp(u[i], 0.0, 1.0) * (parameters[i].max - parameters[i].min);
    return x;
  };
  TuneResult result;
  // A point already evaluated (NLopt's local methods begin at the start,
  // evaluated before them) is not run again.
  std::map<std::vector<double>, double> seen;
  nlopt::opt* running = nullptr;
  std::exception_ptr failure;
  auto f = [&](const std::vector<double>& u) {
    const std::vector<double> x = to_x(u);
    if (const auto it = seen.find(x); it != seen.end()) return it->second;
    if (static_cast<int>(result.history.size()) >= max_evaluations) {
      if (running) running->force_stop();
      return result.best_value;
    }
    if (failure) return result.best_value;
    TuneEvaluation e{x, 0, 0};
    try {
      e.value = objective(x);
    } catch (...) {
      // NLopt would swallow it (a generic failure): kept, the optimiser
      // stopped, and thrown again below (an interrupt, a bad scenario).
      failure = std::current_exception();
      if (running) running->force_stop();
      return result.best_value;
    }
    seen[x] = e.value;
    result.history.push_back(e);
    if (result.history.size() == 1 || e.value > result.best_value) {
      result.best_value = e.value;
      result.best_x = x;
    }
    return e.value;
  };
  std::vector<double> u(n);
  for (size_t i = 0; i < n; ++i) u[i] = (parameters[i].start - parameters[i].min) / (parameters[i].max - parameters[i].min);
  // The start first, whatever the algorithm (DIRECT begins at the centre).
  f(u);
  if (failure) std::rethrow_exception(failure);
  if (max_evaluations > 1) {
    // BOBYQA needs at least two dimensions; one key falls back to COBYLA.
    const nlopt::algorithm a = n < 2 && algorithm == "bobyqa" ? nlopt::LN_COBYLA : AlgorithmOf(algorithm);
    nlopt::opt opt(a, static_cast<unsigned>(n));
    opt.set_lower_bounds(std::vector<double>(n, 0.0));
    opt.set_upper_bounds(std::vector<double>(n, 1.0));
    opt.set_maxeval(max_evaluations);
    running = &opt;
    opt.set_initial_step(0.25);
    if (tolerance > 0) opt.set_ftol_abs(tolerance);
    opt.set_max_objective(
        [](const std::vector<double>& x, std::vector<double>&, void* data) {
          return (*static_cast<decltype(f)*>(data))(x);
        },
        &f);
    double value = 0;
    try {
      result.stopped_by = StopReason(opt.optimize(u, value));
    } catch (const nlopt::roundoff_limited&) {
      result.stopped_by = "round-off limited";
    } catch (const nlopt::forced_stop&) {
      result.stopped_by = "max_evaluations reached";
    } catch (const std::exception&) {
      if (!failure) throw;
    }
    if (failure) std::rethrow_exception(failure);
    if (static_cast<int>(result.history.size()) >= max_evaluations) result.stopped_by = "max_evaluations reached";
  } else {
    result.stopped_by = "max_evaluations reached";
  }
  return result;
}

TuneResult RunTune(const TuneSpec& spec, SuiteOptions suite,
                   const std::function<void(int, const TuneEvaluation&, double)>& progress) {
  const fs::path out(suite.out_dir);
  common::ClaimOutput(out, "tune");
  suite.command = "tune";
  // Every scenario is checked with the start values before the optimiser
  // starts (an unknown key is an error now, not at evaluation 7).
  auto write_seeds = [&spec](const std::vector<double>& x, const fs::path& dir, const std::vector<std::uint64_t>& seeds) {
    std::vector<std::pair<std::string, std::string>> keys;
    for (size_t i = 0; i < spec.parameters.size(); ++i) keys.emplace_back(spec.parameters[i].key, ValueText(spec.parameters[i], x[i]));
    std::vector<std::string> files;
    for (const std::string& scenario : spec.scenarios) {
      const std::string stem = fs::path(scenario).stem().string();
      for (std::uint64_t seed : seeds)
        files.push_back(WriteOverrideScenario(scenario, dir.string(), stem + "_s" + std::to_string(seed), seed, keys,
                                              spec.overrides, spec.file, "Written by `trailbed tune " + spec.file + "`."));
    }
    return files;
  };
  auto write_point = [&](const std::vector<double>& x, const fs::path& dir) { return write_seeds(x, dir, spec.seeds); };
  std::vector<double> start;
  for (const TuneParameter& p : spec.parameters) start.push_back(p.start);
  write_point(start, out / "evals" / "check");
  fs::remove_all(out / "evals" / "check");

  int evaluation = 0;
  double best_so_far = 0;
  std::vector<int> errors;
  const std::string objective_name(specs::Info(spec.objective).name);
  auto objective = [&](const std::vector<double>& x) {
    char name[32];
    std::snprintf(name, sizeof name, "%03d", evaluation);
    const fs::path dir = out / "evals" / name;
    SuiteOptions options = suite;
    common::ClaimOutput(dir, "tune");
    options.inputs = write_point(x, dir / "scenarios");
    options.out_dir = dir.string();
    const std::vector<SuiteCase> cases = RunSuite(options);
    double sum = 0;
    int failed = 0;
    for (const SuiteCase& c : cases) {
      if (c.report_json.empty()) {
        ++failed;
        continue;
      }
      const nlohmann::json r = nlohmann::json::parse(c.report_json);
      if (r.contains(objective_name) && r[objective_name].is_number()) sum += r[objective_name].get<double>();
    }
    const double value = sum / static_cast<double>(cases.size());
    errors.push_back(failed);
    best_so_far = evaluation == 0 ? value : std::max(best_so_far, value);
    if (progress) progress(evaluation, TuneEvaluation{x, value, failed}, best_so_far);
    ++evaluation;
    return value;
  };
  TuneResult result = Maximise(spec.parameters, spec.algorithm, spec.max_evaluations, spec.tolerance, objective);
  for (size_t i = 0; i < result.history.size() && i < errors.size(); ++i) result.history[i].errors = errors[i];

  // The best against the start on worlds the tuning never saw.
  if (!spec.holdout_seeds.empty()) {
    auto run_on_holdout = [&](const std::vector<double>& x, const std::string& which) {
      const fs::path dir = out / "holdout" / which;
      SuiteOptions options = suite;
      common::ClaimOutput(dir, "tune");
      options.inputs = write_seeds(x, dir / "scenarios", spec.holdout_seeds);
      options.out_dir = dir.string();
      std::map<std::string, double> values;
      for (const SuiteCase& c : RunSuite(options)) {
        double v = 0;  // an error scores 0, as in the tuning
        if (!c.report_json.empty()) {
          const nlohmann::json r = nlohmann::json::parse(c.report_json);
          if (r.contains(objective_name) && r[objective_name].is_number()) v = r[objective_name].get<double>();
        }
        values[c.name] = v;
      }
      return values;
    };
    const std::map<std::string, double> a = run_on_holdout(start, "start"), b = run_on_holdout(result.best_x, "best");
    HoldoutCheck check;
    std::vector<double> d;
    for (const auto& [name, va] : a)
      if (const auto it = b.find(name); it != b.end()) {
        d.push_back(it->second - va);
        check.start_mean += va;
        check.best_mean += it->second;
      }
    check.pairs = static_cast<int>(d.size());
    if (!d.empty()) {
      check.start_mean /= static_cast<double>(d.size());
      check.best_mean /= static_cast<double>(d.size());
      check.p_value = common::SignedRankTest(d).p_value;
      check.difference = MeanWithInterval(d, common::StreamSeed(common::StreamSeed(1, "tune/holdout"), spec.name));
      check.confirmed = check.p_value < 0.05 && check.difference.estimate > 0;
    }
    result.holdout = check;
  }
  const bool write_tuned = !result.holdout || result.holdout->confirmed;

  // The tuned scenarios, the history and its convergence curve.
  std::vector<std::pair<std::string, std::string>> best;
  for (size_t i = 0; i < spec.parameters.size(); ++i)
    best.emplace_back(spec.parameters[i].key, ValueText(spec.parameters[i], result.best_x[i]));
  nlohmann::json tuned = nlohmann::json::array();
  for (const std::string& scenario : spec.scenarios) {
    if (!write_tuned) break;
    const specs::Scenario s = LoadScenario(scenario);
    tuned.push_back(WriteOverrideScenario(scenario, (out / "tuned").string(), s.name + "_tuned", std::nullopt, best,
                                          spec.overrides, spec.file,
                                          "Tuned by `trailbed tune " + spec.file + "`: mean " + objective_name + " " +
                                              common::Label(result.best_value) + " (start " + common::Label(result.history[0].value) +
                                              ")."));
  }
  nlohmann::json history = nlohmann::json::array();
  Plot plot;
  plot.title = "tuning " + spec.name + " (" + spec.algorithm + ")";
  plot.x_label = "evaluation";
  plot.y_label = "mean " + objective_name;
  PlotSeries each{"each evaluation", {}, {}, {}, {}, {}, {}, false}, so_far{"best so far", {}, {}, {}, {}, {}, {}, true};
  double running = 0;
  for (size_t i = 0; i < result.history.size(); ++i) {
    const TuneEvaluation& e = result.history[i];
    nlohmann::json values = nlohmann::json::object();
    for (size_t k = 0; k < spec.parameters.size(); ++k) values[spec.parameters[k].key] = e.x[k];
    history.push_back({{"evaluation", i}, {"values", values}, {"objective", e.value}, {"errors", e.errors}});
    running = i == 0 ? e.value : std::max(running, e.value);
    each.x.push_back(static_cast<double>(i));
    each.y.push_back(e.value);
    so_far.x.push_back(static_cast<double>(i));
    so_far.y.push_back(running);
  }
  plot.series = {each, so_far};
  if (!cv::imwrite((out / "convergence.png").string(), PlotPng(plot)))
    throw std::runtime_error((out / "convergence.png").string() + ": cannot write");
  common::WriteFileAtomically(out / "convergence.svg", PlotSvg(plot));
  nlohmann::json best_values = nlohmann::json::object();
  for (size_t k = 0; k < spec.parameters.size(); ++k) best_values[spec.parameters[k].key] = result.best_x[k];
  const nlohmann::json summary = {{"name", spec.name},
                                  {"objective", objective_name},
                                  {"algorithm", spec.algorithm},
                                  {"start_value", result.history[0].value},
                                  {"best_value", result.best_value},
                                  {"best", best_values},
                                  {"evaluations", result.history.size()},
                                  {"stopped_by", result.stopped_by},
                                  {"tuned_scenarios", tuned},
                                  {"holdout", HoldoutJson(spec, result)},
                                  {"history", history}};
  common::WriteFileAtomically(out / "tune.json", common::JsonText(summary));
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>tuning " << spec.name
    << "</title>\n<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}"
       "td,th{border:1px solid #bbb;padding:3px 8px}</style>\n</head>\n<body>\n<h1>tuning "
    << spec.name << "</h1>\n<p>Mean " << objective_name << " over " << spec.scenarios.size() << " scenarios x "
    << spec.seeds.size() << " seeds: start " << common::Label(result.history[0].value) << ", best "
    << common::Label(result.best_value) << " after " << result.history.size() << " evaluations (" << spec.algorithm << ", "
    << result.stopped_by << ").</p>\n<p>" << report::markup::Escape(HoldoutLine(spec, result))
    << "</p>\n<img src=\"convergence.png\" alt=\"convergence\">\n<table>\n<tr><th>evaluation</th>";
  for (const TuneParameter& p : spec.parameters) h << "<th>" << report::markup::Escape(p.key) << "</th>";
  h << "<th>objective</th></tr>\n";
  for (size_t i = 0; i < result.history.size(); ++i) {
    h << "<tr><td>" << i << "</td>";
    for (double v : result.history[i].x) h << "<td>" << common::Label(v) << "</td>";
    h << "<td>" << common::Label(result.history[i].value) << "</td></tr>\n";
  }
  h << "</table>\n</body>\n</html>\n";
  common::WriteFileAtomically(out / "tune.html", h.str());
  return result;
}

}  // namespace trail::batch
