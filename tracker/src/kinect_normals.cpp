// The one file of the tracker that includes PCL (its headers are heavy).
#include <pcl/features/normal_3d_omp.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/search/organized.h>

#include <cmath>
#include <limits>

#include "trail/tracker/kinect_tracker.hpp"

namespace trail::tracker {
namespace {

// |n_z| of PCL's k-nearest-neighbour normals of `cloud` with `search`.
template <class Search>
std::vector<float> Verticals(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, Search search, int k, int threads) {
  // Each point's normal is its own plane fit to its k nearest neighbours
  // (an exact search): the threads split the points, not the sums, so the
  // result is the same with any number of them.
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> estimator(static_cast<unsigned int>(threads));
  estimator.setInputCloud(cloud);
  estimator.setSearchMethod(search);
  estimator.setKSearch(k);
  pcl::PointCloud<pcl::Normal> normals;
  estimator.compute(normals);
  std::vector<float> vertical(cloud->size(), 0.0f);
  for (size_t i = 0; i < cloud->size(); ++i) {
    const float nz = normals[i].normal_z;
    vertical[i] = std::isfinite(nz) ? std::abs(nz) : 0.0f;
  }
  return vertical;
}

}  // namespace

std::vector<float> NormalVerticals(const std::vector<Eigen::Vector3f>& points, int k, int threads) {
  if (points.size() < static_cast<size_t>(std::max(k, 3))) return std::vector<float>(points.size(), 0.0f);
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->resize(points.size());
  for (size_t i = 0; i < points.size(); ++i) (*cloud)[i] = pcl::PointXYZ(points[i].x(), points[i].y(), points[i].z());
  return Verticals(cloud, pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>), k, threads);
}

std::vector<float> OrganizedNormalVerticals(const std::vector<Eigen::Vector3f>& grid, int width, int height, int k,
                                            int threads) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>(static_cast<std::uint32_t>(width),
                                                                               static_cast<std::uint32_t>(height)));
  cloud->is_dense = false;
  size_t valid = 0;
  for (size_t i = 0; i < grid.size(); ++i) {
    const Eigen::Vector3f& p = grid[i];
    const bool ok = std::isfinite(p.x());
    (*cloud)[i] = ok ? pcl::PointXYZ(p.x(), p.y(), p.z()) : pcl::PointXYZ(nan, nan, nan);
    valid += ok;
  }
  if (valid < static_cast<size_t>(std::max(k, 3)) + 1) return std::vector<float>(grid.size(), 0.0f);
  // PCL's organised search: the same k nearest neighbours, found through
  // the image's pixel grid (its projection is fitted to the cloud) instead
  // of a kd-tree. Where too few points leave the projection unfitted, the
  // kd-tree finds them.
  pcl::search::OrganizedNeighbor<pcl::PointXYZ>::Ptr organised(new pcl::search::OrganizedNeighbor<pcl::PointXYZ>);
  organised->setInputCloud(cloud);
  if (organised->isValid()) return Verticals(cloud, organised, k, threads);
  return Verticals(cloud, pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>), k, threads);
}

}  // namespace trail::tracker
