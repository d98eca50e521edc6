#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "trail/report/world_map.hpp"

namespace trail::report {

namespace {

worlds::World SectionedWorld() {
  worlds::WorldSpec spec;
  spec.trail.length_m = 120;
  spec.sections = {{worlds::SectionType::kCampus, 60, std::nullopt, std::nullopt}, {worlds::SectionType::kPark, 60, std::nullopt, std::nullopt}};
  return worlds::World::Generate(spec);
}

TEST(WorldMap, ShowsTheTrailInItsMaterialsOnTheTerrain) {
  const worlds::World w = SectionedWorld();
  const cv::Mat map = DrawWorldMap(w);
  EXPECT_EQ(map.cols, w.terrain().nx());
  EXPECT_EQ(map.rows, w.terrain().ny());
  // The trail's pixels at s = 30 (campus: asphalt) and s = 90 (park:
  // gravel) are drawn in those materials' colours, which differ.
  auto pixel_at = [&](double s) {
    const Eigen::Vector2d p = w.trail().PointAt(s);
    const int c = static_cast<int>(std::lround((p.x() - w.terrain().origin().x()) / w.terrain().cell()));
    const int r = w.terrain().ny() - 1 - static_cast<int>(std::lround((p.y() - w.terrain().origin().y()) / w.terrain().cell()));
    return map.at<cv::Vec3b>(r, c);
  };
  const cv::Vec3b asphalt = pixel_at(30), gravel = pixel_at(90);
  EXPECT_LT(asphalt[0] + asphalt[1] + asphalt[2], 200);  // dark
  EXPECT_GT(gravel[0] + gravel[1] + gravel[2], 350);     // light grey
}

TEST(WorldMap, StatisticsMatchTheWorld) {
  const worlds::World w = SectionedWorld();
  const nlohmann::json j = WorldStatistics(w);
  EXPECT_DOUBLE_EQ(j["trail_length_m"].get<double>(), w.trail().length());
  EXPECT_NEAR(j["length_per_section_type_m"]["campus"].get<double>(), 60, 1e-9);
  EXPECT_NEAR(j["length_per_material_m"]["gravel"].get<double>(), 60, 1e-9);
  EXPECT_LE(j["width_m"]["max"].get<double>(), w.spec().trail.width_max_m);
  EXPECT_GE(j["width_m"]["min"].get<double>(), w.spec().trail.width_min_m);
  EXPECT_LE(j["curvature_per_m"]["max"].get<double>(), w.spec().trail.curvature_max_per_m * 1.01);
  EXPECT_EQ(j["world_hash"].get<std::uint64_t>(), w.Hash());
  EXPECT_EQ(j["sections"].size(), 2u);
}

TEST(WorldMap, ReportFilesAreWritten) {
  const auto dir = std::filesystem::path(TRAIL_BINARY_DIR) / "test_out" / "world_map";
  std::filesystem::remove_all(dir);
  WriteWorldReport(SectionedWorld(), dir.string());
  EXPECT_FALSE(cv::imread((dir / "map.png").string()).empty());
  EXPECT_TRUE(std::filesystem::exists(dir / "world.json"));
  EXPECT_FALSE(std::filesystem::exists(dir / "map.png.tmp"));
}

}  // namespace
}  // namespace trail::report
