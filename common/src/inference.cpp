#include "trail/common/inference.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "trail/common/random.hpp"
#include "trail/common/statistics.hpp"

namespace trail::common {

SurvivalCurve::SurvivalCurve(const std::vector<double>& distance, const std::vector<bool>& failed) {
  if (distance.size() != failed.size())
    throw std::invalid_argument("SurvivalCurve: " + std::to_string(distance.size()) + " distances but " +
                                std::to_string(failed.size()) + " outcomes");
  runs_ = distance.size();
  std::vector<size_t> order(distance.size());
  std::iota(order.begin(), order.end(), size_t{0});
  for (double d : distance)
    if (!std::isfinite(d)) throw std::invalid_argument("SurvivalCurve: a distance is not finite");
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return distance[a] < distance[b]; });
  int at_risk = static_cast<int>(distance.size());
  double survival = 1.0;
  for (size_t k = 0; k < order.size();) {
    const double d = distance[order[k]];
    int events = 0, leaving = 0;
    for (; k < order.size() && distance[order[k]] == d; ++k) {
      events += failed[order[k]] ? 1 : 0;
      ++leaving;
    }
    if (events > 0) {
      survival *= 1.0 - static_cast<double>(events) / at_risk;
      steps_.push_back({d, at_risk, events, survival});
    }
    at_risk -= leaving;
    longest_ = std::max(longest_, d);
  }
}

double SurvivalCurve::At(double d) const {
  double s = 1.0;
  for (const SurvivalStep& step : steps_) {
    if (step.distance > d) break;
    s = step.survival;
  }
  return s;
}

double SurvivalCurve::FailureQuantile(double p) const {
  if (!(p > 0 && p < 1)) throw std::invalid_argument("SurvivalCurve::FailureQuantile: p must be in (0, 1)");
  for (const SurvivalStep& step : steps_)
    // A little slack: 1 - 0.5 computed from products of fractions.
    if (step.survival <= 1.0 - p + 1e-12) return step.distance;
  return std::numeric_limits<double>::quiet_NaN();
}

Interval Bootstrap(size_t n, const std::function<double(const std::vector<size_t>&)>& statistic, int resamples,
                   std::uint64_t seed, double level) {
  if (n == 0) throw std::invalid_argument("Bootstrap: no units");
  if (resamples < 1) throw std::invalid_argument("Bootstrap: resamples must be at least 1");
  if (!(level > 0 && level < 1)) throw std::invalid_argument("Bootstrap: level must be in (0, 1)");
  std::vector<size_t> all(n);
  std::iota(all.begin(), all.end(), size_t{0});
  Interval out;
  out.estimate = statistic(all);
  Rng rng(seed);
  std::vector<double> values;
  values.reserve(static_cast<size_t>(resamples));
  std::vector<size_t> draw(n);
  for (int r = 0; r < resamples; ++r) {
    for (size_t& i : draw) i = std::min(n - 1, static_cast<size_t>(rng.Uniform() * static_cast<double>(n)));
    const double v = statistic(draw);
    if (std::isnan(v))
      ++out.undefined;
    else
      values.push_back(v);
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out.lo = Quantile(values, 0.5 * (1.0 - level), nan);
  out.hi = Quantile(values, 0.5 * (1.0 + level), nan);
  return out;
}

namespace {

// Standard normal upper tail.
double UpperNormal(double z) { return 0.5 * std::erfc(z / std::sqrt(2.0)); }

}  // namespace

SignedRankResult SignedRankTest(const std::vector<double>& differences) {
  std::vector<double> d;
  for (double x : differences) {
    if (!std::isfinite(x)) throw std::invalid_argument("SignedRankTest: a difference is not finite");
    if (x != 0) d.push_back(x);
  }
  SignedRankResult out;
  out.n = static_cast<int>(d.size());
  if (d.empty()) return out;
  // Hodges-Lehmann: the median of the pairwise (Walsh) averages.
  {
    std::vector<double> walsh;
    walsh.reserve(d.size() * (d.size() + 1) / 2);
    for (size_t i = 0; i < d.size(); ++i)
      for (size_t j = i; j < d.size(); ++j) walsh.push_back(0.5 * (d[i] + d[j]));
    out.median = Median(walsh);
  }
  // Mean ranks of |d|, kept doubled so that they are whole numbers.
  std::vector<size_t> order(d.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return std::abs(d[a]) < std::abs(d[b]); });
  std::vector<long> rank2(d.size());
  double tie_term = 0;  // sum of t^3 - t over tie groups
  for (size_t k = 0; k < order.size();) {
    size_t e = k;
    while (e < order.size() && std::abs(d[order[e]]) == std::abs(d[order[k]])) ++e;
    // Ranks k+1 .. e share their mean (k + 1 + e) / 2.
    for (size_t m = k; m < e; ++m) rank2[order[m]] = static_cast<long>(k + 1 + e);
    const double t = static_cast<double>(e - k);
    tie_term += t * t * t - t;
    k = e;
  }
  long w2 = 0, total2 = 0;
  for (size_t i = 0; i < d.size(); ++i) {
    total2 += rank2[i];
    if (d[i] > 0) w2 += rank2[i];
  }
  out.w_plus = 0.5 * static_cast<double>(w2);
  const double n = static_cast<double>(d.size());
  if (d.size() <= 200) {
    // Under the null each rank's sign is + or - with probability 1/2: the
    // distribution of the doubled rank sum by dynamic programming.
    std::vector<double> ways(static_cast<size_t>(total2) + 1, 0.0);
    ways[0] = 1.0;
    long reach = 0;
    for (long r : rank2) {
      for (long s = reach; s >= 0; --s)
        if (ways[static_cast<size_t>(s)] != 0) ways[static_cast<size_t>(s + r)] += ways[static_cast<size_t>(s)];
      reach += r;
    }
    const double all = std::ldexp(1.0, out.n);
    double lower = 0, upper = 0;
    for (long s = 0; s <= total2; ++s) {
      if (s <= w2) lower += ways[static_cast<size_t>(s)];
      if (s >= w2) upper += ways[static_cast<size_t>(s)];
    }
    out.p_value = std::min(1.0, 2.0 * std::min(lower, upper) / all);
  } else {
    const double mean = n * (n + 1) / 4;
    const double var = n * (n + 1) * (2 * n + 1) / 24 - tie_term / 48;
    const double z = (std::abs(out.w_plus - mean) - 0.5) / std::sqrt(var);
    out.p_value = std::min(1.0, 2.0 * UpperNormal(std::max(0.0, z)));
  }
  return out;
}

std::vector<double> HolmAdjust(const std::vector<double>& p_values) {
  const size_t m = p_values.size();
  std::vector<size_t> order(m);
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return p_values[a] < p_values[b]; });
  std::vector<double> out(m);
  double running = 0;
  for (size_t k = 0; k < m; ++k) {
    const double p = p_values[order[k]];
    if (!(p >= 0 && p <= 1)) throw std::invalid_argument("HolmAdjust: a p-value is outside [0, 1]");
    running = std::max(running, std::min(1.0, static_cast<double>(m - k) * p));
    out[order[k]] = running;
  }
  return out;
}

}  // namespace trail::common
