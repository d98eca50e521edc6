#include "trail/batch/population.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "trail/batch/suite.hpp"
#include "trail/common/random.hpp"
#include "trail/report/markup.hpp"
#include "trail/specs/enums.hpp"

namespace trail::batch {
namespace {

constexpr double kMissing = std::numeric_limits<double>::quiet_NaN();
constexpr double kBeyond = std::numeric_limits<double>::infinity();

double Number(const nlohmann::json& r, const char* key) {
  return r.contains(key) && r[key].is_number() ? r[key].get<double>() : kMissing;
}

// Whether a segment's end reason is a failure of the robot (not the end of
// its route, its time or its restarts running out).
bool IsFailure(const std::string& reason) {
  return reason == "off_trail" || reason == "collision" || reason == "no_progress" || reason == "tracker_lost" ||
         reason == "tipped_over";
}

double Mean(const std::vector<double>& v, const std::vector<size_t>& idx) {
  double sum = 0;
  int n = 0;
  for (size_t i : idx)
    if (std::isfinite(v[i])) {
      sum += v[i];
      ++n;
    }
  return n ? sum / n : kMissing;
}

// A JSON number, or null for NaN and infinities.
nlohmann::json NumberOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

nlohmann::json IntervalJson(const common::Interval& i) {
  nlohmann::json j = {{"estimate", NumberOrNull(i.estimate)}, {"lo", NumberOrNull(i.lo)}, {"hi", NumberOrNull(i.hi)}};
  // An interval open above: the statistic lies beyond what was observed in
  // more than 2.5 % of the resamples.
  if (std::isinf(i.hi)) j["hi_unbounded"] = true;
  // The statistic itself lies beyond the longest distance observed (a
  // median of the first failure when most worlds never failed).
  if (std::isinf(i.estimate)) j["estimate_beyond_observed"] = true;
  return j;
}

// The Kaplan-Meier quantile of the worlds `idx`; +inf when the curve does
// not fall that far (the quantile lies beyond the longest run).
double KmQuantile(const std::vector<WorldRun>& runs, const std::vector<size_t>& idx, double p) {
  std::vector<double> d;
  std::vector<bool> f;
  for (size_t i : idx) {
    if (!runs[i].has_report) continue;
    d.push_back(runs[i].first_failure_m);
    f.push_back(runs[i].failed);
  }
  if (d.empty()) return kMissing;
  const double q = common::SurvivalCurve(d, f).FailureQuantile(p);
  return std::isnan(q) ? kBeyond : q;
}

}  // namespace

const std::vector<PairedMetric>& PairedMetrics() {
  static const std::vector<PairedMetric> table{
      {"autonomous_distance_m", "m", true, 1.0},
      {"interventions_per_km", "1/km", false, 1.0},
      {"median_overlap", "", true, 0.01},
      {"median_abs_lateral_m", "m", false, 0.01},
      {"median_abs_heading_error_deg", "deg", false, 0.1},
  };
  return table;
}

double PairedValue(const WorldRun& w, const std::string& name) {
  if (!w.has_report) return kMissing;
  if (name == "autonomous_distance_m") return w.first_failure_m;
  if (name == "interventions_per_km") return w.driven_m > 0 ? w.interventions / (w.driven_m / 1000.0) : kMissing;
  if (name == "median_overlap") return w.median_overlap;
  if (name == "median_abs_lateral_m") return w.median_abs_lateral_m;
  if (name == "median_abs_heading_error_deg") return w.median_abs_heading_error_deg;
  return kMissing;
}

WorldRun WorldRunOf(const SuiteCase& c) {
  WorldRun w;
  w.name = c.name;
  w.seed = c.world_seed;
  w.status = std::string(Name(c.status));
  if (c.report_json.empty()) return w;
  const nlohmann::json r = nlohmann::json::parse(c.report_json);
  w.has_report = true;
  w.first_failure_m = Number(r, "autonomous_distance_m");
  std::string first_reason = r.value("failure_reason", "");
  if (r.contains("segments") && r["segments"].is_array() && !r["segments"].empty())
    first_reason = r["segments"][0].value("reason", first_reason);
  w.failed = IsFailure(first_reason);
  w.driven_m = Number(r, "total_autonomous_distance_m");
  w.interventions = r.value("interventions", 0);
  w.unaided = w.interventions == 0 && r.value("failure_reason", "") == "end_of_trail";
  w.median_overlap = Number(r, "median_overlap");
  w.median_abs_lateral_m = Number(r, "median_abs_lateral_m");
  w.median_abs_heading_error_deg = Number(r, "median_abs_heading_error_deg");
  if (!std::isfinite(w.first_failure_m) || !std::isfinite(w.driven_m)) w.has_report = false;
  return w;
}

common::Interval MeanWithInterval(const std::vector<double>& values, std::uint64_t seed) {
  return common::Bootstrap(
      values.size(),
      [&values](const std::vector<size_t>& idx) {
        double sum = 0;
        for (size_t i : idx) sum += values[i];
        return sum / static_cast<double>(idx.size());
      },
      kBootstrapResamples, seed);
}

common::Interval WilsonInterval(int successes, int n, double z) {
  common::Interval out;
  if (n <= 0) return {kMissing, kMissing, kMissing, 0};
  const double p = static_cast<double>(successes) / n, z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z / (1 + z2 / n) * std::sqrt(p * (1 - p) / n + z2 / (4.0 * n * n));
  out.estimate = p;
  out.lo = std::max(0.0, centre - half);
  out.hi = std::min(1.0, centre + half);
  return out;
}

PopulationSummary Summarise(const std::string& name, const std::string& file, const std::vector<WorldRun>& runs,
                            double pass_fraction_required) {
  PopulationSummary p;
  p.name = name;
  p.file = file;
  p.runs = runs;
  p.worlds = static_cast<int>(runs.size());
  p.pass_fraction_required = pass_fraction_required;
  std::vector<WorldRun> ran;  // the worlds with a report
  for (const WorldRun& w : runs) {
    p.passed += w.status == "passed";
    p.failed += w.status == "failed";
    p.errors += w.status == "error";
    if (w.has_report) ran.push_back(w);
  }
  // At least the required fraction: `passed >= ceil(fraction * worlds)`,
  // with a tolerance so that 0.8 of 10 needs 8, not 9.
  const int needed = static_cast<int>(std::ceil(pass_fraction_required * p.worlds - 1e-9));
  p.status = p.errors > 0 ? "error" : p.passed >= needed ? "passed" : "failed";
  const double nan = kMissing;
  p.first_failure_median_m = p.first_failure_q1_m = p.first_failure_q3_m = {nan, nan, nan, 0};
  p.interventions_per_km = p.km_between_interventions = p.unaided_fraction = {nan, nan, nan, 0};
  p.median_overlap = p.median_abs_lateral_m = p.median_abs_heading_error_deg = {nan, nan, nan, 0};
  if (ran.empty()) return p;

  // One stream per figure, all derived from the scenario's name.
  const std::uint64_t seed = common::StreamSeed(common::StreamSeed(1, "population"), name);
  const size_t n = ran.size();
  std::vector<double> d;
  std::vector<bool> f;
  for (const WorldRun& w : ran) {
    d.push_back(w.first_failure_m);
    f.push_back(w.failed);
  }
  const common::SurvivalCurve curve(d, f);
  p.survival = curve.steps();
  p.longest_m = curve.longest();
  auto km = [&](double q, const char* stream) {
    return common::Bootstrap(
        n, [&](const std::vector<size_t>& idx) { return KmQuantile(ran, idx, q); }, kBootstrapResamples,
        common::StreamSeed(seed, stream));
  };
  p.first_failure_median_m = km(0.5, "median");
  p.first_failure_q1_m = km(0.25, "q1");
  p.first_failure_q3_m = km(0.75, "q3");

  // Pooled over the worlds: every kilometre counts once, whichever world
  // drove it (a ratio estimate; its interval resamples whole worlds).
  auto pooled = [&](bool per_km) {
    return [&ran, per_km](const std::vector<size_t>& idx) {
      double kms = 0, restarts = 0;
      for (size_t i : idx) {
        kms += ran[i].driven_m / 1000.0;
        restarts += ran[i].interventions;
      }
      if (per_km) return kms > 0 ? restarts / kms : kMissing;
      return restarts > 0 ? kms / restarts : kBeyond;
    };
  };
  p.interventions_per_km = common::Bootstrap(n, pooled(true), kBootstrapResamples, common::StreamSeed(seed, "per_km"));
  p.km_between_interventions =
      common::Bootstrap(n, pooled(false), kBootstrapResamples, common::StreamSeed(seed, "km_between"));
  int unaided = 0;
  for (const WorldRun& w : ran) unaided += w.unaided;
  p.unaided_fraction = WilsonInterval(unaided, static_cast<int>(n));
  auto mean_of = [&](double WorldRun::*field, const char* stream) {
    std::vector<double> v;
    for (const WorldRun& w : ran) v.push_back(w.*field);
    return common::Bootstrap(
        n, [v](const std::vector<size_t>& idx) { return Mean(v, idx); }, kBootstrapResamples,
        common::StreamSeed(seed, stream));
  };
  p.median_overlap = mean_of(&WorldRun::median_overlap, "overlap");
  p.median_abs_lateral_m = mean_of(&WorldRun::median_abs_lateral_m, "lateral");
  p.median_abs_heading_error_deg = mean_of(&WorldRun::median_abs_heading_error_deg, "heading");
  return p;
}

std::vector<PopulationSummary> Populations(const std::vector<SuiteCase>& cases) {
  std::vector<std::string> order;
  std::vector<std::vector<const SuiteCase*>> groups;
  for (const SuiteCase& c : cases) {
    const std::string& key = c.population.empty() ? c.name : c.population;
    const auto it = std::find(order.begin(), order.end(), key);
    if (it == order.end()) {
      order.push_back(key);
      groups.push_back({&c});
    } else {
      groups[static_cast<size_t>(it - order.begin())].push_back(&c);
    }
  }
  std::vector<PopulationSummary> out;
  for (size_t g = 0; g < order.size(); ++g) {
    std::vector<const SuiteCase*>& group = groups[g];
    std::stable_sort(group.begin(), group.end(),
                     [](const SuiteCase* a, const SuiteCase* b) { return a->world_seed < b->world_seed; });
    std::vector<WorldRun> runs;
    for (const SuiteCase* c : group) runs.push_back(WorldRunOf(*c));
    out.push_back(Summarise(order[g], group.front()->file, runs, group.front()->pass_fraction));
  }
  return out;
}

nlohmann::json ToJson(const PopulationSummary& p) {
  nlohmann::json survival = nlohmann::json::array();
  for (const common::SurvivalStep& s : p.survival)
    survival.push_back({{"distance_m", s.distance}, {"at_risk", s.at_risk}, {"events", s.events}, {"survival", s.survival}});
  nlohmann::json worlds = nlohmann::json::array();
  for (const WorldRun& w : p.runs) {
    nlohmann::json j = {{"name", w.name}, {"seed", w.seed}, {"status", w.status}};
    if (w.has_report) {
      j["first_failure_m"] = NumberOrNull(w.first_failure_m);
      j["failed"] = w.failed;
      j["driven_m"] = NumberOrNull(w.driven_m);
      j["interventions"] = w.interventions;
      j["unaided"] = w.unaided;
      j["median_overlap"] = NumberOrNull(w.median_overlap);
      j["median_abs_lateral_m"] = NumberOrNull(w.median_abs_lateral_m);
      j["median_abs_heading_error_deg"] = NumberOrNull(w.median_abs_heading_error_deg);
    }
    worlds.push_back(j);
  }
  return {{"name", p.name},
          {"file", p.file},
          {"status", p.status},
          {"worlds", p.worlds},
          {"passed", p.passed},
          {"failed", p.failed},
          {"errors", p.errors},
          {"pass_fraction_required", p.pass_fraction_required},
          {"confidence_level", 0.95},
          {"bootstrap_resamples", kBootstrapResamples},
          {"first_failure_m",
           {{"median", IntervalJson(p.first_failure_median_m)},
            {"q1", IntervalJson(p.first_failure_q1_m)},
            {"q3", IntervalJson(p.first_failure_q3_m)},
            {"longest_observed", p.longest_m},
            {"survival", survival}}},
          {"interventions_per_km", IntervalJson(p.interventions_per_km)},
          {"km_between_interventions", IntervalJson(p.km_between_interventions)},
          {"unaided_fraction", IntervalJson(p.unaided_fraction)},
          {"median_overlap", IntervalJson(p.median_overlap)},
          {"median_abs_lateral_m", IntervalJson(p.median_abs_lateral_m)},
          {"median_abs_heading_error_deg", IntervalJson(p.median_abs_heading_error_deg)},
          {"per_world", worlds}};
}

std::string VerdictLine(const PopulationSummary& p) {
  std::ostringstream s;
  s << p.passed << " of " << p.worlds << " worlds passed";
  if (p.pass_fraction_required < 1)
    s << " (" << std::lround(100 * p.pass_fraction_required) << " % needed)";
  else
    s << " (all needed)";
  if (p.errors) s << ", " << p.errors << " erred";
  s << ": " << p.status;
  return s.str();
}

std::string SurvivalSvg(const std::vector<CurveSeries>& curves, int width, int height) {
  const double left = 48, right = 12, top = 12, bottom = 36;
  double longest = 1;
  for (const CurveSeries& c : curves) longest = std::max(longest, c.longest);
  const double pw = width - left - right, ph = height - top - bottom;
  auto x = [&](double d) { return left + pw * d / longest; };
  auto y = [&](double s) { return top + ph * (1 - s); };
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(1);
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
    << "\" font-family=\"sans-serif\" font-size=\"11\">\n";
  o << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << pw << "\" height=\"" << ph
    << "\" fill=\"none\" stroke=\"#888\"/>\n";
  for (int k = 0; k <= 4; ++k) {
    const double s = k / 4.0;
    o << "<text x=\"" << left - 4 << "\" y=\"" << y(s) + 4 << "\" text-anchor=\"end\">" << std::setprecision(2) << s
      << std::setprecision(1) << "</text>\n";
    const double d = longest * k / 4.0;
    o << "<text x=\"" << x(d) << "\" y=\"" << top + ph + 14 << "\" text-anchor=\"middle\">" << d << "</text>\n";
  }
  o << "<text x=\"" << left + pw / 2 << "\" y=\"" << height - 4
    << "\" text-anchor=\"middle\">distance to the first failure (m)</text>\n";
  double ly = top + 14;
  for (const CurveSeries& c : curves) {
    // The step function: flat to each failure, then down.
    o << "<polyline fill=\"none\" stroke=\"" << c.colour << "\" stroke-width=\"2\" points=\"" << x(0) << ',' << y(1);
    double s = 1;
    for (const common::SurvivalStep& st : c.steps) {
      if (st.events == 0) continue;
      o << ' ' << x(st.distance) << ',' << y(s) << ' ' << x(st.distance) << ',' << y(st.survival);
      s = st.survival;
    }
    o << ' ' << x(c.longest) << ',' << y(s) << "\"/>\n";
    o << "<text x=\"" << left + pw - 4 << "\" y=\"" << ly << "\" text-anchor=\"end\" fill=\"" << c.colour << "\">"
      << report::markup::Escape(c.label) << "</text>\n";
    ly += 14;
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace trail::batch
