#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <thread>

#include "trail/tracker/kinect_tracker.hpp"

#include "select_nth.hpp"

namespace trail::tracker {

std::vector<float> WindowNormalVerticals(const std::vector<Eigen::Vector3f>& grid, int width, int height, int k,
                                         int reach, int threads, const std::vector<std::uint8_t>* wanted) {
  std::vector<float> vertical(grid.size(), 0.0f);
  // One row band per thread; each point's result depends on its own
  // neighbourhood only, so the bands can be cut anywhere.
  auto rows = [&](int v0, int v1) {
    // Candidates as (squared distance's bits, index): for non-negative
    // floats the bits order as the values, so one integer comparison ranks
    // them, ties by index. Gathered in the window's scan order, which is
    // the pixels' order.
    const size_t side = static_cast<size_t>(2 * reach + 1);
    std::vector<std::uint64_t> candidates(side * side), ranked(side * side);
    std::vector<std::uint32_t> nearest(side * side);
    for (int v = v0; v < v1; ++v)
      for (int u = 0; u < width; ++u) {
        const size_t i = static_cast<size_t>(v) * width + u;
        const Eigen::Vector3f& p = grid[i];
        if (!std::isfinite(p.x()) || (wanted && !(*wanted)[i])) continue;
        size_t found = 0;
        for (int dv = std::max(0, v - reach); dv <= std::min(height - 1, v + reach); ++dv)
          for (int du = std::max(0, u - reach); du <= std::min(width - 1, u + reach); ++du) {
            const int j = dv * width + du;
            const Eigen::Vector3f& q = grid[static_cast<size_t>(j)];
            if (!std::isfinite(q.x())) continue;
            const float d2 = (q - p).squaredNorm();
            std::uint32_t bits;
            std::memcpy(&bits, &d2, sizeof bits);
            candidates[found++] = static_cast<std::uint64_t>(bits) << 32 | static_cast<std::uint32_t>(j);
          }
        const int n = std::min<int>(k, static_cast<int>(found));
        if (n < 3) continue;
        // The k nearest (ties broken by index, so the set is well defined):
        // the k-th key ranked, then every key up to it, in pixel order.
        std::uint64_t last = ~std::uint64_t{0};
        if (static_cast<int>(found) > n) {
          std::copy_n(candidates.begin(), found, ranked.begin());
          last = SelectNth(ranked.data(), static_cast<int>(found), n - 1);
        }
        size_t taken = 0;
        for (size_t c = 0; c < found; ++c) {
          nearest[taken] = static_cast<std::uint32_t>(candidates[c]);
          taken += candidates[c] <= last;
        }
        // Their covariance about their mean, relative to p (small numbers:
        // float is exact enough), summed in pixel order.
        Eigen::Vector3f sum = Eigen::Vector3f::Zero();
        Eigen::Matrix3f outer = Eigen::Matrix3f::Zero();
        for (size_t c = 0; c < taken; ++c) {
          const Eigen::Vector3f d = grid[nearest[c]] - p;
          sum += d;
          outer.noalias() += d * d.transpose();
        }
        const Eigen::Vector3f mean = sum / static_cast<float>(n);
        const Eigen::Matrix3f cov = outer / static_cast<float>(n) - mean * mean.transpose();
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> eig;
        eig.computeDirect(cov);
        vertical[i] = std::abs(eig.eigenvectors()(2, 0));
      }
  };
  const int bands = std::clamp(threads, 1, std::max(1, height));
  std::vector<std::thread> workers;
  for (int b = 1; b < bands; ++b) workers.emplace_back(rows, b * height / bands, (b + 1) * height / bands);
  rows(0, height / bands);
  for (std::thread& w : workers) w.join();
  return vertical;
}

}  // namespace trail::tracker
