#pragma once
/// What a seed made, for a person to look at: an overhead map of a world
/// (terrain shading, sections in colour, the tread by material, distance
/// marks) and its statistics.

#include <nlohmann/json_fwd.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "trail/worlds/world.hpp"

namespace trail::report {

/// The world's trail field (radius kMapFieldRadius) and its arc length
/// everywhere (World::ArcLengthEverywhere's default lattice), which the map
/// shades by: a caller that holds them already (the renderer computes the
/// same) passes them, so that a long run's report does not compute them
/// again (hundreds of MB for a 10 km world).
constexpr double kMapFieldRadius = 6.0;
struct MapFields {
  const worlds::World::TrailField& field;
  const std::vector<float>& arc_length;
};

/// Overhead map, north up, one pixel per heightfield vertex (fewer for big
/// worlds: at most `max_side` pixels a side), with a legend.
cv::Mat DrawWorldMap(const worlds::World& world, int max_side = 4096, const MapFields* fields = nullptr);

/// Where the world point `p` (x, y) is on DrawWorldMap(world, max_side).
cv::Point WorldMapPixel(const worlds::World& world, int max_side, const Eigen::Vector2d& p);

/// Length, width and curvature distributions, lengths per section type and
/// per tread material, terrain extent and grades, and the world hash.
nlohmann::json WorldStatistics(const worlds::World& world);

/// Writes DIR/map.png and DIR/world.json (each atomically).
void WriteWorldReport(const worlds::World& world, const std::string& dir);

}  // namespace trail::report
