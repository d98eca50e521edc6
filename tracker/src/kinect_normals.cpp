// The one file of the tracker that includes PCL (its headers are heavy).
#include <pcl/features/normal_3d_omp.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <cmath>

#include "trail/tracker/kinect_tracker.hpp"

namespace trail::tracker {

std::vector<float> NormalVerticals(const std::vector<Eigen::Vector3f>& points, int k, int threads) {
  std::vector<float> vertical(points.size(), 0.0f);
  if (points.size() < static_cast<size_t>(std::max(k, 3))) return vertical;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->resize(points.size());
  for (size_t i = 0; i < points.size(); ++i) (*cloud)[i] = pcl::PointXYZ(points[i].x(), points[i].y(), points[i].z());
  // Each point's normal is its own plane fit to its k nearest neighbours
  // (an exact kd-tree search): the threads split the points, not the sums,
  // so the result is the same with any number of them.
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> estimator(static_cast<unsigned int>(threads));
  estimator.setInputCloud(cloud);
  estimator.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
  estimator.setKSearch(k);
  pcl::PointCloud<pcl::Normal> normals;
  estimator.compute(normals);
  for (size_t i = 0; i < points.size(); ++i) {
    const float nz = normals[i].normal_z;
    vertical[i] = std::isfinite(nz) ? std::abs(nz) : 0.0f;
  }
  return vertical;
}

}  // namespace trail::tracker
