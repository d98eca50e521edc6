#include "trail/common/statistics.hpp"

#include <algorithm>
#include <cmath>

namespace trail::common {

double Median(std::vector<double> v, double if_empty) {
  if (v.empty()) return if_empty;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(mid), v.end());
  const double upper = v[mid];
  if (v.size() % 2 == 1) return upper;
  const double lower = *std::max_element(v.begin(), v.begin() + static_cast<long>(mid));
  return 0.5 * (upper + lower);
}

double Quantile(std::vector<double> v, double q, double if_empty) {
  if (v.empty()) return if_empty;
  std::sort(v.begin(), v.end());
  const double h = std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(h));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  const double t = h - static_cast<double>(lo);
  // Exactly an order statistic, or between equal ones (two infinities
  // included): that value, with no arithmetic on it.
  if (t == 0 || v[lo] == v[hi]) return v[lo];
  if (std::isinf(v[hi]) || std::isinf(v[lo])) return t < 1 && std::isinf(v[lo]) ? v[lo] : v[hi];
  return v[lo] + t * (v[hi] - v[lo]);
}

double Mean(const std::vector<double>& v, double if_empty) {
  if (v.empty()) return if_empty;
  double sum = 0;
  for (double x : v) sum += x;
  return sum / static_cast<double>(v.size());
}

}  // namespace trail::common
