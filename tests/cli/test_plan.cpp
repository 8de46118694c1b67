// tourgen plan: the files of a plan, and exit 3 for stops the guide cannot reach; and
// docs/cli.md against every command's --help.
#include <gtest/gtest.h>

#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>
#include <nlohmann/json.hpp>

#include "cli/run_tourgen.h"
#include "test_paths.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

using test::runTourgen;
using test::slurp;

class CliPlan : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tourgen_plan_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  /// A tour of tests/data/good/two_rooms.wrl with the given stops (YAML list items).
  std::string tour(const std::string& stops) {
    const std::string p = (dir_ / ("tour" + std::to_string(n_++) + ".yaml")).string();
    std::ofstream(p) << "model: " << test::sourcePath("tests/data/good/two_rooms.wrl") << "\n"
                     << "guide:\n  start: {position: [2, 2], heading: 0}\n  stops:\n"
                     << stops;
    return p;
  }
  fs::path dir_;
  int n_ = 0;
};

TEST_F(CliPlan, WritesTheGuideCsvReportAndMap) {
  const fs::path out = dir_ / "out";
  const std::string t = tour("    - {position: [8, 8], dwell: 2, label: Corner}\n    - {position: [2, 8], dwell: 1}\n");
  const auto r = runTourgen({"plan", t, "--out", out.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"guide.csv", "report.json", "map.svg", "map.png", "walk.pgm", "walk.yaml", "sight.pgm",
                        "sight.yaml", "layout.json", "obstacles.json"})
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  const std::string csv = slurp(out / "guide.csv");
  ASSERT_EQ(csv.rfind("t,x,y,z,heading\n0.000,2.0000,", 0), 0u) << csv.substr(0, 80);
  const auto report = nlohmann::json::parse(slurp(out / "report.json"));
  EXPECT_GT(report["guide"]["length_m"].get<double>(), 10.0);
  EXPECT_GE(report["guide"]["min_clearance_m"].get<double>(), 0.3);
  EXPECT_EQ(report["guide"]["stops"].size(), 2u);
  EXPECT_TRUE(report["stage_times_s"].contains("guide"));
  // Rows: one per time step, the last at the end of the plan.
  const auto rows = std::count(csv.begin(), csv.end(), '\n') - 1;
  EXPECT_EQ(rows, static_cast<long>(std::lround(report["guide"]["duration_s"].get<double>() / 0.1)) + 1);
}

TEST_F(CliPlan, TheGuideWaitsForAMoverCrossingItsWayAndItsClosestApproachIsReported) {
  // A cylinder (radius 0.4 m) loops back and forth across the rooms at z = 5, 0.5 m/s, timed
  // (world time = tour time + 4) to be where the guide's walk to (8, 8) crosses z = 5.
  const fs::path out = dir_ / "movers";
  std::string t = tour("    - {position: [8, 8], dwell: 1}\n");
  std::ofstream(t, std::ios::app) << "world:\n  time_offset: 4\n  movers:\n"
                                     "    - {label: Cart, shape: {cylinder: [0.4, 1.0]}, path: [[1, 5], [9, 5]], speed: 0.5, loop: true}\n";
  const auto r = runTourgen({"plan", t, "--out", out.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("  guide        waited "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" s for Cart at ("), std::string::npos) << r.out;
  const auto report = nlohmann::json::parse(slurp(out / "report.json"));
  ASSERT_EQ(report["guide"]["waits"].size(), 1u) << report["guide"].dump();
  const auto& wait = report["guide"]["waits"][0];
  EXPECT_EQ(wait["for"], "Cart");
  EXPECT_GT(wait["duration_s"].get<double>(), 0);
  // It waits south of the cart's lane (z = 5), out of its way: 0.4 + 0.3 + 0.1 m from the line.
  EXPECT_LE(wait["at"][1].get<double>(), 5 - 0.8 + 1e-9);
  ASSERT_EQ(report["movers"].size(), 1u);
  const auto& g = report["movers"][0]["closest_to_guide"];
  EXPECT_EQ(report["movers"][0]["label"], "Cart");
  // The test's own look: the cart's centre at world time t (tour time + 4) on its loop of
  // 16 m at 0.5 m/s (x from 1 to 9 and back), the guide's rows of guide.csv, the radii 0.4 and 0.3.
  const auto cart_x = [](double world_t) {
    const double s = std::fmod(0.5 * world_t, 16.0);
    return s < 8 ? 1 + s : 9 - (s - 8);
  };
  std::istringstream rows(slurp(out / "guide.csv"));
  std::string line;
  std::getline(rows, line);
  double least = 1e9, max_step_m = 0, px = 0, pz = 0;
  bool first = true;
  while (std::getline(rows, line)) {
    double tt, x, y, z, h;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf", &tt, &x, &y, &z, &h), 5) << line;
    least = std::min(least, std::max(0.0, std::hypot(x - cart_x(tt + 4), z - 5) - 0.4) - 0.3);
    if (!first) max_step_m = std::max(max_step_m, std::hypot(x - px, z - pz));
    px = x, pz = z, first = false;
  }
  const double reported = g["clearance_m"].get<double>();
  EXPECT_LE(reported, least + 1e-9) << "it checks every row and more between them";
  // Between rows the guide moves at most max_step_m and the cart 0.05 m (a 0.1 s step).
  EXPECT_GE(reported, least - (max_step_m + 0.05)) << least;
  // Kept clear: 0.1 m beyond its radius at every row (guide.csv's 4 decimals aside), and
  // between rows to within the check's bound.
  EXPECT_GE(least, 0.1 - 1e-4);
  EXPECT_GE(reported, 0.1 - g["within_m"].get<double>());
  EXPECT_LE(g["within_m"].get<double>(), 0.02 + 1e-12);
  EXPECT_TRUE(report["movers"][0].contains("closest_to_camera"));
}

/// The test's own look at a plan folder against a box mover looping x 1..9 and back along z = 5
/// at 0.5 m/s (its centre's x at world time t), 2 m long, 2.5 m high, 1 m wide: the steps whose
/// camera (camera.csv) has a mover between it and the guide's chest (1.3 m) or head (1.75 m)
/// (guide.csv; the segments sampled at 1,000 points) and the steps whose camera disk (0.2 m)
/// overlaps it.
std::pair<int, int> truckCuts(const fs::path& out, double time_offset_s) {
  const auto rows = [](const std::string& text) { return test::csvNumbers(text); };
  const auto cam = rows(slurp(out / "camera.csv")), guide = rows(slurp(out / "guide.csv"));
  EXPECT_EQ(cam.size(), guide.size());
  int cut = 0, inside = 0;
  for (std::size_t k = 0; k < cam.size() && k < guide.size(); ++k) {
    const double s = std::fmod(0.5 * (cam[k][0] + time_offset_s), 16.0), X = s < 8 ? 1 + s : 9 - (s - 8);
    const double x0 = cam[k][1], y0 = cam[k][2], z0 = cam[k][3];
    bool hit = false;
    for (const double gy : {1.3, 1.75})
      for (int i = 0; i <= 1000 && !hit; ++i) {
        const double f = i / 1000.0;
        const double x = x0 + f * (guide[k][1] - x0), z = z0 + f * (guide[k][3] - z0), y = y0 + f * (gy - y0);
        hit = std::fabs(x - X) <= 1 && std::fabs(z - 5) <= 0.5 && y <= 2.5;
      }
    cut += hit;
    const double dx = std::max(0.0, std::fabs(x0 - X) - 1), dz = std::max(0.0, std::fabs(z0 - 5) - 0.5);
    inside += std::hypot(dx, dz) < 0.2;
  }
  return {cut, inside};
}

TEST_F(CliPlan, TheCameraKeepsClearOfATallMoverAndSeesPastIt) {
  const std::string still = tour("    - {position: [8, 8], dwell: 1}\n");
  std::string moving = tour("    - {position: [8, 8], dwell: 1}\n");
  std::ofstream(moving, std::ios::app)
      << "world:\n  time_offset: 9\n  movers:\n"
         "    - {label: Truck, shape: {box: [2, 2.5, 1]}, path: [[1, 5], [9, 5]], speed: 0.5, loop: true}\n";
  // Planned without the truck, the camera has it in the way: the scene bites.
  auto r = runTourgen({"plan", still, "--out", (dir_ / "still").string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto [cut_still, in_still] = truckCuts(dir_ / "still", 9);
  EXPECT_GT(cut_still + in_still, 0);
  // Planned with it (both planners): never in it, never behind it.
  for (const char* planner : {"best-first", "optimal"}) {
    SCOPED_TRACE(planner);
    const fs::path out = dir_ / (std::string("moving-") + planner);
    r = runTourgen({"plan", moving, "--planner", planner, "--out", out.string()});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE((r.out + r.err).find("camera.smoothing is not applied with world.movers"), std::string::npos) << r.out << r.err;
    const auto [cut, inside] = truckCuts(out, 9);
    EXPECT_EQ(cut, 0);
    EXPECT_EQ(inside, 0);
    const auto report = nlohmann::json::parse(slurp(out / "report.json"));
    EXPECT_EQ(report["movers"][0]["camera_steps_in_it_or_sight_cut"], 0);
    EXPECT_EQ(report["movers"][0]["under_camera"], false);
  }
  // The receding camera does not see movers yet: said, exit 2.
  r = runTourgen({"plan", moving, "--planner", "receding", "--out", (dir_ / "receding").string()});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("world.movers: the receding camera does not see them yet"), std::string::npos) << r.err;
}

TEST_F(CliPlan, TheGuideKeepsClearOfTheAreaAModelsMovingPartSweepsOverTheTour) {
  // The crate slides x 5 .. 8 .. 5 along z = 5 (tests/data/scene/anim/two_rooms_sliding.wrl): its
  // footprint sweeps x 4.05 .. 8.95, z 4.05 .. 5.95. The test's own look: each guide.csv row's
  // distance to that rectangle.
  const auto least = [](const fs::path& out) {
    std::istringstream rows(slurp(out / "guide.csv"));
    std::string line;
    std::getline(rows, line);
    double d = 1e9;
    while (std::getline(rows, line)) {
      double tt, x, y, z, h;
      EXPECT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf", &tt, &x, &y, &z, &h), 5) << line;
      d = std::min(d, std::hypot(std::max({0.0, 4.05 - x, x - 8.95}), std::max({0.0, 4.05 - z, z - 5.95})));
    }
    return d;
  };
  std::string still = tour("    - {position: [8, 8], dwell: 1}\n");
  auto r = runTourgen({"plan", still, "--out", (dir_ / "still").string()});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_LT(least(dir_ / "still"), 0.3) << "with the crate at rest, the walk crosses where it slides";
  const std::string sliding = (dir_ / "sliding.yaml").string();
  std::ofstream(sliding) << "model: " << test::sourcePath("tests/data/scene/anim/two_rooms_sliding.wrl") << "\n"
                         << "guide:\n  start: {position: [2, 2], heading: 0}\n  stops:\n    - {position: [8, 8], dwell: 1}\n";
  r = runTourgen({"plan", sliding, "--out", (dir_ / "sliding").string()});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE((r.out + r.err).find("the plans keep clear of the area its moving parts sweep over the tour"), std::string::npos)
      << r.out << r.err;
  EXPECT_GE(least(dir_ / "sliding"), 0.3) << "the guide's radius";
  const auto report = nlohmann::json::parse(slurp(dir_ / "sliding" / "report.json"));
  EXPECT_GT(report["moving_parts"]["walk"]["cells_blocked"].get<int>(), 0);
  EXPECT_EQ(report["moving_parts"]["sight"]["cells_blocked"].get<int>(), 0) << "a 1 m crate is below the sight band";
  EXPECT_GE(report["moving_parts"]["window_s"][1].get<double>(), report["guide"]["duration_s"].get<double>());
}

TEST_F(CliPlan, AMoverWhosePathRunsThroughAWallIsSaidAtItsLine) {
  // From the east room to the west one along z = 1.5, through the dividing wall (x 9.85..10.15).
  std::string t = tour("    - {position: [3, 8], dwell: 1}\n");
  std::ofstream(t, std::ios::app) << "world:\n  movers:\n"
                                     "    - {label: Ghost, shape: {cylinder: [0.3, 1.0]}, path: [[15, 1.5], [5, 1.5]], speed: 1}\n"
                                     "    - {label: Cart, shape: {cylinder: [0.3, 1.0]}, path: [[12, 1.5], [18, 1.5]], speed: 1}\n";
  const auto r = runTourgen({"plan", t, "--out", (dir_ / "ghost").string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string said = r.out + r.err;
  EXPECT_NE(said.find(t + ":8: warning: world.movers \"Ghost\": its path runs into an obstacle of the model at (10."),
            std::string::npos) << said;
  EXPECT_EQ(said.find("\"Cart\": its path runs into"), std::string::npos) << "the east room's cart stays in the open";
}

TEST_F(CliPlan, AMoverThatStopsInTheGuidesWayIsInfeasibleAtItsLineWithWhereAndWhen) {
  // A once-mover that drives to (7, 5.4), on the guide's walk to (8, 8), and stays there.
  std::string t = tour("    - {position: [8, 8], dwell: 1}\n");
  std::ofstream(t, std::ios::app) << "world:\n  movers:\n"
                                     "    - {label: Cart, shape: {cylinder: [0.4, 1.0]}, path: [[1, 5.4], [7, 5.4]], speed: 2}\n";
  const auto r = runTourgen({"plan", t, "--out", (dir_ / "parked").string()});
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find(t + ":8: error: the guide cannot keep clear of mover Cart: at t = "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("move the mover's path or start, or the stops"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "parked"));
}

TEST_F(CliPlan, InfeasibleStopsExitThreeNamingTheStopAndANearFreePoint) {
  // In the crate (x 4.05..5.95, z 4.05..5.95):
  std::string t = tour("    - {position: [3, 3], dwell: 1}\n    - {position: [5, 5], dwell: 1, label: Crate}\n");
  auto r = runTourgen({"plan", t, "--out", (dir_ / "a").string()});
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find(t + ":6: error: stop 2 \"Crate\" at (5.00, 5.00) lies inside an obstacle"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nearest free point"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "a"));
  // In the other room:
  t = tour("    - {position: [15, 5], dwell: 1, label: East room}\n");
  r = runTourgen({"plan", t, "--out", (dir_ / "b").string()});
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find(":5: error: stop 1 \"East room\" at (15.00, 5.00) cannot be reached from the start"), std::string::npos) << r.err;
  // Outside the model: a tour error (exit 2).
  t = tour("    - {position: [50, 5], dwell: 1}\n");
  r = runTourgen({"plan", t, "--out", (dir_ / "c").string()});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(":5: error: guide.stops[0].position (50, 5) lies outside the model"), std::string::npos) << r.err;
  // Bad tour files exit 2 through the command as well.
  t = tour("    - {position: [8, 8], dwel: 1}\n");
  r = runTourgen({"plan", t, "--out", (dir_ / "d").string()});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(":5: error: unknown key \"guide.stops[0].dwel\"; did you mean \"dwell\"?"), std::string::npos) << r.err;
}

TEST_F(CliPlan, AZeroLengthTourExitsTwoAndWritesNothing) {
  const fs::path out = dir_ / "zero";
  const auto r = runTourgen({"plan", tour("    - {position: [2, 2], dwell: 0}\n"), "--out", out.string()});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(":5: error: the tour has zero length"), std::string::npos) << r.err;  // the stop's line
  EXPECT_FALSE(fs::exists(out));
  // Dwelling at the start is a tour (the guide stands, the camera films it).
  EXPECT_EQ(runTourgen({"plan", tour("    - {position: [2, 2], dwell: 2}\n"), "--out", out.string()}).status, 0);
}

TEST_F(CliPlan, ABadObstacleThatAppearsIsRefusedAtItsLineAndWritesNothing) {
  // online.edits (issue 19; tests/cli/test_world_edits.cpp): one appearing after the tour's
  // end exits 2 naming its line, and writes nothing; one inside the tour is planned.
  const std::string stops = "    - {position: [3, 6], dwell: 1}\n";
  const std::string p = tour(stops + "online:\n  edits: [{at: 3000, box: [1, 1, 2, 2]}]\n");
  const fs::path out = dir_ / "online_out";
  const auto r = runTourgen({"plan", p, "--out", out.string()});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(p + ":7: error: online.edits[0].at 3000 s is after the tour's end"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(runTourgen({"plan", tour(stops + "online: {mode: none}\n"), "--out", (dir_ / "none").string()}).status, 0);
}

/// The executed camera (camera.csv) against its plan (camera_planned.csv): rows, and how
/// many differ in (l, alpha).
int differingRows(const std::string& a, const std::string& b) {
  std::istringstream x(a), y(b);
  std::string la, lb;
  int n = 0;
  while (std::getline(x, la) && std::getline(y, lb)) n += la != lb;
  return n;
}

TEST_F(CliPlan, ARecordedDragIsExecutedSafelyLoggedAndDrawnInBothModes) {
  const std::string stops = "    - {position: [8, 8], dwell: 1}\n    - {position: [2, 8], dwell: 1}\n";
  // A drag: alpha up for 2 s, l up for 2 s, then both down, one CT'' step per 0.1 s.
  const std::string drag = (dir_ / "drag.csv").string();
  {
    std::ofstream f(drag);
    f << "# a recorded drag\nt,dl,dalpha\n";
    for (int k = 10; k < 30; ++k) f << k * 0.1 << ",0,3\n";
    for (int k = 40; k < 60; ++k) f << k * 0.1 << ",0.1,0\n";
    for (int k = 70; k < 90; ++k) f << k * 0.1 << ",-0.1,-3\n";
  }
  const std::string plain = tour(stops);
  ASSERT_EQ(runTourgen({"plan", plain, "--out", (dir_ / "plain").string()}).status, 0);
  nlohmann::json online[2];
  int m = 0;
  for (const char* mode : {"safe-path", "viability"}) {
    const std::string t = tour(stops);
    std::ofstream(t, std::ios::app) << "online: {mode: " << mode << "}\n";
    const fs::path out = dir_ / mode;
    const auto r = runTourgen({"plan", t, "--out", out.string(), "--commands", drag});
    ASSERT_EQ(r.status, 0) << r.err;
    for (const char* f : {"camera.csv", "camera_planned.csv", "online.csv", "map.png"}) EXPECT_TRUE(fs::exists(out / f)) << f;
    // The plan is the plan without commands (before smoothing: camera_raw.csv there); the
    // executed camera left it.
    EXPECT_EQ(slurp(out / "camera_planned.csv"), slurp(dir_ / "plain" / "camera_raw.csv"));
    EXPECT_GT(differingRows(slurp(out / "camera.csv"), slurp(out / "camera_planned.csv")), 10) << mode;
    const auto report = nlohmann::json::parse(slurp(out / "report.json"));
    online[m] = report["online"];
    EXPECT_EQ(online[m]["mode"], mode);
    EXPECT_EQ(online[m]["pushes"], 60);
    // Audited like every plan: never out of view, never over v_max.
    EXPECT_EQ(report["camera"]["occluded_steps"], 0);
    EXPECT_EQ(report["camera"]["vmax_violations"], 0);
    // online.csv: one row per execution step; the counts add up.
    const std::string csv = slurp(out / "online.csv");
    ASSERT_EQ(csv.rfind("t,dl,dalpha,accepted,reason,visited,microseconds,figure5_visited,figure5_microseconds\n", 0), 0u);
    const long rows = std::count(csv.begin(), csv.end(), '\n') - 1;
    EXPECT_EQ(rows, online[m]["execution_steps"].get<long>());
    const auto& refused = online[m]["refused"];
    EXPECT_EQ(online[m]["accepted"].get<int>() + refused["collision"].get<int>() + refused["no_return"].get<int>() +
                  refused["speed"].get<int>() + refused["out_of_range"].get<int>(),
              60);
    EXPECT_GT(online[m]["accepted"].get<int>(), 10) << mode;
    ++m;
  }
  // From one and the same state, every command Figure 5 accepts is viable (a theorem, unlike
  // "viability accepts at least as many over a drag": the two executions part).
  EXPECT_TRUE(online[1].contains("paper_mode_would_refuse_although_safe"));
  ASSERT_TRUE(online[1].contains("figure5_comparison"));
  EXPECT_EQ(online[1]["figure5_comparison"]["accepted_unsafe"], 0);
  // Without smoothing, report.json's cost is the executed path's, not the plan's.
  const std::string t = tour(stops);
  std::ofstream(t, std::ios::app) << "online: {mode: safe-path}\n";
  ASSERT_EQ(runTourgen({"plan", t, "--out", (dir_ / "executed").string(), "--commands", drag, "--no-smoothing"}).status, 0);
  ASSERT_EQ(runTourgen({"plan", plain, "--out", (dir_ / "planned").string(), "--no-smoothing"}).status, 0);
  const auto executed = nlohmann::json::parse(slurp(dir_ / "executed" / "report.json"));
  const auto planned = nlohmann::json::parse(slurp(dir_ / "planned" / "report.json"));
  EXPECT_GT(std::fabs(executed["camera"]["cost"]["total"].get<double>() - planned["camera"]["cost"]["total"].get<double>()), 1.0);
}

TEST_F(CliPlan, ADragThatPushesTheHeightIsExecutedOverTheLevelsInBothModes) {
  // tours/hall-heights.yaml (camera height levels; a level of 0.4 m is vz_max · dt exactly)
  // under a drag whose fourth column pushes the height, and windows with `height`.
  std::string text = slurp(test::sourcePath("tours/hall-heights.yaml"));
  const std::string rel = "model: ../models/hall-heights.wrl";
  ASSERT_NE(text.find(rel), std::string::npos);
  text.replace(text.find(rel), rel.size(), "model: " + test::sourcePath("models/hall-heights.wrl"));
  const std::string drag = (dir_ / "drag.csv").string();
  {
    std::ofstream f(drag);
    f << "t,dl,dalpha,dh\n";
    for (int k = 0; k < 40; ++k) f << 2 + 0.5 * k << ",0,0," << (k % 4 < 2 ? 0.4 : -0.4) << "\n";
    f << "25,0.1,0\n";  // three columns: no height push
  }
  for (const char* mode : {"safe-path", "viability"}) {
    SCOPED_TRACE(mode);
    const fs::path t = dir_ / (std::string("hall-") + mode + ".yaml");
    std::ofstream(t) << text << "\nonline: {mode: " << mode << "}\n";
    const fs::path out = dir_ / mode;
    const auto r = runTourgen({"plan", t.string(), "--out", out.string(), "--commands", drag});
    ASSERT_EQ(r.status, 0) << r.err;
    const auto report = nlohmann::json::parse(slurp(out / "report.json"));
    const auto& online = report["online"];
    EXPECT_EQ(online["pushes"], 41);
    EXPECT_GT(online["accepted"].get<int>(), 10);
    // The executed camera: legal in the columns, within v_max and vz_max, and clear of the
    // model's triangles (steps, bodies and the moves between them).
    EXPECT_EQ(report["camera"]["occluded_steps"], 0);
    EXPECT_EQ(report["camera"]["vmax_violations"], 0);
    EXPECT_EQ(report["audit3d"]["occluded_steps"], 0);
    EXPECT_EQ(report["audit3d"]["body_collisions"], 0);
    EXPECT_EQ(report["audit3d"]["move_collisions"], 0);
    if (std::string(mode) == "viability") {
      EXPECT_EQ(online["figure5_comparison"]["accepted_unsafe"], 0);
    }
    // online.csv has the dh column; an accepted height push moved the camera's y by one level.
    std::istringstream csv(slurp(out / "online.csv"));
    std::string line;
    std::getline(csv, line);
    EXPECT_EQ(line, "t,dl,dalpha,dh,accepted,reason,visited,microseconds,figure5_visited,figure5_microseconds");
    int height_pushes_accepted = 0;
    while (std::getline(csv, line)) {
      std::istringstream row(line);
      std::string c[5];
      for (std::string& x : c) std::getline(row, x, ',');
      height_pushes_accepted += std::stod(c[3]) != 0 && c[4] == "1";
    }
    EXPECT_GT(height_pushes_accepted, 5);
    EXPECT_GT(differingRows(slurp(out / "camera.csv"), slurp(out / "camera_planned.csv")), 5);
  }
  // A window's height push, read from the tour.
  const fs::path t = dir_ / "hall-window.yaml";
  std::ofstream(t) << text << "\nonline:\n  commands:\n    - {from: 3, to: 4, height: 0.4}\n";
  const auto r = runTourgen({"plan", t.string(), "--out", (dir_ / "window").string()});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "window" / "report.json"))["online"]["pushes"], 10);
  // online.edits stay refused with levels, at camera.height's line.
  const fs::path edits = dir_ / "hall-edits.yaml";
  std::ofstream(edits) << text << "\nonline:\n  edits:\n    - {at: 5, box: [0, 0, 1, 1]}\n";
  const auto refused = runTourgen({"plan", edits.string(), "--out", (dir_ / "edits").string()});
  EXPECT_EQ(refused.status, 2);
  EXPECT_NE(refused.err.find(":31: error: camera.height levels cannot be combined with online.edits"), std::string::npos)
      << refused.err;
}

TEST_F(CliPlan, HeightLevelsThatCannotBePlannedAreExitTwoAtCameraHeight) {
  // tours/hall-heights.yaml with one key changed each time: what the reader cannot know
  // (the time step, the camera's radius, the model's top) is checked before planning.
  std::string text = slurp(test::sourcePath("tours/hall-heights.yaml"));
  const std::string rel = "model: ../models/hall-heights.wrl";
  ASSERT_NE(text.find(rel), std::string::npos);
  text.replace(text.find(rel), rel.size(), "model: " + test::sourcePath("models/hall-heights.wrl"));
  auto with = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    EXPECT_NE(t.find(from), std::string::npos) << from;
    if (t.find(from) != std::string::npos) t.replace(t.find(from), from.size(), to);
    return t;
  };
  const struct {
    std::string tour;
    const char* says;
  } cases[] = {
      {with("  vertical_speed: 4.0", "  vertical_speed: 3.99"), ":31: error: camera.height.step 0.40 m is more than the camera climbs"},
      {with("  radius: 0.2\n", "  radius: 0.19\n"), ":31: error: camera.height.step 0.40 m is more than the camera's diameter"},
      {with("{min: 1.3, max: 4.1, step: 0.4, neutral: 1.7}", "{min: 0.1, max: 4.1, step: 0.4, neutral: 1.7}"),
       ":31: error: camera.height.min 0.10 m puts the camera's body"},
      {with("layout:\n", "layout:\n  ceiling: 4.2\n"), "error: layout.ceiling 4.20 m is below the highest camera"},
  };
  int n = 0;
  for (const auto& c : cases) {
    const fs::path t = dir_ / ("refused" + std::to_string(n++) + ".yaml");
    std::ofstream(t) << c.tour;
    const auto r = runTourgen({"plan", t.string(), "--out", (dir_ / ("o" + std::to_string(n))).string()});
    EXPECT_EQ(r.status, 2) << c.says << "\n" << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / ("o" + std::to_string(n)))) << "no output folder";
  }
  // At the boundary (the tour as written): vertical_speed exactly a level per step (4 m/s x
  // 0.1 s = 0.4 m), the radius exactly half the step (0.2 m).
  const fs::path ok = dir_ / "boundary.yaml";
  std::ofstream(ok) << text;
  const auto r = runTourgen({"plan", ok.string(), "--out", (dir_ / "boundary").string(), "--planner", "best-first"});
  EXPECT_EQ(r.status, 0) << r.err;
}

TEST_F(CliPlan, ViabilityReportsItsOwnWorkAndTheFigure5ComparisonsApart) {
  // In viability mode every command is also decided as Figure 5 would (to count the safe ones
  // it refuses); that search's cells and time are not the mode's: report.json, online.csv and
  // the CLI line give the mode's own (a table look-up: no cell visited) and the comparison's
  // apart, and the paper's mode has no comparison.
  const std::string stops = "    - {position: [8, 8], dwell: 1}\n    - {position: [2, 8], dwell: 1}\n";
  const std::string drag = (dir_ / "drag.csv").string();
  {
    std::ofstream f(drag);
    for (int k = 10; k < 30; ++k) f << k * 0.1 << ",0,3\n";
    for (int k = 40; k < 60; ++k) f << k * 0.1 << ",0.1,0\n";
  }
  for (const char* mode : {"viability", "safe-path"}) {
    SCOPED_TRACE(mode);
    const bool viability = std::string(mode) == "viability";
    const std::string t = tour(stops);
    std::ofstream(t, std::ios::app) << "online: {mode: " << mode << "}\n";
    const fs::path out = dir_ / mode;
    const auto r = runTourgen({"plan", t, "--out", out.string(), "--commands", drag});
    ASSERT_EQ(r.status, 0) << r.err;
    const auto online = nlohmann::json::parse(slurp(out / "report.json"))["online"];
    // online.csv, read here: the mode's own cells and the comparison's, per row.
    std::istringstream csv(slurp(out / "online.csv"));
    std::string line;
    std::getline(csv, line);
    EXPECT_EQ(line, "t,dl,dalpha,accepted,reason,visited,microseconds,figure5_visited,figure5_microseconds");
    long rows = 0, own_visited = 0, f5_rows = 0, f5_visited = 0;
    while (std::getline(csv, line)) {
      std::vector<std::string> cols;
      std::stringstream cells(line);
      for (std::string c; std::getline(cells, c, ',');) cols.push_back(c);
      if (!line.empty() && line.back() == ',') cols.push_back("");
      ASSERT_EQ(cols.size(), 9u) << line;
      ++rows, own_visited += std::stol(cols[5]);
      if (!cols[7].empty()) ++f5_rows, f5_visited += std::stol(cols[7]);
      EXPECT_EQ(cols[7].empty(), cols[8].empty()) << line;
    }
    ASSERT_EQ(rows, online["execution_steps"].get<long>());
    EXPECT_NEAR(online["visited_per_step"]["mean"].get<double>(), double(own_visited) / rows, 1e-9);
    EXPECT_NE(r.out.find("cells visited, "), std::string::npos) << r.out;
    if (viability) {
      EXPECT_EQ(own_visited, 0) << "the viability mode looks its commands up";
      EXPECT_EQ(online["visited_per_step"]["max"], 0);
      ASSERT_TRUE(online.contains("figure5_comparison"));
      const auto& f5 = online["figure5_comparison"];
      EXPECT_EQ(f5_rows, f5["commands_compared"].get<long>()) << "a comparison in online.csv for each one counted";
      EXPECT_GT(f5_rows, 0);
      EXPECT_GT(f5_visited, 0) << "Figure 5 searched";
      EXPECT_NEAR(f5["visited_per_step"]["mean"].get<double>(), double(f5_visited) / rows, 1e-9);
      EXPECT_NE(r.out.find("the comparison with Figure 5 (not the mode's work)"), std::string::npos) << r.out;
    } else {
      EXPECT_EQ(f5_rows, 0);
      EXPECT_GT(own_visited, 0) << "the paper's mode searched";
      EXPECT_FALSE(online.contains("figure5_comparison"));
      EXPECT_EQ(r.out.find("the comparison with Figure 5"), std::string::npos) << r.out;
    }
  }
}

TEST_F(CliPlan, OnlineCommandsInTheTourAndBadCommandFilesAreCheckedAtTheirLine) {
  const std::string stops = "    - {position: [8, 8], dwell: 1}\n";
  // Windows in the tour file: 2 s of +3 deg per step.
  std::string t = tour(stops);
  std::ofstream(t, std::ios::app) << "online:\n  commands:\n    - {from: 1, to: 3, angle: 3}\n";
  auto r = runTourgen({"plan", t, "--out", (dir_ / "windows").string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto report = nlohmann::json::parse(slurp(dir_ / "windows" / "report.json"));
  EXPECT_EQ(report["online"]["pushes"], 20);
  EXPECT_EQ(report["online"]["mode"], "safe-path");
  t = tour(stops);
  std::ofstream(t, std::ios::app) << "online:\n  commands:\n    - {from: 3, to: 1, angle: 3}\n";
  r = runTourgen({"plan", t, "--out", (dir_ / "bad").string()});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(":8: error: online.commands[0].to must be after from"), std::string::npos) << r.err;
  // The reactive camera has no plan to return to.
  t = tour(stops);
  std::ofstream(t, std::ios::app) << "planner: reactive\nonline: {mode: viability}\n";
  r = runTourgen({"plan", t, "--out", (dir_ / "bad").string()});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("choose planner best-first or optimal"), std::string::npos) << r.err;
  // Bad rows of a commands file: each named by its line.
  struct Case {
    std::string text;
    std::string words;
  } cases[] = {{"t,dl,dalpha\n1,0,3\nx,0,3\n", ":3: error: column 1 is not a finite number"},
               {"1,0\n", ":1: error: expected 3 or 4 comma-separated values"},
               // A height push on a camera of one height: refused at its line, not on every step.
               {"1,0,0,0.4\n", ":1: error: dh pushes the camera's height, which has one level"},
               {"1,0,3,4,5\n", ":1: error: more than 4 values"},
               {"2,0,3\n1,0,3\n", ":2: error: t must increase"},
               {"1,0,3\n1.04,0,3\n", ":2: error: falls on the same time step as line 1"},
               {"1,11,0\n", ":1: error: dl must be within -10 .. 10 m per step"},
               {"1,0,nan\n", ":1: error: column 3 is not a finite number"},
               // lround(1e300 / dt) overflowed to a negative step: the row was applied at t = 0.
               {"1e300,0,3\n", ":1: error: t = 1e+300 s is past the tour's last execution step"},
               {"1,0,3\n1e300,0,3\n", ":2: error: t = 1e+300 s is past the tour's last execution step"}};
  for (const Case& c : cases) {
    const std::string f = (dir_ / "bad.csv").string();
    std::ofstream(f) << c.text;
    r = runTourgen({"plan", tour(stops), "--out", (dir_ / "bad").string(), "--commands", f});
    EXPECT_EQ(r.status, 2) << c.text;
    EXPECT_NE(r.err.find(f + c.words), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  // A denormal (strtod's ERANGE on underflow) is a finite number, not a refusal; 1e400 is not.
  {
    const std::string f = (dir_ / "tiny.csv").string();
    std::ofstream(f) << "1,1e-320,0\n";
    const auto tiny = runTourgen({"plan", tour(stops), "--out", (dir_ / "tiny").string(), "--commands", f});
    EXPECT_EQ(tiny.status, 0) << tiny.err;
    std::ofstream(f) << "1,1e400,0\n";
    const auto huge = runTourgen({"plan", tour(stops), "--out", (dir_ / "huge").string(), "--commands", f});
    EXPECT_EQ(huge.status, 2) << huge.err;
    EXPECT_NE(huge.err.find(f + ":1: error: column 2 is not a finite number"), std::string::npos) << huge.err;
  }
  // The tour's end, from a plan without commands (camera.csv: one row per time step, t = k dt):
  // a row at the last execution step (t_c = steps - 2) is executed; one a step later is past it.
  {
    ASSERT_EQ(runTourgen({"plan", tour(stops), "--out", (dir_ / "ends").string(), "--no-smoothing"}).status, 0);
    std::istringstream csv(slurp(dir_ / "ends" / "camera.csv"));
    std::string line;
    std::vector<double> times;
    std::getline(csv, line);  // the header
    while (std::getline(csv, line)) times.push_back(std::stod(line));
    ASSERT_GT(times.size(), 10u);
    const std::size_t steps = times.size();
    const double last = times[steps - 2], after = times[steps - 1];
    const std::string f = (dir_ / "ends.csv").string();
    char row[64];
    std::snprintf(row, sizeof row, "%.17g,0,3\n", last);
    std::ofstream(f) << row;
    const auto at_last = runTourgen({"plan", tour(stops), "--out", (dir_ / "at_last").string(), "--commands", f});
    ASSERT_EQ(at_last.status, 0) << at_last.err;
    std::istringstream log(slurp(dir_ / "at_last" / "online.csv"));
    std::vector<std::string> rows;
    while (std::getline(log, line)) rows.push_back(line);
    ASSERT_EQ(rows.size(), steps) << "a header and one row per execution step";
    EXPECT_NEAR(std::stod(rows.back()), last, 1e-3);
    EXPECT_NE(rows.back().find(",0.0000,3.000,"), std::string::npos) << "the push is executed at the last step: " << rows.back();
    std::snprintf(row, sizeof row, "%.17g,0,3\n", after);
    std::ofstream(f) << row;
    const auto past = runTourgen({"plan", tour(stops), "--out", (dir_ / "past").string(), "--commands", f});
    EXPECT_EQ(past.status, 2) << past.err;
    EXPECT_NE(past.err.find(f + ":1: error: t = "), std::string::npos) << past.err;
    EXPECT_NE(past.err.find("s is past the tour's last execution step"), std::string::npos) << past.err;
    EXPECT_FALSE(fs::exists(dir_ / "past"));
  }
  r = runTourgen({"plan", tour(stops), "--out", (dir_ / "bad").string(), "--commands", (dir_ / "none.csv").string()});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("no such commands file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "bad"));
}

TEST_F(CliPlan, AStopAtAWallIsMovedWithAWarning) {
  const std::string t = tour("    - {position: [8, 0.45], dwell: 1, label: Wall}\n");
  const auto r = runTourgen({"plan", t, "--out", (dir_ / "w").string()});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("warning: stop 1 \"Wall\" is"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("moved by"), std::string::npos) << r.out;
}

// A straight walk with w3 = w4 = 0 and the camera starting at l0: the plan costs 0 (it follows
// rigidly) and the smoothed camera a little (it lags while the guide speeds up). The CLI line
// says the change as a difference, from report.json's own costs, never "+0.0 %".
TEST_F(CliPlan, TheSmoothingLineSaysAChangeFromARawCostOfZeroAsADifference) {
  std::ofstream(dir_ / "hall.wrl") << "#VRML V2.0 utf8\n"
                                      "Transform { translation 0 -0.05 0 children Shape { geometry Box { size 20 0.1 20 } } }\n"
                                      "Transform { translation 0 1 -9 children Shape { geometry Box { size 20 2 0.2 } } }\n";
  const std::string t = (dir_ / "straight.yaml").string();
  std::ofstream(t) << "model: hall.wrl\nguide:\n  start: {position: [-5, 0], heading: 0}\n  stops:\n"
                      "    - {position: [5, 0], dwell: 1}\n"
                      "preferences:\n  - {from: 0, to: 1000, l0: 3.0, alpha0: 0, w: [1, 1, 0, 0]}\n";
  const auto r = runTourgen({"plan", t, "--out", (dir_ / "s").string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto report = nlohmann::json::parse(slurp(dir_ / "s" / "report.json"));
  const double raw = report["camera"]["smoothing"]["raw_cost"].get<double>();
  const double smoothed = report["camera"]["cost"]["total"].get<double>();
  ASSERT_EQ(raw, 0.0) << "the scenario needs a plan of cost 0";
  ASSERT_GT(smoothed, 0.005) << "the scenario needs smoothing to change the cost";
  EXPECT_EQ(r.out.find("+0.0 %"), std::string::npos) << r.out;
  char expected[64];
  std::snprintf(expected, sizeof expected, "(raw 0.0, %+.2f)", smoothed - raw);
  EXPECT_NE(r.out.find(expected), std::string::npos) << expected << " in " << r.out;
}

}  // namespace
}  // namespace tourgen

namespace tourgen {
namespace {

TEST(CliPlanCamera, TheSameTourTwiceGivesByteIdenticalCameraCsv) {
  const fs::path a = fs::temp_directory_path() / ("tourgen_det_a_" + std::to_string(::getpid()));
  const fs::path b = fs::temp_directory_path() / ("tourgen_det_b_" + std::to_string(::getpid()));
  const std::string tour = test::sourcePath("tours/factory-demo.yaml");
  ASSERT_EQ(test::runTourgen({"plan", tour, "--out", a.string()}).status, 0);
  ASSERT_EQ(test::runTourgen({"plan", tour, "--out", b.string()}).status, 0);
  const std::string ca = test::slurp(a / "camera.csv"), cb = test::slurp(b / "camera.csv");
  EXPECT_GT(ca.size(), 1000u);
  EXPECT_EQ(ca, cb);
  EXPECT_EQ(test::slurp(a / "guide.csv"), test::slurp(b / "guide.csv"));
  EXPECT_EQ(ca.rfind("t,x,y,z,look_x,look_y,look_z,l,alpha,beta\n", 0), 0u);
  const auto report = nlohmann::json::parse(test::slurp(a / "report.json"));
  EXPECT_EQ(report["camera"]["occluded_steps"], 0);
  EXPECT_EQ(report["camera"]["vmax_violations"], 0);
  // The VRML97/X3D export: written, and tour.wrl reads back (model inlined) without a warning
  // once the folder above both is the asset root (tour.wrl's Inline leaves its own folder).
  for (const char* f : {"tour.wrl", "tour.x3d", "camera_keyframes.json"}) EXPECT_TRUE(fs::exists(a / f)) << f;
  EXPECT_EQ(test::slurp(a / "tour.wrl"), test::slurp(b / "tour.wrl"));
  const auto inspect = test::runTourgen({"inspect", (a / "tour.wrl").string(), "--asset-root", "/"});
  EXPECT_EQ(inspect.status, 0) << inspect.err;
  EXPECT_NE(inspect.out.find("warnings    0"), std::string::npos) << inspect.out;
  EXPECT_NE(inspect.out.find("viewpoints  "), std::string::npos);
  const auto keys = nlohmann::json::parse(test::slurp(a / "camera_keyframes.json"));
  EXPECT_GT(keys["keyframes"].size(), 10u);
  EXPECT_LT(keys["keyframes"].size(), keys["planner_steps"].get<std::size_t>());
  fs::remove_all(a);
  fs::remove_all(b);
}

}  // namespace
}  // namespace tourgen

namespace tourgen {
namespace {

TEST(CliPlanCamera, TheDemoCameraDoesNotReverseWhileMoving) {
  // camera.csv of the demo tour, read here: consecutive moves more than 90 degrees apart, both
  // faster than 5 cm/s, are a reversal (issue 31: one at t = 45.0 s, 0.06 m/s, then 0.09 m/s
  // backwards). Counted here from the file, not from the report's own figure.
  const fs::path out = fs::temp_directory_path() / ("tourgen_reversals_" + std::to_string(::getpid()));
  ASSERT_EQ(test::runTourgen({"plan", test::sourcePath("tours/factory-demo.yaml"), "--out", out.string()}).status, 0);
  std::istringstream csv(test::slurp(out / "camera.csv"));
  std::string line;
  std::getline(csv, line);
  std::vector<std::array<double, 3>> txz;  // t, x, z
  while (std::getline(csv, line)) {
    double t, x, y, z;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &t, &x, &y, &z), 4) << line;
    txz.push_back({t, x, z});
  }
  fs::remove_all(out);
  ASSERT_GT(txz.size(), 100u);
  int reversals = 0;
  std::string where;
  for (std::size_t k = 1; k + 1 < txz.size(); ++k) {
    const double dt0 = txz[k][0] - txz[k - 1][0], dt1 = txz[k + 1][0] - txz[k][0];
    const double pu = (txz[k][1] - txz[k - 1][1]) / dt0, pv = (txz[k][2] - txz[k - 1][2]) / dt0;
    const double qu = (txz[k + 1][1] - txz[k][1]) / dt1, qv = (txz[k + 1][2] - txz[k][2]) / dt1;
    if (pu * qu + pv * qv < 0 && std::hypot(pu, pv) > 0.05 && std::hypot(qu, qv) > 0.05) {
      ++reversals;
      char b[96];
      std::snprintf(b, sizeof b, " t = %.1f s (%.3f, then %.3f m/s)", txz[k][0], std::hypot(pu, pv), std::hypot(qu, qv));
      where += b;
    }
  }
  EXPECT_EQ(reversals, 0) << where;
}

TEST(CliPlanCamera, NoCameraPathExitsThreeWithTimeAndPlace) {
  const fs::path dir = fs::temp_directory_path() / ("tourgen_nocam_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string tour = (dir / "far.yaml").string();
  // Rooms 9.4 m across: a camera that must stay 9-9.5 m from the guide never sees it.
  std::ofstream(tour) << "model: " << test::sourcePath("tests/data/good/two_rooms.wrl") << "\n"
                      << "guide:\n  start: {position: [2, 2], heading: 0}\n  stops:\n    - {position: [8, 8], dwell: 1}\n"
                      << "camera:\n  distance: {min: 9, neutral: 9.2, max: 9.5}\n";
  const auto r = test::runTourgen({"plan", tour, "--out", (dir / "out").string()});
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("no camera path keeps the guide in view"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("from t = 0.0 s, with the guide at (2.00, 2.00)"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tourgen

namespace tourgen {
namespace {

TEST(CliPlanCamera, FramingTooNearTheFrameEdgeExitsTwoAndAGoodOneIsKept) {
  const fs::path dir = fs::temp_directory_path() / ("tourgen_framing_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto tourWith = [&](const std::string& name, const std::string& camera) {
    const std::string tour = (dir / (name + ".yaml")).string();
    std::ofstream(tour) << "model: " << test::sourcePath("tests/data/good/two_rooms.wrl") << "\n"
                        << "guide:\n  start: {position: [2, 2], heading: 0}\n  stops:\n    - {position: [3, 6], dwell: 1}\n"
                        << "camera:\n  fov: 30\n" << camera << "render: {size: [640, 360]}\n";
    return tour;
  };
  // fov 30 deg in a 16:9 frame: half the horizontal field is 25.5 deg, beta at most 15.3 deg.
  const auto bad = test::runTourgen({"plan", tourWith("bad", "  framing: 20\n"), "--out", (dir / "bad").string()});
  EXPECT_EQ(bad.status, 2) << bad.err;
  EXPECT_NE(bad.err.find("camera.framing 20.0 deg puts the guide too near the frame's edge: at most 15.3 deg"),
            std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "bad"));
  const auto good = test::runTourgen({"plan", tourWith("good", "  framing: 10\n"), "--out", (dir / "good").string()});
  ASSERT_EQ(good.status, 0) << good.err;
  // The last rows (the guide dwelling at its stop): beta has settled on the framing.
  const std::string csv = test::slurp(dir / "good" / "camera.csv");
  const std::string last = csv.substr(csv.rfind('\n', csv.size() - 2) + 1);
  const double beta = std::stod(last.substr(last.rfind(',') + 1));
  EXPECT_NEAR(beta, 10.0, 0.05) << last;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tourgen

namespace tourgen {
namespace {

TEST(CliPlanCamera, AGuideTurningOnTheSpotIsNamedWhenTheCameraCannotFollow) {
  // An open floor (and a crate far off): the guide's start heading is 72 deg off its first stop and it turns on
  // the spot at 90 deg/s, which a camera 3 m behind cannot follow at 2 m/s.
  const fs::path dir = fs::temp_directory_path() / ("tourgen_spin_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "floor.wrl") << "#VRML V2.0 utf8\nTransform { translation 5 -0.05 5 children Shape { geometry Box { size 12 0.1 12 } } }\n"
                                   << "Transform { translation 9 1 9 children Shape { geometry Box { size 1 2 1 } } }\n";
  std::ofstream(dir / "spin.yaml") << "model: floor.wrl\nguide:\n  start: {position: [2, 2], heading: 0}\n  stops:\n"
                                   << "    - {position: [3, 5], dwell: 0.5}\n";
  const auto r = test::runTourgen({"plan", (dir / "spin.yaml").string(), "--out", (dir / "out").string()});
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("the guide turns on the spot there at 90 deg/s"), std::string::npos) << r.err;
  // Starting nearer, the camera can follow.
  std::ofstream(dir / "spin.yaml", std::ios::app) << "camera:\n  start: {distance: 1.0}\n";
  EXPECT_EQ(test::runTourgen({"plan", (dir / "spin.yaml").string(), "--out", (dir / "out").string()}).status, 0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tourgen

namespace tourgen {
namespace {

TEST(CliBenchPaper, RunsThePapersExperimentAndDrawsFigure3WithItsEffectInNumbers) {
  const fs::path dir = fs::temp_directory_path() / ("tourgen_fig3_" + std::to_string(::getpid()));
  const auto r = test::runTourgen({"bench", "paper", "--runs", "1", "--json", "--maps", dir.string(), "--tour",
                                   test::sourcePath("tours/paper-scenario.yaml")});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["scenario"]["workspace_cells"][0], 128);
  EXPECT_EQ(j["scenario"]["time_steps"], 302);
  ASSERT_EQ(j["results"].size(), 2u);
  const auto& a = j["results"][0]["best_first"]["deviation"];  // prefer distance
  const auto& b = j["results"][1]["best_first"]["deviation"];  // prefer angle
  EXPECT_LT(a["mean_abs_l_minus_l0_m"].get<double>(), b["mean_abs_l_minus_l0_m"].get<double>());
  EXPECT_LT(b["mean_abs_alpha_minus_alpha0_deg"].get<double>(), a["mean_abs_alpha_minus_alpha0_deg"].get<double>());
  for (const auto& res : j["results"]) {
    EXPECT_EQ(res["best_first"]["occluded_steps"], 0);
    EXPECT_EQ(res["optimal"]["vmax_violations"], 0);
    EXPECT_LE(res["optimal"]["cost"].get<double>(), res["best_first"]["cost"].get<double>() + 1e-9);
  }
  for (const char* f : {"figure3a_best_first.png", "figure3b_best_first.png", "figure3a_optimal.svg", "figure3b_optimal.svg"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  // Smoothed (the default): legal under the exact audit, smoother than the plan, and Figure
  // 3's effect still there.
  for (const auto& res : j["results"])
    for (const char* who : {"best_first", "optimal"}) {
      const auto& sm = res["smoothing"][who];
      EXPECT_TRUE(sm["smoothed"].get<bool>()) << who;
      EXPECT_EQ(sm["occluded_steps"], 0) << who;
      EXPECT_EQ(sm["vmax_violations"], 0) << who;
      EXPECT_LT(sm["motion"]["accel_rms_mps2"].get<double>(), 0.5 * sm["raw_motion"]["accel_rms_mps2"].get<double>()) << who;
    }
  const auto& sa = j["results"][0]["smoothing"]["best_first"]["deviation"];
  const auto& sb = j["results"][1]["smoothing"]["best_first"]["deviation"];
  EXPECT_LT(sa["mean_abs_l_minus_l0_m"].get<double>(), sb["mean_abs_l_minus_l0_m"].get<double>());
  EXPECT_LT(sb["mean_abs_alpha_minus_alpha0_deg"].get<double>(), sa["mean_abs_alpha_minus_alpha0_deg"].get<double>());
  // The maps draw the smoothed paths, --no-smoothing the raw ones: different pictures.
  const fs::path raw_dir = dir.string() + "_raw";
  const auto raw = test::runTourgen({"bench", "paper", "--runs", "1", "--no-smoothing", "--maps", raw_dir.string(),
                                     "--tour", test::sourcePath("tours/paper-scenario.yaml")});
  ASSERT_EQ(raw.status, 0) << raw.err;
  EXPECT_NE(test::slurp(dir / "figure3a_best_first.svg"), test::slurp(raw_dir / "figure3a_best_first.svg"));
  fs::remove_all(dir);
  fs::remove_all(raw_dir);
}

TEST_F(CliPlan, AGridTooLargeIsBlamedOnLayoutCellAtItsLine) {
  // units: 100 makes the 10 m model a kilometre wide: 0.05 m cells would be 20,000 a side.
  const std::string t = tour("    - {position: [800, 800], dwell: 1}\n");
  std::ofstream(t, std::ios::app) << "units: 100\nlayout:\n  cell: 0.05\n";
  const auto r = runTourgen({"plan", t, "--out", (dir_ / "huge").string()});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(t + ":8: error: layout.cell: for "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("make layout.cell"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("--cell"), std::string::npos) << r.err;  // plan has no --cell
  EXPECT_FALSE(fs::exists(dir_ / "huge"));
}

TEST_F(CliPlan, TheMemoryBudgetBoundsEveryStageAtTheKeyThatSizesIt) {
  // Each stage estimates what a tour's numbers make it allocate, and refuses beyond
  // --max-memory at the key that sized it, before allocating (nothing is written).
  {  // The layout: 0.015 m cells over a 200 m x 100 m model, 92 million of them.
    const std::string t = tour("    - {position: [80, 80], dwell: 1}\n");
    std::ofstream(t, std::ios::app) << "units: 10\nlayout:\n  cell: 0.015\n";
    const auto r = runTourgen({"--max-memory", "1G", "plan", t, "--out", (dir_ / "grid").string()});
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find(t + ":8: error: layout.cell: for "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("more than the memory budget of 1.07 GB (--max-memory); make layout.cell 0.0"),
              std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "grid"));
  }
  {  // The time steps: an hour's dwell at 1 ms steps, 3.6 million of them.
    const std::string t = tour("    - {position: [8, 8], dwell: 3600}\n");
    std::ofstream(t, std::ios::app) << "time_step: 0.001\n";
    const auto r = runTourgen({"--max-memory", "1G", "plan", t, "--out", (dir_ / "steps").string()});
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find(t + ":6: error: time_step: the tour lasts "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("steps of 0.001 s; that needs about 3."), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "steps"));
  }
  {  // CT'': 0.1 degree angle steps over ten minutes, 2,201 angles a step.
    const std::string t = tour("    - {position: [8, 8], dwell: 600}\n");
    std::ofstream(t, std::ios::app) << "camera:\n  angle: {step: 0.1}\n";
    const auto r = runTourgen({"--max-memory", "256M", "plan", t, "--out", (dir_ / "ct").string()});
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("the camera cannot be planned with these settings (CT'' would have "), std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("x 2201), which needs about "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("more than the memory budget of 268 MB (--max-memory)"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "ct"));
  }
}

TEST_F(CliPlan, OverlappingPreferencesAndOnesAfterTheTourAreSaidAtTheirLine) {
  const std::string t = tour("    - {position: [8, 8], dwell: 1}\n");
  std::ofstream(t, std::ios::app) << "preferences:\n  - {from: 0, to: 10, l0: 3}\n  - {from: 5, to: 20, l0: 2}\n"
                                     "  - {from: 500, to: 600, l0: 2}\n";
  const auto r = runTourgen({"plan", t, "--out", (dir_ / "prefs").string()});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find(t + ":8: warning: preferences[1] (5-20 s) overlaps preferences[0] (0-10 s); where they overlap, "
                           "preferences[1] applies"),
            std::string::npos) << r.out;
  EXPECT_NE(r.out.find(t + ":9: warning: preferences[2] starts at 500 s, after the tour ends"), std::string::npos) << r.out;
}

TEST_F(CliPlan, AModelWithAnOddNameIsInlinedByAnEscapedUrlThatLoadsBack) {
  // "m%20x y.wrl" went into tour.wrl unescaped: a loader (ours too) read %20 as a space.
  const fs::path odd = dir_ / "odd dir";
  fs::create_directories(odd);
  fs::copy_file(test::sourcePath("tests/data/good/two_rooms.wrl"), odd / "m%20x y.wrl");
  std::ofstream(odd / "t.yaml") << "model: \"m%20x y.wrl\"\nguide:\n  start: {position: [2, 2], heading: 0}\n"
                                   "  stops:\n    - {position: [8, 8], dwell: 1}\n";
  ASSERT_EQ(runTourgen({"plan", (odd / "t.yaml").string(), "--out", (odd / "out").string()}).status, 0);
  EXPECT_NE(slurp(odd / "out" / "tour.wrl").find("Inline { url [ \"../m%2520x%20y.wrl\" ] }"), std::string::npos);
  const auto model = runTourgen({"inspect", "--json", (odd / "m%20x y.wrl").string()});
  const auto tour = runTourgen({"inspect", "--json", (odd / "out" / "tour.wrl").string()});
  ASSERT_EQ(model.status, 0) << model.err;
  ASSERT_EQ(tour.status, 0) << tour.err;
  // The tour holds the whole model (and the guide's avatar besides).
  EXPECT_GT(nlohmann::json::parse(tour.out)["triangles"].get<int>(), nlohmann::json::parse(model.out)["triangles"].get<int>());
}

TEST_F(CliPlan, AViewDistanceBeyondTheMapIsCutToItsDiagonalWithAWarning) {
  // camera.distance.max 1000 m on a 10 m model: CT'' would hold 10,000 distances per step.
  const std::string t = tour("    - {position: [8, 8], dwell: 1}\n");
  std::ofstream(t, std::ios::app) << "camera:\n  distance: {min: 1, neutral: 3, max: 1000}\n";
  const auto r = runTourgen({"plan", t, "--out", (dir_ / "far").string()});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find(t + ":7: warning: camera.distance.max 1000.0 m is longer than the map's diagonal"), std::string::npos)
      << r.out;
  const auto report = nlohmann::json::parse(slurp(dir_ / "far" / "report.json"));
  EXPECT_LT(report["camera"]["ct_cells"].get<double>(), 1e7);
}

TEST_F(CliPlan, TheCameraIsSmoothedByDefaultAndNoSmoothingWritesThePlannersSteps) {
  const std::string t = tour("    - {position: [8, 8], dwell: 2, label: Corner}\n    - {position: [2, 8], dwell: 1}\n");
  const fs::path out = dir_ / "smooth", raw = dir_ / "raw";
  const auto r = runTourgen({"plan", t, "--out", out.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("  smoothing    "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("direction reversals (raw "), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(out / "camera_raw.csv"));
  const auto report = nlohmann::json::parse(slurp(out / "report.json"));
  const auto& cam = report["camera"];
  EXPECT_TRUE(cam["smoothing"]["on"].get<bool>());
  EXPECT_EQ(cam["occluded_steps"], 0);
  EXPECT_EQ(cam["vmax_violations"], 0);
  for (const char* k : {"accel_rms_mps2", "accel_max_mps2", "jerk_max_mps3", "reversals", "yaw_rate_max_degps",
                        "yaw_accel_max_degps2"}) {
    EXPECT_TRUE(cam["motion"]["raw"].contains(k)) << k;
    EXPECT_TRUE(cam["motion"]["as_written"].contains(k)) << k;
  }
  EXPECT_LT(cam["motion"]["as_written"]["accel_rms_mps2"].get<double>(), cam["motion"]["raw"]["accel_rms_mps2"].get<double>());
  const auto n = runTourgen({"plan", t, "--out", raw.string(), "--no-smoothing"});
  ASSERT_EQ(n.status, 0) << n.err;
  EXPECT_FALSE(fs::exists(raw / "camera_raw.csv"));
  EXPECT_NE(n.out.find("  motion       not smoothed"), std::string::npos) << n.out;
  // --no-smoothing writes exactly the steps the smoothed run kept as camera_raw.csv.
  EXPECT_EQ(slurp(raw / "camera.csv"), slurp(out / "camera_raw.csv"));
  EXPECT_NE(slurp(raw / "camera.csv"), slurp(out / "camera.csv"));
  const auto rr = nlohmann::json::parse(slurp(raw / "report.json"));
  EXPECT_FALSE(rr["camera"]["smoothing"]["on"].get<bool>());
  // camera.smoothing: off in the tour does the same.
  std::ofstream(t, std::ios::app) << "camera: {smoothing: off}\n";
  const fs::path off = dir_ / "off";
  ASSERT_EQ(runTourgen({"plan", t, "--out", off.string()}).status, 0);
  EXPECT_EQ(slurp(off / "camera.csv"), slurp(raw / "camera.csv"));
}

}  // namespace
}  // namespace tourgen

namespace tourgen {
namespace {

TEST(CliPlanX3d, TheDemoFactorysX3dTwinsGiveTheSamePlanAsItsVrml97) {
  // models/factory.wrl converted by the independent converter (tovrmlx3d, Debian
  // view3dscene) to X3D XML and to X3D classic: the demo tour planned on each gives
  // guide.csv and camera.csv identical, byte for byte, to the plan on the .wrl.
  if (std::system("command -v tovrmlx3d >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "tovrmlx3d is not installed (Debian package view3dscene; make deps installs it)";
  const test::ScratchDir dir("x3d_twin");
  const std::string wrl = test::sourcePath("models/factory.wrl");
  std::ifstream tour_in(test::sourcePath("tours/factory-demo.yaml"));
  std::string tour((std::istreambuf_iterator<char>(tour_in)), std::istreambuf_iterator<char>());
  const std::string model_line = "model: ../models/factory.wrl\n";
  const std::size_t at = tour.find(model_line);
  ASSERT_NE(at, std::string::npos) << "the demo tour names its model otherwise now";
  std::map<std::string, std::string> guide, camera;
  for (const std::string model : {"factory.wrl", "factory.x3d", "factory.x3dv"}) {
    SCOPED_TRACE(model);
    const fs::path path = dir.dir / model;
    if (model == "factory.wrl") {
      fs::copy_file(wrl, path);
    } else {
      const std::string command = "tovrmlx3d --encoding " + std::string(model == "factory.x3d" ? "xml" : "classic") +
                                  " --force-x3d --no-x3d-extensions " + test::shellQuote(wrl) + " > " +
                                  test::shellQuote(path.string()) + " 2>/dev/null";
      ASSERT_EQ(std::system(command.c_str()), 0) << command;
    }
    std::string twin = tour;
    twin.replace(at, model_line.size(), "model: " + model + "\n");
    const std::string t = dir.write(model + ".yaml", twin);
    const fs::path out = dir.dir / ("out_" + model);
    const auto r = runTourgen({"plan", t, "--out", out.string()});
    ASSERT_EQ(r.status, 0) << r.err;
    guide[model] = slurp(out / "guide.csv");
    camera[model] = slurp(out / "camera.csv");
    ASSERT_GT(camera[model].size(), 1000u);
  }
  EXPECT_TRUE(guide["factory.x3d"] == guide["factory.wrl"]) << "guide.csv differs for the XML twin";
  EXPECT_TRUE(camera["factory.x3d"] == camera["factory.wrl"]) << "camera.csv differs for the XML twin";
  EXPECT_TRUE(guide["factory.x3dv"] == guide["factory.wrl"]) << "guide.csv differs for the classic twin";
  EXPECT_TRUE(camera["factory.x3dv"] == camera["factory.wrl"]) << "camera.csv differs for the classic twin";
}

}  // namespace
}  // namespace tourgen

namespace tourgen {
namespace {

TEST(CliPlanExport, TheModelsBackgroundAndHeadlightGoIntoTheTourFiles) {
  // A browser binds the first Background and NavigationInfo of the file it opens, not an
  // inlined one: tour.wrl and tour.x3d carry the model's sky and its headlight choice, and
  // read back (through our loader) with the sky the frames show.
  const test::ScratchDir dir("tour_sky");
  std::ifstream in(test::sourcePath("tests/data/good/two_rooms.wrl"));
  std::string model((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  model += "\nBackground { skyColor [ 0.2 0.4 0.6, 0.9 0.9 0.9 ] skyAngle [ 1.2 ] }\n"
           "NavigationInfo { headlight FALSE }\n";
  dir.write("sky.wrl", model);
  const std::string tour = dir.write("tour.yaml", "model: sky.wrl\nguide:\n  start: {position: [2, 2], heading: 0}\n"
                                                  "  stops:\n    - {position: [8, 8], dwell: 1}\n");
  const fs::path out = dir.dir / "out";
  const auto r = runTourgen({"plan", tour, "--out", out.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string wrl = slurp(out / "tour.wrl"), x3d = slurp(out / "tour.x3d");
  EXPECT_NE(wrl.find("Background { skyColor [ 0.2 0.4 0.6 ] }"), std::string::npos) << wrl.substr(0, 2000);
  EXPECT_NE(wrl.find("headlight FALSE"), std::string::npos);
  EXPECT_NE(x3d.find("<Background skyColor=\"0.2 0.4 0.6\"/>"), std::string::npos);
  EXPECT_NE(x3d.find("headlight=\"false\""), std::string::npos);
  for (const char* file : {"tour.wrl", "tour.x3d"}) {
    const auto back = runTourgen({"inspect", (out / file).string()});
    ASSERT_EQ(back.status, 0) << back.err;
    EXPECT_NE(back.out.find("background  (0.20, 0.40, 0.60)"), std::string::npos) << file << "\n" << back.out;
  }
  // A model without either: the tour's own headlight, no Background.
  const fs::path plain = dir.dir / "plain";
  const std::string plain_tour = dir.write("plain.yaml", "model: " + test::sourcePath("tests/data/good/two_rooms.wrl") +
                                                             "\nguide:\n  start: {position: [2, 2], heading: 0}\n"
                                                             "  stops:\n    - {position: [8, 8], dwell: 1}\n");
  ASSERT_EQ(runTourgen({"plan", plain_tour, "--out", plain.string()}).status, 0);
  EXPECT_EQ(slurp(plain / "tour.wrl").find("Background"), std::string::npos);
  EXPECT_NE(slurp(plain / "tour.wrl").find("headlight TRUE"), std::string::npos);
}


// docs/cli.md documents every command: each command has its section ("## tourgen CMD"), and every
// option its --help lists (--name, and the --no-name of a flag pair) appears in that section.
TEST(CliDocs, DocsCliMdListsEveryOptionOfEveryCommandsHelp) {
  const std::string doc = slurp(test::sourcePath("docs/cli.md"));
  ASSERT_FALSE(doc.empty()) << "docs/cli.md is missing";
  const auto isOptChar = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '-'; };
  for (const std::string cmd : {"", "inspect", "slice", "plan", "render", "run", "encode", "diff", "serve", "bench"}) {
    const std::string heading = "\n## tourgen" + (cmd.empty() ? "" : " " + cmd) + "\n";
    const size_t start = doc.find(heading);
    ASSERT_NE(start, std::string::npos) << "docs/cli.md has no section \"" << heading.substr(1, heading.size() - 2) << "\"";
    const size_t end = doc.find("\n## ", start + heading.size());
    const std::string section = doc.substr(start, end == std::string::npos ? std::string::npos : end - start);
    std::vector<std::string> args;
    if (!cmd.empty()) args.push_back(cmd);
    args.push_back("--help");
    const auto r = runTourgen(args);
    ASSERT_TRUE(r.exited && r.status == 0) << "tourgen " << cmd << " --help: " << r.err;
    size_t options = 0;
    for (size_t i = r.out.find("--"); i != std::string::npos; i = r.out.find("--", i + 2)) {
      if (i > 0 && isOptChar(r.out[i - 1])) continue;  // inside a word
      size_t j = i + 2;
      while (j < r.out.size() && isOptChar(r.out[j])) ++j;
      if (j == i + 2) continue;
      const std::string option = r.out.substr(i, j - i);
      ++options;
      bool found = false;
      for (size_t k = section.find(option); k != std::string::npos && !found; k = section.find(option, k + 1))
        found = (k == 0 || !isOptChar(section[k - 1])) &&
                (k + option.size() == section.size() || !isOptChar(section[k + option.size()]));
      EXPECT_TRUE(found) << "docs/cli.md, section \"tourgen " << cmd << "\", lacks " << option
                         << " (tourgen " << cmd << " --help lists it)";
    }
    EXPECT_GT(options, 0u) << "tourgen " << cmd << " --help lists no option";
  }
}

}  // namespace
}  // namespace tourgen
