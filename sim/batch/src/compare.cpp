#include "trail/batch/compare.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>

#include "trail/batch/suite.hpp"
#include "trail/common/files.hpp"
#include "trail/common/json_text.hpp"
#include "trail/common/output.hpp"
#include "trail/common/random.hpp"
#include "trail/common/validation.hpp"
#include "trail/report/markup.hpp"

namespace trail::batch {
namespace fs = std::filesystem;
namespace {

constexpr double kNoValue = std::numeric_limits<double>::quiet_NaN();
constexpr double kUnbounded = std::numeric_limits<double>::infinity();

// The standard normal quantile, by bisection on erfc (exact enough for a
// power calculation; no library of the bed's has one).
double NormalQuantile(double p) {
  double lo = -40, hi = 40;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double JsonNumber(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : kNoValue;
}

WorldRun WorldFromJson(const nlohmann::json& j) {
  WorldRun w;
  w.name = j.at("name").get<std::string>();
  w.seed = j.at("seed").get<std::uint64_t>();
  w.status = j.at("status").get<std::string>();
  w.has_report = j.contains("first_failure_m") && j["first_failure_m"].is_number();
  if (!w.has_report) return w;
  w.first_failure_m = j["first_failure_m"].get<double>();
  w.failed = j.at("failed").get<bool>();
  w.driven_m = JsonNumber(j, "driven_m");
  w.interventions = j.at("interventions").get<int>();
  w.unaided = j.at("unaided").get<bool>();
  w.median_overlap = JsonNumber(j, "median_overlap");
  w.median_abs_lateral_m = JsonNumber(j, "median_abs_lateral_m");
  w.median_abs_heading_error_deg = JsonNumber(j, "median_abs_heading_error_deg");
  return w;
}

std::string Escaped(const std::string& text) { return report::markup::Escape(text); }

std::string Decimals(double v, int digits) {
  if (std::isnan(v)) return "";
  if (std::isinf(v)) return v > 0 ? "&infin;" : "-&infin;";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

nlohmann::json JsonOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

// Scatter of each world's first failure: base on x, candidate on y.
std::string ScatterSvg(const ScenarioComparison& s) {
  const int size = 260, margin = 40;
  std::map<std::uint64_t, double> base;
  for (const WorldRun& w : s.base.runs)
    if (w.has_report) base[w.seed] = w.first_failure_m;
  double longest = 1;
  std::vector<std::pair<double, double>> points;
  for (const WorldRun& w : s.candidate.runs)
    if (w.has_report && base.count(w.seed)) {
      points.emplace_back(base[w.seed], w.first_failure_m);
      longest = std::max({longest, base[w.seed], w.first_failure_m});
    }
  const double plot = size - 2 * margin;
  auto px = [&](double v) { return margin + plot * v / longest; };
  auto py = [&](double v) { return size - margin - plot * v / longest; };
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(1);
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << size << "\" height=\"" << size
    << "\" font-family=\"sans-serif\" font-size=\"11\">\n";
  o << "<rect x=\"" << margin << "\" y=\"" << margin << "\" width=\"" << plot << "\" height=\"" << plot
    << "\" fill=\"none\" stroke=\"#888\"/>\n";
  o << "<line x1=\"" << px(0) << "\" y1=\"" << py(0) << "\" x2=\"" << px(longest) << "\" y2=\"" << py(longest)
    << "\" stroke=\"#bbb\" stroke-dasharray=\"4 3\"/>\n";
  for (const auto& [a, b] : points)
    o << "<circle cx=\"" << px(a) << "\" cy=\"" << py(b) << "\" r=\"3.5\" fill=\"#2a6ebb\" fill-opacity=\"0.7\"/>\n";
  o << "<text x=\"" << size / 2 << "\" y=\"" << size - 8 << "\" text-anchor=\"middle\">base: first failure (m)</text>\n";
  o << "<text x=\"12\" y=\"" << size / 2 << "\" text-anchor=\"middle\" transform=\"rotate(-90 12 " << size / 2
    << ")\">candidate (m)</text>\n";
  o << "<text x=\"" << margin << "\" y=\"" << margin - 6 << "\">0 &ndash; " << Decimals(longest, 0) << " m</text>\n";
  o << "</svg>\n";
  return o.str();
}

}  // namespace

std::vector<PopulationSummary> ReadPopulations(const std::string& suite_dir) {
  fs::path file = fs::path(suite_dir) / "baseline.json";
  if (!fs::is_regular_file(file)) file = fs::path(suite_dir) / "summary.json";
  if (!fs::is_regular_file(file))
    throw common::InputError(suite_dir + ": neither summary.json nor baseline.json found (not the output folder of "
                             "a finished suite, nor a baseline)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(common::ReadFile(file));
  } catch (const nlohmann::json::exception& e) {
    throw common::InputError(file.string() + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object() || !j.contains("populations") || !j["populations"].is_array())
    throw common::InputError(file.string() +
                             ": key 'populations' missing (a summary of an older trailbed; run the suite again)");
  std::vector<PopulationSummary> out;
  try {
    for (const auto& p : j["populations"]) {
      std::vector<WorldRun> runs;
      for (const auto& w : p.at("per_world")) runs.push_back(WorldFromJson(w));
      out.push_back(Summarise(p.at("name").get<std::string>(), p.at("file").get<std::string>(), runs,
                              p.at("pass_fraction_required").get<double>()));
    }
  } catch (const nlohmann::json::exception& e) {
    throw common::InputError(file.string() + ": key 'populations' is not a suite's (" + e.what() + ")");
  }
  return out;
}

void WriteBaseline(const std::vector<SuiteCase>& cases, const std::string& dir, const nlohmann::json& provenance) {
  nlohmann::json populations = nlohmann::json::array();
  for (const PopulationSummary& p : Populations(cases)) {
    nlohmann::json j = ToJson(p);
    populations.push_back({{"name", j["name"]},
                           {"file", fs::path(p.file).filename().string()},
                           {"status", j["status"]},
                           {"pass_fraction_required", j["pass_fraction_required"]},
                           {"per_world", j["per_world"]}});
  }
  common::OutputFolder folder(dir, "baseline");
  common::WriteFileAtomically(folder.path() / "baseline.json",
                              common::JsonText({{"provenance", provenance}, {"populations", populations}}));
  folder.Commit();
}

namespace {

// One metric's paired values compared: means, the differences' scatter,
// the signed-rank test and the bootstrap interval of the mean difference.
MetricComparison Paired(const PairedMetric& m, const std::vector<double>& a, const std::vector<double>& b,
                        std::uint64_t seed) {
  MetricComparison mc;
  mc.metric = m.name;
  mc.unit = m.unit;
  mc.higher_is_better = m.higher_is_better;
  mc.resolution = m.resolution;
  mc.n = static_cast<int>(a.size());
  if (mc.n == 0) return mc;
  std::vector<double> d(a.size());
  double sum_a = 0, sum_b = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    d[i] = b[i] - a[i];
    sum_a += a[i];
    sum_b += b[i];
  }
  mc.base_mean = sum_a / mc.n;
  mc.candidate_mean = sum_b / mc.n;
  if (mc.n > 1) {
    const double mean = (sum_b - sum_a) / mc.n;
    double ss = 0;
    for (double x : d) ss += (x - mean) * (x - mean);
    mc.sd_difference = std::sqrt(ss / (mc.n - 1));
  }
  const common::SignedRankResult t = common::SignedRankTest(d);
  mc.differing = t.n;
  mc.p_value = t.p_value;
  mc.median_difference = t.median;
  mc.mean_difference = MeanWithInterval(d, seed);
  return mc;
}

double StandardDeviation(const std::vector<double>& v) {
  if (v.size() < 2) return 0;
  double mean = 0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double ss = 0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / static_cast<double>(v.size() - 1));
}

}  // namespace

Comparison Compare(const std::vector<PopulationSummary>& base, const std::vector<PopulationSummary>& candidate,
                   double alpha) {
  if (!(alpha > 0 && alpha < 1))
    throw common::InputError("--alpha = " + common::ValueText(alpha) + " is invalid: must be in (0, 1)");
  Comparison out;
  out.alpha = alpha;
  const std::vector<PairedMetric>& metrics = PairedMetrics();
  const std::uint64_t root = common::StreamSeed(1, "compare");
  // Per metric, every scenario's values in units of its scale.
  std::vector<std::vector<double>> pooled_a(metrics.size()), pooled_b(metrics.size());
  std::map<std::string, const PopulationSummary*> by_name;
  for (const PopulationSummary& p : candidate) by_name[p.name] = &p;
  for (const PopulationSummary& b : base) {
    const auto it = by_name.find(b.name);
    if (it == by_name.end()) {
      out.unmatched.push_back(b.name + " (only in the base)");
      continue;
    }
    const PopulationSummary& c = *it->second;
    by_name.erase(it);
    ScenarioComparison s;
    s.name = b.name;
    s.base = b;
    s.candidate = c;
    s.base_status = b.status;
    s.candidate_status = c.status;
    std::map<std::uint64_t, const WorldRun*> cand;
    for (const WorldRun& w : c.runs) cand[w.seed] = &w;
    std::vector<std::pair<const WorldRun*, const WorldRun*>> pairs;
    for (const WorldRun& w : b.runs) {
      const auto m = cand.find(w.seed);
      if (m == cand.end()) {
        s.unpaired.push_back(w.name + " (only in the base)");
        continue;
      }
      pairs.emplace_back(&w, m->second);
      cand.erase(m);
    }
    for (const auto& [seed, w] : cand) s.unpaired.push_back(w->name + " (only in the candidate)");
    s.paired = static_cast<int>(pairs.size());
    for (const auto& [wb, wc] : pairs) {
      s.base_errors += wb->status == "error";
      s.candidate_errors += wc->status == "error";
    }
    for (size_t k = 0; k < metrics.size(); ++k) {
      std::vector<double> a, v;
      for (const auto& [wb, wc] : pairs) {
        const double va = PairedValue(*wb, metrics[k].name), vb = PairedValue(*wc, metrics[k].name);
        if (!std::isfinite(va) || !std::isfinite(vb)) continue;
        a.push_back(va);
        v.push_back(vb);
      }
      if (a.empty()) continue;
      s.metrics.push_back(Paired(metrics[k], a, v, common::StreamSeed(common::StreamSeed(root, b.name), metrics[k].name)));
      std::vector<double> both = a;
      both.insert(both.end(), v.begin(), v.end());
      const double scale = std::max(metrics[k].resolution, StandardDeviation(both));
      for (size_t i = 0; i < a.size(); ++i) {
        pooled_a[k].push_back(a[i] / scale);
        pooled_b[k].push_back(v[i] / scale);
      }
    }
    out.scenarios.push_back(std::move(s));
  }
  for (const auto& [name, p] : by_name) out.unmatched.push_back(name + " (only in the candidate)");
  // Pooled only across several scenarios (for one it is that scenario's
  // test again); its means are in no unit a person reads, so not shown.
  for (size_t k = 0; k < metrics.size() && out.scenarios.size() > 1; ++k)
    if (!pooled_a[k].empty()) {
      MetricComparison m = Paired(metrics[k], pooled_a[k], pooled_b[k],
                                  common::StreamSeed(common::StreamSeed(root, "overall"), metrics[k].name));
      m.unit = "scale";
      m.resolution = 0.2;
      m.base_mean = m.candidate_mean = kNoValue;
      out.overall.push_back(m);
    }

  std::vector<MetricComparison*> tests;
  for (MetricComparison& m : out.overall) tests.push_back(&m);
  for (ScenarioComparison& s : out.scenarios)
    for (MetricComparison& m : s.metrics) tests.push_back(&m);
  out.tests = static_cast<int>(tests.size());
  int paired = 0;
  for (const ScenarioComparison& s : out.scenarios) paired += s.paired;
  if (paired == 0)
    throw common::InputError("no scenario has a world run by both the base and the candidate (nothing to compare)");
  std::vector<double> p_values;
  for (const MetricComparison* m : tests) p_values.push_back(m->p_value);
  const std::vector<double> adjusted = p_values.empty() ? std::vector<double>() : common::HolmAdjust(p_values);
  // The strictest level of Holm's steps, for the detectable effect.
  const double strictest = alpha / std::max(1, out.tests);
  const double z = NormalQuantile(1 - strictest / 2) + NormalQuantile(0.8);
  for (size_t k = 0; k < tests.size(); ++k) {
    MetricComparison& m = *tests[k];
    m.p_adjusted = adjusted[k];
    double shift = m.median_difference != 0 ? m.median_difference : m.mean_difference.estimate;
    if (!m.higher_is_better) shift = -shift;
    if (m.p_adjusted < alpha && shift != 0) {
      if (std::abs(shift) >= m.resolution)
        m.verdict = shift > 0 ? "better" : "worse";
      else
        m.below_resolution = true;
    }
    // A signed-rank test of n differences cannot give p below 2 / 2^n.
    m.detectable = std::ldexp(2.0, -m.n) > strictest ? kUnbounded
                                                     : z * m.sd_difference / std::sqrt(static_cast<double>(m.n));
  }
  auto verdict_of = [](const std::vector<MetricComparison>& ms) {
    bool worse = false, better = false;
    for (const MetricComparison& m : ms) {
      worse |= m.verdict == "worse";
      better |= m.verdict == "better";
    }
    return std::string(worse ? "worse" : better ? "better" : "same");
  };
  bool any_worse = verdict_of(out.overall) == "worse", any_better = verdict_of(out.overall) == "better";
  for (ScenarioComparison& s : out.scenarios) {
    s.verdict = s.candidate_errors > s.base_errors ? "worse" : verdict_of(s.metrics);
    any_worse |= s.verdict == "worse";
    any_better |= s.verdict == "better";
  }
  out.verdict = any_worse ? "worse" : any_better ? "better" : "same";
  return out;
}

std::vector<DetectionRate> DetectionByPopulation(const std::vector<PopulationSummary>& base,
                                                 const std::vector<PopulationSummary>& candidate,
                                                 const std::vector<int>& sizes, int draws, double alpha) {
  if (draws < 1) throw common::InputError("--draws = " + std::to_string(draws) + " is invalid: must be at least 1");
  // Each scenario's paired seeds, as Compare pairs them.
  std::map<std::string, const PopulationSummary*> by_name;
  for (const PopulationSummary& p : candidate) by_name[p.name] = &p;
  struct Pairing {
    const PopulationSummary* base;
    const PopulationSummary* candidate;
    std::vector<std::uint64_t> seeds;
  };
  std::vector<Pairing> pairings;
  size_t fewest = std::numeric_limits<size_t>::max();
  for (const PopulationSummary& b : base) {
    const auto it = by_name.find(b.name);
    if (it == by_name.end()) continue;
    Pairing p{&b, it->second, {}};
    for (const WorldRun& w : b.runs)
      for (const WorldRun& c : it->second->runs)
        if (c.seed == w.seed) {
          p.seeds.push_back(w.seed);
          break;
        }
    fewest = std::min(fewest, p.seeds.size());
    pairings.push_back(std::move(p));
  }
  if (pairings.empty())
    throw common::InputError("no scenario has a world run by both the base and the candidate (nothing to compare)");
  auto subset = [](const PopulationSummary& p, const std::vector<std::uint64_t>& seeds) {
    PopulationSummary s;
    s.name = p.name;
    s.file = p.file;
    s.status = p.status;
    for (const WorldRun& w : p.runs)
      if (std::find(seeds.begin(), seeds.end(), w.seed) != seeds.end()) s.runs.push_back(w);
    s.worlds = static_cast<int>(s.runs.size());
    return s;
  };
  std::vector<DetectionRate> out;
  const std::uint64_t root = common::StreamSeed(1, "detection");
  for (int n : sizes) {
    if (n < 2 || static_cast<size_t>(n) > fewest)
      throw common::InputError("--power " + std::to_string(n) + " is invalid: must be in [2, " +
                               std::to_string(fewest) + "] (the fewest worlds any scenario pairs)");
    DetectionRate r;
    r.worlds = n;
    bool every = true;
    for (const Pairing& p : pairings) every &= p.seeds.size() == static_cast<size_t>(n);
    r.draws = every ? 1 : draws;
    std::vector<std::pair<int, int>> counts(pairings.size());
    const std::vector<PairedMetric>& metrics = PairedMetrics();
    std::vector<std::pair<int, int>> by_metric(metrics.size());
    int worse = 0, better = 0;
    for (int d = 0; d < r.draws; ++d) {
      common::Rng rng(common::StreamSeed(common::StreamSeed(root, std::to_string(n)), std::to_string(d)));
      std::vector<PopulationSummary> a, b;
      for (const Pairing& p : pairings) {
        // A partial Fisher-Yates shuffle: the first n seeds are the draw.
        std::vector<std::uint64_t> seeds = p.seeds;
        for (int k = 0; k < n; ++k) {
          const size_t j = static_cast<size_t>(k) +
                           static_cast<size_t>(rng.Uniform() * static_cast<double>(seeds.size() - static_cast<size_t>(k)));
          std::swap(seeds[static_cast<size_t>(k)], seeds[std::min(j, seeds.size() - 1)]);
        }
        seeds.resize(static_cast<size_t>(n));
        a.push_back(subset(*p.base, seeds));
        b.push_back(subset(*p.candidate, seeds));
      }
      const Comparison c = Compare(a, b, alpha);
      worse += c.verdict == "worse";
      better += c.verdict == "better";
      for (size_t k = 0; k < c.scenarios.size(); ++k) {
        counts[k].first += c.scenarios[k].verdict == "worse";
        counts[k].second += c.scenarios[k].verdict == "better";
      }
      for (size_t k = 0; k < metrics.size(); ++k) {
        bool is_worse = false, is_better = false;
        auto look = [&](const std::vector<MetricComparison>& ms) {
          for (const MetricComparison& mc : ms)
            if (mc.metric == metrics[k].name) {
              is_worse |= mc.verdict == "worse";
              is_better |= mc.verdict == "better";
            }
        };
        look(c.overall);
        for (const ScenarioComparison& sc : c.scenarios) look(sc.metrics);
        by_metric[k].first += is_worse;
        by_metric[k].second += is_better;
      }
    }
    r.worse = static_cast<double>(worse) / r.draws;
    r.better = static_cast<double>(better) / r.draws;
    for (size_t k = 0; k < pairings.size(); ++k)
      r.scenarios.push_back({pairings[k].base->name,
                             {static_cast<double>(counts[k].first) / r.draws,
                              static_cast<double>(counts[k].second) / r.draws}});
    for (size_t k = 0; k < metrics.size(); ++k)
      r.metrics.push_back({metrics[k].name,
                           {static_cast<double>(by_metric[k].first) / r.draws,
                            static_cast<double>(by_metric[k].second) / r.draws}});
    out.push_back(std::move(r));
  }
  return out;
}

nlohmann::json ToJson(const std::vector<DetectionRate>& rates) {
  nlohmann::json out = nlohmann::json::array();
  for (const DetectionRate& r : rates) {
    nlohmann::json scenarios = nlohmann::json::array();
    for (const auto& [name, wb] : r.scenarios)
      scenarios.push_back({{"name", name}, {"worse", wb.first}, {"better", wb.second}});
    nlohmann::json metrics = nlohmann::json::array();
    for (const auto& [name, wb] : r.metrics)
      metrics.push_back({{"name", name}, {"worse", wb.first}, {"better", wb.second}});
    out.push_back({{"worlds", r.worlds}, {"draws", r.draws}, {"worse", r.worse}, {"better", r.better},
                   {"scenarios", scenarios}, {"metrics", metrics}});
  }
  return out;
}

std::string DetectionText(const std::vector<DetectionRate>& rates) {
  std::ostringstream o;
  o << "detection by population size (fraction of draws of n worlds per scenario called worse / better):\n";
  for (const DetectionRate& r : rates) {
    char line[160];
    std::snprintf(line, sizeof line, "  %3d worlds (%d draws): worse %.2f, better %.2f;", r.worlds, r.draws, r.worse,
                  r.better);
    o << line;
    for (const auto& [name, wb] : r.scenarios) {
      std::snprintf(line, sizeof line, " %s %.2f/%.2f", name.c_str(), wb.first, wb.second);
      o << line;
    }
    o << "\n      by metric:";
    for (const auto& [name, wb] : r.metrics) {
      std::snprintf(line, sizeof line, " %s %.2f/%.2f", name.c_str(), wb.first, wb.second);
      o << line;
    }
    o << "\n";
  }
  return o.str();
}

nlohmann::json ToJson(const Comparison& c) {
  auto metric_json = [](const MetricComparison& m) -> nlohmann::json {
    return {{"metric", m.metric},
                         {"unit", m.unit},
                         {"higher_is_better", m.higher_is_better},
                         {"worlds", m.n},
                         {"worlds_differing", m.differing},
                         {"base_mean", JsonOrNull(m.base_mean)},
                         {"candidate_mean", JsonOrNull(m.candidate_mean)},
                         {"mean_difference",
                          {{"estimate", JsonOrNull(m.mean_difference.estimate)},
                           {"lo", JsonOrNull(m.mean_difference.lo)},
                           {"hi", JsonOrNull(m.mean_difference.hi)}}},
                         {"median_difference", JsonOrNull(m.median_difference)},
                         {"sd_difference", JsonOrNull(m.sd_difference)},
                         {"p_value", m.p_value},
                         {"p_adjusted", m.p_adjusted},
                         {"smallest_detectable", JsonOrNull(m.detectable)},
                         {"resolution", m.resolution},
                         {"significant_below_resolution", m.below_resolution},
                         {"verdict", m.verdict}};
  };
  nlohmann::json overall = nlohmann::json::array();
  for (const MetricComparison& m : c.overall) overall.push_back(metric_json(m));
  nlohmann::json scenarios = nlohmann::json::array();
  for (const ScenarioComparison& s : c.scenarios) {
    nlohmann::json metrics = nlohmann::json::array();
    for (const MetricComparison& m : s.metrics) metrics.push_back(metric_json(m));
    scenarios.push_back({{"name", s.name},
                         {"verdict", s.verdict},
                         {"worlds_paired", s.paired},
                         {"unpaired", s.unpaired},
                         {"base_status", s.base_status},
                         {"candidate_status", s.candidate_status},
                         {"base_errors", s.base_errors},
                         {"candidate_errors", s.candidate_errors},
                         {"metrics", metrics}});
  }
  return {{"verdict", c.verdict},
          {"alpha", c.alpha},
          {"correction", "holm"},
          {"test", "wilcoxon_signed_rank"},
          {"tests", c.tests},
          {"bootstrap_resamples", kBootstrapResamples},
          {"unmatched", c.unmatched},
          {"overall", overall},
          {"scenarios", scenarios}};
}

namespace {

std::string MetricLine(const MetricComparison& m) {
  char line[320];
  std::snprintf(line, sizeof line, "  %-30s %10.4g -> %-10.4g diff %+.4g [%+.4g, %+.4g]  p %.3g (adj. %.3g)  %s\n",
                m.metric.c_str(), m.base_mean, m.candidate_mean, m.mean_difference.estimate, m.mean_difference.lo,
                m.mean_difference.hi, m.p_value, m.p_adjusted,
                m.below_resolution ? "same (significant, below the resolution)" : m.verdict.c_str());
  return line;
}

std::string MetricTable(const std::vector<MetricComparison>& metrics) {
  std::ostringstream h;
  h << "<table>\n<tr><th>metric</th><th>base mean</th><th>candidate mean</th><th>difference [95 %]</th>"
       "<th>median difference</th><th>worlds differing</th><th>p</th><th>p (Holm)</th><th>smallest detectable</th>"
       "<th>verdict</th></tr>\n";
  for (const MetricComparison& m : metrics)
    h << "<tr class=\"" << m.verdict << "\"><td>" << Escaped(m.metric) << (m.unit.empty() ? "" : " (" + m.unit + ")")
      << "</td><td>" << Decimals(m.base_mean, 3) << "</td><td>" << Decimals(m.candidate_mean, 3) << "</td><td>"
      << Decimals(m.mean_difference.estimate, 3) << " [" << Decimals(m.mean_difference.lo, 3) << ", "
      << Decimals(m.mean_difference.hi, 3) << "]</td><td>" << Decimals(m.median_difference, 3) << "</td><td>"
      << m.differing << " of " << m.n << "</td><td>" << Decimals(m.p_value, 4) << "</td><td>"
      << Decimals(m.p_adjusted, 4) << "</td><td>" << Decimals(m.detectable, 3) << "</td><td>" << m.verdict
      << (m.below_resolution ? " (significant, below the resolution " + Decimals(m.resolution, 2) + ")" : "")
      << "</td></tr>\n";
  h << "</table>\n";
  return h.str();
}

}  // namespace

std::string ComparisonText(const Comparison& c) {
  std::ostringstream o;
  if (!c.overall.empty()) {
    o << "all scenarios (each difference in units of its scenario's scale):\n";
    for (const MetricComparison& m : c.overall) o << MetricLine(m);
  }
  for (const ScenarioComparison& s : c.scenarios) {
    o << s.name << ": " << s.verdict << " (" << s.paired << " worlds paired";
    if (s.base_status != s.candidate_status) o << "; " << s.base_status << " -> " << s.candidate_status;
    if (s.candidate_errors != s.base_errors)
      o << "; runs that erred: " << s.base_errors << " -> " << s.candidate_errors;
    o << ")\n";
    for (const MetricComparison& m : s.metrics) o << MetricLine(m);
    for (const std::string& u : s.unpaired) o << "  unpaired: " << u << "\n";
  }
  for (const std::string& u : c.unmatched) o << "not compared: " << u << "\n";
  o << "verdict: " << c.verdict << " (" << c.tests << " tests, Holm-adjusted at " << c.alpha << ")\n";
  return o.str();
}

std::string ComparisonHtml(const Comparison& c, const std::string& base_label, const std::string& candidate_label,
                           const std::vector<DetectionRate>& rates) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>trailbed compare</title>\n"
       "<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse;margin-bottom:1em}"
       "td,th{border:1px solid #bbb;padding:4px 8px;text-align:left;vertical-align:top}"
       ".better{background:#d9f2d9}.worse{background:#f8c8c8}.same{background:#fff}</style>\n</head>\n<body>\n";
  h << "<h1>trailbed compare: " << c.verdict << "</h1>\n<p>Base <code>" << Escaped(base_label)
    << "</code>, candidate <code>" << Escaped(candidate_label) << "</code>. Each metric compared world by world: "
    << "the mean paired difference (candidate &minus; base) with its 95 % bootstrap interval, Wilcoxon's "
       "signed-rank test, the p-values of all "
    << c.tests << " tests adjusted together (Holm) at " << c.alpha
    << ". &ldquo;Smallest detectable&rdquo;: the mean shift this population would detect with 80 % power.</p>\n";
  if (!c.overall.empty())
    h << "<h2>All scenarios</h2>\n<p>Every paired world of every scenario, each difference in units of its "
         "scenario's scale (the metric's standard deviation over its worlds, at least its resolution).</p>\n"
      << MetricTable(c.overall);
  for (const ScenarioComparison& s : c.scenarios) {
    h << "<h2 class=\"" << s.verdict << "\">" << Escaped(s.name) << ": " << s.verdict << "</h2>\n<p>" << s.paired
      << " worlds paired; base " << s.base_status << ", candidate " << s.candidate_status << "; runs that erred: "
      << s.base_errors << " and " << s.candidate_errors << ".";
    for (const std::string& u : s.unpaired) h << " Unpaired: " << Escaped(u) << ".";
    h << "</p>\n" << MetricTable(s.metrics);
    h << "<div>"
      << SurvivalSvg({{"base", "#888888", s.base.survival, s.base.longest_m},
                      {"candidate", "#2a6ebb", s.candidate.survival, s.candidate.longest_m}})
      << ScatterSvg(s) << "</div>\n";
  }
  if (!c.unmatched.empty()) {
    h << "<p>Not compared:";
    for (const std::string& u : c.unmatched) h << " " << Escaped(u) << ";";
    h << "</p>\n";
  }
  if (!rates.empty()) {
    h << "<h2>Detection by population size</h2>\n<p>Of random choices of n of each scenario's paired worlds "
         "(the same for both), the fraction whose comparison is called worse / better.</p>\n<table>\n<tr><th>worlds "
         "per scenario</th><th>draws</th><th>overall</th>";
    for (const auto& [name, wb] : rates.front().scenarios) h << "<th>" << Escaped(name) << "</th>";
    for (const auto& [name, wb] : rates.front().metrics) h << "<th>" << Escaped(name) << " (anywhere)</th>";
    h << "</tr>\n";
    for (const DetectionRate& r : rates) {
      h << "<tr><td>" << r.worlds << "</td><td>" << r.draws << "</td><td>" << Decimals(r.worse, 2) << " / "
        << Decimals(r.better, 2) << "</td>";
      for (const auto& [name, wb] : r.scenarios)
        h << "<td>" << Decimals(wb.first, 2) << " / " << Decimals(wb.second, 2) << "</td>";
      for (const auto& [name, wb] : r.metrics)
        h << "<td>" << Decimals(wb.first, 2) << " / " << Decimals(wb.second, 2) << "</td>";
      h << "</tr>\n";
    }
    h << "</table>\n";
  }
  h << "</body>\n</html>\n";
  return h.str();
}

}  // namespace trail::batch
