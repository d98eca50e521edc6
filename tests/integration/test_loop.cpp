#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "trail/common/output.hpp"
#include "trail/common/statistics.hpp"
#include "trail/loop/closed_loop.hpp"
#include "trail/loop/eval.hpp"
#include "trail/loop/replay.hpp"
#include "trail/loop/stepped_loop.hpp"
#include "trail/scenario/load.hpp"

namespace trail::loop {
using namespace trail::specs;
using namespace trail::scenario;
using namespace trail::report;

namespace {
namespace fs = std::filesystem;

fs::path OutDir(const std::string& name) {
  const fs::path dir = fs::path(TRAIL_BINARY_DIR) / "test_out" / name;
  fs::remove_all(dir);
  return dir;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Loop, DefaultScenarioDrivesAtLeast100mBeforeItsFirstFailure) {
  const fs::path out = OutDir("default");
  const RunResult r = RunScenario(DefaultScenario(), out.string());
  EXPECT_GE(r.autonomous_distance_m, 100.0) << "stopped by " << r.failure_reason;
  EXPECT_GT(r.median_overlap, 0.6);
  // The report a user reads.
  const auto report = nlohmann::json::parse(Slurp(out / "report.json"));
  for (const char* key : {"autonomous_distance_m", "failure_reason", "sim_time_s", "wall_time_s",
                          "real_time_factor", "median_overlap"})
    EXPECT_TRUE(report.contains(key)) << key;
  EXPECT_DOUBLE_EQ(report["autonomous_distance_m"].get<double>(), r.autonomous_distance_m);
  EXPECT_TRUE(fs::exists(out / "trace.csv"));
  EXPECT_TRUE(fs::exists(out / "camera.yaml"));
  EXPECT_FALSE(fs::is_empty(out / "overlays"));
  // The sensors ran: the default rig's SICK at 75 Hz and Hokuyo at 10 Hz.
  EXPECT_NEAR(report["lidar_scans"].get<double>(), 85.0 * r.sim_time_s, 0.02 * 85.0 * r.sim_time_s);
  // Per frame, the trail's true state in the robot frame agrees with the
  // pose's offset and heading error, and the curvature stays in the
  // world's bound.
  for (const FrameRecord& f : r.frames) {
    EXPECT_DOUBLE_EQ(f.trail_dx_m, -f.lateral_m);
    EXPECT_DOUBLE_EQ(f.trail_theta_rad, -f.heading_error_rad);
    EXPECT_LE(std::abs(f.trail_kappa_per_m), 0.3);  // sharp turns: 4 m radius
    EXPECT_GT(f.exposure, 0.0);
  }
}

TEST(Loop, RunningTwiceGivesABitIdenticalTrace) {
  Scenario s = DefaultScenario();
  s.run.max_time_s = 30;
  const fs::path a = OutDir("twice_a"), b = OutDir("twice_b");
  RunScenario(s, a.string());
  RunScenario(s, b.string());
  const std::string ta = Slurp(a / "trace.csv"), tb = Slurp(b / "trace.csv");
  EXPECT_GT(ta.size(), 1000u);
  EXPECT_EQ(ta, tb);
}

// Rasmussen et al. 2011's winter run that ended at a fallen branch below the SICK plane:
// the camera-only robot drives into it, and the report says so.
TEST(Loop, FallenBranchScenarioEndsInACollisionWithTheBranch) {
  const Scenario s = LoadScenario(std::string(TRAIL_SOURCE_DIR) + "/scenarios/fallen_branch.yaml");
  const fs::path out = OutDir("fallen_branch");
  const RunResult r = RunScenario(s, out.string());
  EXPECT_EQ(r.failure_reason, FailureReason::kCollision);
  EXPECT_EQ(r.collision_with, "branch");
  // The branch lies across the trail 16 m along; the run began at 1 m.
  EXPECT_GT(r.autonomous_distance_m, 11.0);
  EXPECT_LT(r.autonomous_distance_m, 15.5);
  const auto report = nlohmann::json::parse(Slurp(out / "report.json"));
  EXPECT_EQ(report["collision_with"], "branch");
}

// With run.settle_s the robot stands at its start and after each restart
// while its software runs on the frames, then drives: the branch still
// stops it, and the restart past it starts with the same wait.
TEST(Loop, ASettlingRobotStandsAtEachStartWhileItsSoftwareRuns) {
  Scenario s = LoadScenario(std::string(TRAIL_SOURCE_DIR) + "/scenarios/fallen_branch.yaml");
  s.run.mode = RunMode::kFixedDistance;
  s.run.distance_m = 70;
  s.run.overlay_every_s = 0;
  s.run.settle_s = 2.0;
  s.expect.bounds.clear();
  const RunResult r = RunScenario(s, "");
  ASSERT_GE(r.segments.size(), 2u);
  EXPECT_EQ(r.segments[0].reason, FailureReason::kCollision);
  int moving = 0;
  for (size_t k = 0; k < r.segments.size(); ++k) {
    const Segment& seg = r.segments[k];
    int standing = 0;
    for (const FrameRecord& f : r.frames) {
      if (f.segment != static_cast<int>(k)) continue;
      if (f.t_s < seg.start_t_s + s.run.settle_s) {
        // (Only the suspension settles: a few centimetres at most.)
        EXPECT_NEAR(f.s_m, seg.start_s_m, 0.05) << "segment " << k << " at " << f.t_s << " s";
        ++standing;
      } else if (f.s_m > seg.start_s_m + 0.5) {
        ++moving;
      }
    }
    // The software's ticks (8 Hz) go on while it stands.
    EXPECT_GE(standing, 12) << "segment " << k;
    // Nothing fails while it stands (a lost tracker counts from then).
    EXPECT_GT(seg.end_t_s, seg.start_t_s + s.run.settle_s) << "segment " << k;
  }
  // Then it drives: into the branch first, and over the route.
  EXPECT_GT(r.segments[0].distance_m(), 10.0);
  EXPECT_GT(moving, 100);
  EXPECT_EQ(r.failure_reason, FailureReason::kEndOfTrail);
  // And it is the run's own key, with its range named.
  Scenario bad = s;
  bad.run.settle_s = 31;
  try {
    bad.Validate();
    ADD_FAILURE() << "settle_s 31 accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("settle_s"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("[0, 30]"), std::string::npos) << e.what();
  }
}

// The papers' live runs: after each failure a person puts the robot back
// past where it got to, and it goes on. Over the first 70 m of the fallen
// branch's trail it runs into the branch, is restarted past it, and
// covers the route in segments that the report lists.
TEST(Loop, WithRestartsTheRobotIsPutBackPastEachFailureAndCoversItsRoute) {
  Scenario s = LoadScenario(std::string(TRAIL_SOURCE_DIR) + "/scenarios/fallen_branch.yaml");
  s.run.mode = RunMode::kFixedDistance;
  s.run.distance_m = 70;
  s.run.overlay_every_s = 0;
  s.expect.bounds = {{Metric::kInterventions, std::nullopt, 0.0}};  // missed on purpose: the branch is in the way
  const fs::path out = OutDir("restarts");
  const RunResult r = RunScenario(s, out.string());
  ASSERT_GE(r.segments.size(), 2u);
  EXPECT_EQ(r.segments[0].reason, FailureReason::kCollision);
  EXPECT_EQ(r.segments[0].collision_with, "branch");
  EXPECT_NEAR(r.autonomous_distance_m, r.segments[0].distance_m(), 1e-12);
  EXPECT_EQ(r.interventions, static_cast<int>(r.segments.size()) - 1);
  for (size_t i = 1; i < r.segments.size(); ++i) {
    // Each restart is restart_advance_m past the farthest point reached.
    EXPECT_NEAR(r.segments[i].start_s_m, r.segments[i - 1].end_s_m + s.run.restart_advance_m, 1e-9);
    EXPECT_GE(r.segments[i].start_t_s, r.segments[i - 1].end_t_s);
  }
  EXPECT_EQ(r.failure_reason, FailureReason::kEndOfTrail);
  // The route is covered: the last segment reached its end, or failed so
  // near it that the next restart would have been past it.
  const Segment& last = r.segments.back();
  EXPECT_GE(last.end_s_m + (last.reason == FailureReason::kEndOfTrail ? 0.0 : s.run.restart_advance_m),
            s.run.start_s_m + s.run.distance_m);
  EXPECT_GT(r.total_autonomous_distance_m, r.autonomous_distance_m);
  EXPECT_NEAR(r.interventions_per_km, 1000.0 * r.interventions / r.total_autonomous_distance_m, 1e-9);
  // The expectation is checked, and fails as it should.
  ASSERT_EQ(r.expectations.size(), 1u);
  EXPECT_FALSE(r.passed());
  EXPECT_NE(r.expectations[0].message.find("over"), std::string::npos) << r.expectations[0].message;
  // The trace numbers the segments; the report lists them.
  EXPECT_EQ(r.frames.front().segment, 0);
  EXPECT_EQ(r.frames.back().segment, r.interventions);
  const auto report = nlohmann::json::parse(Slurp(out / "report.json"));
  EXPECT_EQ(report["segments"].size(), r.segments.size());
  EXPECT_EQ(report["interventions"].get<int>(), r.interventions);
  EXPECT_FALSE(report["passed"].get<bool>());
}

// The columns `names` of a CSV file, row by row, as text, of the rows
// whose column `only` (when given) is 1. Every column must be there.
std::vector<std::vector<std::string>> Columns(const fs::path& file, const std::vector<std::string>& names,
                                              const std::string& only = "") {
  std::istringstream in(Slurp(file));
  std::string line;
  std::getline(in, line);
  auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::stringstream ss(l);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    return cells;
  };
  const std::vector<std::string> header = split(line);
  auto column = [&](const std::string& n) {
    const auto it = std::find(header.begin(), header.end(), n);
    EXPECT_NE(it, header.end()) << file << " has no column " << n;
    return static_cast<size_t>(it - header.begin());
  };
  std::vector<size_t> index;
  for (const std::string& n : names) index.push_back(column(n));
  const size_t filter = only.empty() ? 0 : column(only);
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) {
    const auto cells = split(line);
    if (!only.empty() && (filter >= cells.size() || cells[filter] != "1")) continue;
    std::vector<std::string> row;
    for (size_t i : index) row.push_back(i < cells.size() ? cells[i] : "?");
    rows.push_back(row);
  }
  return rows;
}

// A recorded run replayed open-loop gives the closed loop's estimates and
// commands bit for bit: the log holds everything the robot's software saw,
// the lidars' scans included (the arc tracker weighs their obstacles and
// its planner avoids them here), also across restarts (the Kinect run meets
// rocks on the tread and is put back past them).
TEST(Replay, ARecordedRunReplaysToTheSameEstimatesAndCommands) {
  Scenario tri = DefaultScenario();
  tri.world.sections = {{worlds::SectionType::kField, 40.0, std::nullopt, std::nullopt}};
  tri.world.trail.length_m = 40;
  tri.run.max_time_s = 8;
  tri.run.record = true;
  tri.run.overlay_every_s = 0;
  Scenario arc = LoadScenario(std::string(TRAIL_SOURCE_DIR) + "/scenarios/omni_rig.yaml");
  arc.world.sections = {{worlds::SectionType::kPark, 40.0, std::nullopt, std::nullopt}};
  arc.world.trail.length_m = 40;
  arc.world.bridge.length_m = 0;
  arc.run.max_time_s = 5;
  arc.run.record = true;
  arc.run.overlay_every_s = 0;
  arc.arc_tracker.lidar_weight = 0.5;
  arc.planner.avoid_lidar_obstacles = true;
  Scenario kinect = LoadScenario(std::string(TRAIL_SOURCE_DIR) + "/scenarios/kinect_dusk.yaml");
  kinect.world.sections = {{worlds::SectionType::kField, 40.0, std::nullopt, std::nullopt}};
  kinect.world.trail.length_m = 40;
  kinect.run.max_time_s = 8;
  kinect.run.record = true;
  kinect.run.overlay_every_s = 0;
  // Rocks on the tread end segments (the robot runs into them, or is put
  // back on one): the replay must reset its tracker where the run did.
  kinect.run.mode = RunMode::kRestarts;
  kinect.run.max_time_s = 10;
  for (double at : {3.0, 7.0}) {
    worlds::ObstacleSpec rock;
    rock.type = worlds::ObstacleType::kRock;
    rock.s_m = at;
    rock.lateral_m = 0;
    rock.scale = 1.5;
    kinect.world.obstacles.push_back(rock);
  }
  kinect.lidars = {SickLms291(), HokuyoUrg04lx()};
  for (const Scenario& s : {tri, arc, kinect}) {
    const std::string kind(Name(s.tracker_kind));
    const fs::path out = OutDir("replay_" + kind);
    const RunResult run = RunScenario(s, out.string());
    const ReplayResult replay = ReplayLog((out / "log").string(), s, (out / "replayed").string());
    EXPECT_EQ(replay.frames, static_cast<int>(run.frames.size())) << kind;
    std::vector<std::string> columns = run.software_columns;
    for (const char* c : {"cue", "likelihood", "trail", "v_mps", "omega_radps", "overlap"}) columns.emplace_back(c);
    ASSERT_GE(columns.size(), 10u) << kind;
    const auto closed = Columns(out / "trace.csv", columns);
    const auto open = Columns(out / "replayed" / "replay.csv", columns, "applied");
    ASSERT_EQ(closed.size(), open.size()) << kind;
    ASSERT_GT(closed.size(), 30u) << kind;
    EXPECT_EQ(closed, open) << kind;
    EXPECT_GT(replay.median_overlap, 0.5) << kind;  // scored against the recorded truth
    if (s.tracker_kind == TrackerKind::kKinect) {
      EXPECT_GE(run.interventions, 2) << "no restarts to replay across";
    }
    if (s.tracker_kind != TrackerKind::kTriangle) {
      // The software got the lidars' scans, and the log kept them.
      EXPECT_TRUE(fs::is_regular_file(out / "log" / "scans_sick.csv")) << kind;
      const std::string scans = Slurp(out / "log" / "scans_sick.csv");
      EXPECT_GT(std::count(scans.begin(), scans.end(), '\n'), 20) << kind;
    }
  }
}

// The arc tracker steering on its own rig: the omni_rig scenario
// cut to the first 70 m of its park path (bridge included), the tracker
// calibrated from the bed's fisheye_left.yaml.
TEST(Loop, TheArcTrackerSteersTheOmniRigAlongThePark) {
  Scenario s = LoadScenario(std::string(TRAIL_SOURCE_DIR) + "/scenarios/omni_rig.yaml");
  ASSERT_EQ(s.tracker_kind, TrackerKind::kArc);
  s.world.trail.length_m = 80;
  s.world.sections.front().length_m = 80;
  s.world.bridge.length_m = 20;
  const fs::path out = OutDir("omni_arc");
  const RunResult r = RunScenario(s, out.string());
  EXPECT_EQ(r.failure_reason, FailureReason::kEndOfTrail);
  EXPECT_GT(r.autonomous_distance_m, 65.0);
  EXPECT_GT(r.median_overlap, 0.8);
  EXPECT_GT(r.trail_reported_fraction, 0.95);
  EXPECT_TRUE(fs::exists(out / "fisheye_left.yaml"));
  // The state estimate is in the trace, near the truth.
  int near = 0;
  for (const FrameRecord& f : r.frames) near += f.estimate && std::abs(f.estimate->dx_m - f.trail_dx_m) < 0.25;
  EXPECT_GT(near, static_cast<int>(0.9 * static_cast<double>(r.frames.size())));
}

// The Kinect tracker on its own rig at night: kinect_dusk's pair on 70 m of
// field trail under starlight and the robot's headlights
// (tests/populations/kinect_night.yaml), where the colour camera sees
// little and the depth is nearly all there; the tread worn smooth between
// rough borders (world.trail.border_roughness_m), the structure the
// tracker's height and normal maps look for. Whether it steers to the end
// is a property of the population, not of one world (which worlds fail moves
// with any change of the image): population.kinect_night measures it over
// 17 worlds (10 reach the end) and requires 35 % (`./bed test -L
// population`). Here, on the file's own world,
// what holds in every world: the tracker leans on structure, it reports a
// trail, and the calibrations are written.
TEST(Loop, TheKinectTrackerLeansOnStructureAtNight) {
  Scenario s = LoadScenario(std::string(TRAIL_SOURCE_DIR) + "/tests/populations/kinect_night.yaml");
  ASSERT_EQ(s.tracker_kind, TrackerKind::kKinect);
  ASSERT_TRUE(s.light.headlights);
  const fs::path out = OutDir("kinect_night");
  const RunResult r = RunScenario(s, out.string());
  EXPECT_GT(r.frames.size(), 50u);
  EXPECT_GT(r.trail_reported_fraction, 0.9);
  ASSERT_TRUE(MetricValue(r, Metric::kKinectStructureWeightMean).has_value());
  EXPECT_GT(*MetricValue(r, Metric::kKinectStructureWeightMean), 0.7);
  EXPECT_TRUE(fs::exists(out / "kinect_left.yaml"));
  EXPECT_TRUE(fs::exists(out / "kinect_right.yaml"));
  const nlohmann::json report = nlohmann::json::parse(Slurp(out / "report.json"));
  EXPECT_GT(report.at("kinect_structure_weight_mean").get<double>(), 0.7);
}

// Rasmussen et al. 2011's planner (after its ref. [14]) with lidar obstacles: a big rock
// on the tread of a bare field trail, the Kinect tracker's rig with the SICK and the
// Hokuyo, in sun (the tracker on its colour map). With
// planner.avoid_lidar_obstacles the robot stops short of the rock and
// stays stopped (the run ends in no_progress); without, it drives into it.
TEST(Loop, ThePlannerStopsForAnObstacleOnTheTread) {
  Scenario s = LoadScenario(std::string(TRAIL_SOURCE_DIR) + "/scenarios/kinect_dusk.yaml");
  s.world.sections = {{worlds::SectionType::kField, 40.0, std::nullopt, std::nullopt}};
  s.world.trail.length_m = 40;
  s.world.vegetation.enabled = false;
  s.world.obstacle_scatter.per_km = 0;
  worlds::ObstacleSpec rock;
  rock.type = worlds::ObstacleType::kRock;
  rock.s_m = 16;
  rock.lateral_m = 0;
  rock.scale = 1.5;  // about 0.9 m high and 1 m across
  s.world.obstacles = {rock};
  s.light = LightSpec{};
  s.lidars = {SickLms291(), HokuyoUrg04lx()};
  s.run.max_time_s = 60;
  s.run.no_progress_time_s = 10;
  s.run.overlay_every_s = 0;
  s.planner.avoid_lidar_obstacles = true;
  const RunResult stopped = RunScenario(s, OutDir("planner_stops").string());
  EXPECT_EQ(stopped.failure_reason, FailureReason::kNoProgress);
  EXPECT_TRUE(stopped.collision_with.empty()) << stopped.collision_with;
  const double front = stopped.frames.back().s_m + 0.5 * s.robot.footprint_m.x();
  EXPECT_LT(front, rock.s_m - 0.4) << "stopped with its front at " << front << " m";
  EXPECT_GT(front, rock.s_m - 3.0) << "stopped with its front at " << front << " m";
  EXPECT_EQ(stopped.frames.back().v_mps, 0.0);
  s.planner.avoid_lidar_obstacles = false;
  const RunResult hit = RunScenario(s, OutDir("planner_drives_on").string());
  EXPECT_EQ(hit.failure_reason, FailureReason::kCollision);
  EXPECT_NE(hit.collision_with.find("rock"), std::string::npos) << hit.collision_with;
}

// Rasmussen et al. 2011's Table I, a short stretch of it: rows per section and cue set,
// the appearance cue on the default field trail close to the truth.
TEST(SteppedLoop, TicksComeAtTheTrackersRateUntilTheRunEndsAndAnEndedClientStopsIt) {
  specs::Scenario s = scenario::ParseScenario(
      "world: {sections: [{type: field, length_m: 30}], trail: {length_m: 30}}\n"
      "camera: {width: 160, height: 120, rate_hz: 8}\ntracker: {rate_hz: 8}\nrun: {max_time_s: 20, overlay_every_s: 0}\n",
      "<stepped>");
  std::vector<double> times;
  {
    SteppedLoop loop(s);
    while (const std::optional<SteppedTick> t = loop.Next()) {
      times.push_back(t->measurements.t_s);
      EXPECT_EQ(t->measurements.camera.size(), cv::Size(160, 120));
      EXPECT_GE(t->frame.s_m, 0.0);
      // Straight ahead, slowly: the time limit ends it (20 s).
      loop.Answer({{0.3, 0.0}, true, 1.0});
    }
    ASSERT_TRUE(loop.result().has_value());
    EXPECT_EQ(loop.result()->failure_reason, specs::FailureReason::kTimeLimit);
    EXPECT_THROW(loop.Answer({}), std::logic_error) << "nothing to answer after the end";
  }
  ASSERT_GT(times.size(), 150u);
  for (size_t k = 1; k < times.size(); ++k) EXPECT_NEAR(times[k] - times[k - 1], 0.125, 1e-9) << k;
  // A client that goes away mid-run ends it without waiting for the run.
  SteppedLoop early(s);
  ASSERT_TRUE(early.Next().has_value());
}

TEST(Eval, TheArcTrackersTableHasEveryCueSetAndTracksOnAppearance) {
  ArcEvalOptions o;
  o.length_m = 8;
  o.step_m = 0.2;
  const ArcEvalResult r = EvaluateArcTracker(DefaultScenario(), o);
  EXPECT_GE(r.frames, 28);  // 8 m every 0.2 m, less the first 10
  ASSERT_EQ(r.rows.size(), 6u);  // field and all, three cue sets each
  auto row_of = [&r](const std::string& section, const std::string& cues) {
    for (const ArcEvalRow& x : r.rows)
      if (x.section == section && x.cues == cues) return x;
    ADD_FAILURE() << "no row " << section << " " << cues;
    return ArcEvalRow{};
  };
  for (const ArcEvalRow& row : r.rows) {
    EXPECT_EQ(row.frames, r.frames);
    // The default trail is one field section: its rows are the whole table's.
    EXPECT_EQ(row.median_overlap, row_of(row.section == "all" ? "field" : "all", row.cues).median_overlap);
    if (row.cues == "L_appear") {
      EXPECT_GT(row.median_overlap, 0.8) << row.section;
      EXPECT_LT(row.median_dx_error_m, 0.1) << row.section;
      EXPECT_LT(row.median_theta_error_deg, 5.0) << row.section;
    }
  }
  // The cue sets are different trackers: height alone tracks this flat,
  // bare-bordered field trail far worse than its colours.
  EXPECT_LT(row_of("all", "L_structure").median_overlap, row_of("all", "L_appear").median_overlap - 0.1);
  // Same scenario, same build: the same table.
  const ArcEvalResult again = EvaluateArcTracker(DefaultScenario(), o);
  for (size_t i = 0; i < r.rows.size(); ++i) EXPECT_EQ(again.rows[i].median_overlap, r.rows[i].median_overlap);
}

// The Kinect tracker offline: its three cue sets on the same frames.
// In the default scenario's sun the Kinects' depth is washed out: colour
// carries the tracker, structure nothing, and the automatic weighting puts
// it all on colour. By starlight alone (no headlights) the pictures are
// black: structure carries it, and the weighting puts it all there. (With
// headlights colour still tracks best: the weighting, which counts the
// well-exposed pixels, gives structure 0.87 there and loses ~0.06 of
// overlap; docs/validation.md.)
TEST(Eval, TheKinectTrackersTableWeighsColourInSunAndStructureAtNight) {
  ArcEvalOptions o;
  o.length_m = 8;
  o.step_m = 0.2;
  auto row = [](const ArcEvalResult& r, const std::string& cues) {
    for (const ArcEvalRow& x : r.rows)
      if (x.section == "all" && x.cues == cues) return x;
    ADD_FAILURE() << "no row " << cues;
    return ArcEvalRow{};
  };
  const ArcEvalResult sun = EvaluateKinectTracker(DefaultScenario(), o);
  EXPECT_GE(sun.frames, 28);
  ASSERT_EQ(sun.rows.size(), 6u);
  EXPECT_GT(row(sun, "L_colour").median_overlap, 0.75);
  EXPECT_LT(row(sun, "L_colour").median_dx_error_m, 0.15);
  EXPECT_NEAR(row(sun, "weighted").median_overlap, row(sun, "L_colour").median_overlap, 0.05);
  EXPECT_LT(row(sun, "L_structure").median_overlap, row(sun, "L_colour").median_overlap - 0.2);
  Scenario night = DefaultScenario();
  night.light.sky_model = specs::SkyModel::kPreetham;
  night.light.solar_time_h = 23;
  night.light.headlights = false;
  const ArcEvalResult dark = EvaluateKinectTracker(night, o);
  EXPECT_GT(row(dark, "L_structure").median_overlap, 0.6);
  EXPECT_NEAR(row(dark, "weighted").median_overlap, row(dark, "L_structure").median_overlap, 0.05);
  EXPECT_LT(row(dark, "L_colour").median_overlap, row(dark, "L_structure").median_overlap - 0.2);
  // Same scenario, same build: the same table.
  const ArcEvalResult again = EvaluateKinectTracker(DefaultScenario(), o);
  for (size_t i = 0; i < sun.rows.size(); ++i) EXPECT_EQ(again.rows[i].median_overlap, sun.rows[i].median_overlap);
  // The Kinect tracker takes a pair.
  Scenario one = DefaultScenario();
  one.kinects = {KinectLeft()};
  EXPECT_THROW(EvaluateKinectTracker(one, o), common::InputError);
}

// Pooling worlds: the median of all their frames, an interval from
// resampling whole worlds, each world's own median beside it.
TEST(Eval, PooledRowsAreTheMedianOfEveryWorldsFramesWithAnIntervalOverWorlds) {
  auto world = [](const std::string& name, const std::vector<double>& overlaps, bool with_forest) {
    EvalWorld w;
    w.name = name;
    ArcEvalRow row;
    row.section = "field";
    row.cues = "L_appear";
    row.overlap = overlaps;
    row.theta_error_deg = row.dx_error_m = row.w_error_m = overlaps;
    row.frames = static_cast<int>(overlaps.size());
    row.median_overlap = common::Median(overlaps);
    w.result.rows.push_back(row);
    if (with_forest) {
      row.section = "forest";
      w.result.rows.push_back(row);
    }
    return w;
  };
  const std::vector<EvalWorld> worlds{world("a", {0.125, 0.25, 0.375}, false),
                                      world("b", {0.75, 0.875, 0.625, 1.0}, true),
                                      world("c", {0.5, 0.625}, false)};
  const std::vector<EvalPooledRow> rows = PoolEvalRows(worlds);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].section, "field");
  EXPECT_EQ(rows[0].worlds, 3);
  EXPECT_EQ(rows[0].frames, 9);
  EXPECT_EQ(rows[0].median_overlap.estimate, 0.625);  // of the nine frames
  EXPECT_EQ(rows[0].median_dx_error_m, 0.625);
  EXPECT_EQ(rows[0].world_median_overlap, (std::vector<double>{0.25, 0.8125, 0.5625}));
  // Drawing worlds: from all of a's frames (0.25) to all of b's (0.8125).
  EXPECT_LT(rows[0].median_overlap.lo, 0.625);
  EXPECT_GT(rows[0].median_overlap.hi, 0.625);
  EXPECT_GE(rows[0].median_overlap.lo, 0.25);
  EXPECT_LE(rows[0].median_overlap.hi, 0.8125);
  // A section only one world has: that world's figures, no spread.
  EXPECT_EQ(rows[1].section, "forest");
  EXPECT_EQ(rows[1].worlds, 1);
  EXPECT_EQ(rows[1].median_overlap.estimate, 0.8125);
  EXPECT_EQ(rows[1].median_overlap.lo, 0.8125);
  EXPECT_EQ(rows[1].median_overlap.hi, 0.8125);
  EXPECT_TRUE(std::isnan(rows[1].world_median_overlap[0]));
  // Seeded: the same intervals again.
  EXPECT_EQ(PoolEvalRows(worlds)[0].median_overlap.lo, rows[0].median_overlap.lo);
}

// A population's worlds are the suite's: world 8 of the WCC summer course
// pooled alone is the file with its seeds set to 8, evaluated directly.
TEST(Eval, APopulationsWorldIsTheScenarioWithItsSeeds) {
  const std::string file = std::string(TRAIL_SOURCE_DIR) + "/scenarios/realism/wcc_summer.yaml";
  EvalPopulationOptions o;
  o.eval.length_m = 3;
  o.eval.step_m = 0.25;
  o.worlds = 2;
  common::ScratchFolder scratch("eval_test");
  const EvalPopulationResult r = EvaluatePopulation(file, o, (scratch.path() / "worlds").string());
  ASSERT_EQ(r.worlds.size(), 2u);
  const std::uint64_t first = LoadScenario(file).population.first_seed;
  EXPECT_EQ(r.worlds[1].seed, first + 1);
  EXPECT_EQ(r.worlds[1].name, "wcc_summer.w" + std::to_string(first + 1));
  Scenario direct = LoadPopulationWorld(file, first + 1);
  EXPECT_EQ(direct.world.seed, first + 1);
  EXPECT_EQ(direct.population.worlds, 1);
  const ArcEvalResult alone = EvaluateArcTracker(direct, o.eval);
  ASSERT_EQ(alone.rows.size(), r.worlds[1].result.rows.size());
  for (size_t i = 0; i < alone.rows.size(); ++i) {
    EXPECT_EQ(alone.rows[i].overlap, r.worlds[1].result.rows[i].overlap) << i;
    EXPECT_EQ(alone.rows[i].dx_error_m, r.worlds[1].result.rows[i].dx_error_m) << i;
  }
  EXPECT_EQ(r.frames, r.worlds[0].result.frames + r.worlds[1].result.frames);
  // Different worlds, different frames.
  EXPECT_NE(r.worlds[0].result.rows[0].overlap, r.worlds[1].result.rows[0].overlap);
  // Bad options name themselves.
  o.worlds = -1;
  EXPECT_THROW(EvaluatePopulation(file, o, scratch.path().string()), common::ValidationError);
}

}  // namespace
}  // namespace trail::loop
