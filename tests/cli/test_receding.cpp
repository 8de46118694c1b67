// The receding-horizon camera and the guide's real motion through the command line
// (issue 19): run of a perturbed guide with planner receding gives its frames, map and
// report; a recorded walk (--guide) is planned on; bad input is exit 2 at its line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/run_tourgen.h"
#include "test_paths.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

using test::runTourgen;
using test::slurp;

std::string roomsTour(const test::ScratchDir& dir, const std::string& name, const std::string& extra_guide,
                      const std::string& rest) {
  dir.write("rooms.wrl", slurp(test::sourcePath("tests/data/good/two_rooms.wrl")));
  return dir.write(name, "model: rooms.wrl\ntime_step: 0.1\nguide:\n  start: {position: [2, 2], heading: 0}\n" + extra_guide +
                             "  stops:\n    - {position: [3, 5], dwell: 0.5}\n    - {position: [7, 8], dwell: 0.5}\n"
                             "render: {size: [64, 48], fps: 10, samples: 1}\n" + rest);
}

TEST(CliReceding, APerturbedGuideWithTheRecedingCameraRunsToFramesMapAndReport) {
  const test::ScratchDir dir("receding_run");
  const std::string tour = roomsTour(dir, "t.yaml", "  perturb: {seed: 5, speed: 0.4, pauses: 2, pause: 1}\n",
                                     "planner: receding\ncamera: {window: 5}\n");
  const fs::path out = dir.dir / "out";
  const auto r = runTourgen({"run", tour, "--out", out.string(), "--quiet"});
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("receding     window 5, guide in view"), std::string::npos) << r.out;
  for (const char* f : {"tour.mp4", "map.png", "map.svg", "report.json", "guide.csv", "camera.csv", "frames/frame_000000.png"})
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  const auto j = nlohmann::json::parse(slurp(out / "report.json"));
  EXPECT_EQ(j["camera"]["planner"], "receding");
  EXPECT_EQ(j["camera"]["vmax_violations"], 0);
  EXPECT_EQ(j["camera"]["receding"]["window"], 5);
  EXPECT_GT(j["camera"]["receding"]["steps_in_view_share"].get<double>(), 0.5);
  EXPECT_EQ(j["guide"]["motion"]["perturbed"]["seed"], 5);
  // The perturbed walk stands still in its pauses of 1 s (10 steps in a row, longer than
  // any standstill of the planned walk: its dwells of 0.5 s and turns on the spot) and
  // takes another time.
  const auto planned = runTourgen({"plan", roomsTour(dir, "p.yaml", "", ""), "--out", (dir.dir / "p").string()});
  ASSERT_EQ(planned.status, 0) << planned.err;
  const auto pj = nlohmann::json::parse(slurp(dir.dir / "p" / "report.json"));
  EXPECT_NE(j["guide"]["duration_s"].get<double>(), pj["guide"]["duration_s"].get<double>());
  auto longestStandstill = [](const fs::path& csv) {
    std::ifstream in(csv);
    std::string line;
    std::getline(in, line);
    double px = 1e300, pz = 1e300;
    int run = 0, longest = 0;
    while (std::getline(in, line)) {
      double t, x, y, z, h;
      if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf", &t, &x, &y, &z, &h) != 5) continue;
      run = x == px && z == pz ? run + 1 : 0;
      longest = std::max(longest, run);
      px = x, pz = z;
    }
    return longest;
  };
  const int shaken = longestStandstill(out / "guide.csv"), as_planned = longestStandstill(dir.dir / "p" / "guide.csv");
  EXPECT_GE(shaken, 10);
  EXPECT_LT(as_planned, 10);
}

TEST(CliReceding, ARecordedWalkIsPlannedOnAndABadOneIsNamedAtItsLine) {
  const test::ScratchDir dir("receding_guide");
  const std::string tour = roomsTour(dir, "t.yaml", "", "");
  ASSERT_EQ(runTourgen({"plan", tour, "--out", (dir.dir / "first").string()}).status, 0);
  // The first plan's walk as the recorded motion: the best-first camera on it is the same walk.
  const std::string walk = (dir.dir / "first" / "guide.csv").string();
  const auto again = runTourgen({"plan", tour, "--guide", walk, "--planner", "receding", "--out", (dir.dir / "again").string()});
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_EQ(slurp(dir.dir / "again" / "guide.csv"), slurp(walk));
  EXPECT_EQ(nlohmann::json::parse(slurp(dir.dir / "again" / "report.json"))["guide"]["motion"]["recorded"], walk);
  // Another time step: named at its row.
  std::string text = slurp(walk);
  const std::size_t row3 = text.find('\n', text.find('\n', text.find('\n') + 1) + 1);
  dir.write("bad.csv", text.substr(0, text.find('\n') + 1) + "0.000,2,0,2,0\n0.200,2.1,0,2,0\n");
  const auto step = runTourgen({"plan", tour, "--guide", (dir.dir / "bad.csv").string(), "--out", (dir.dir / "x").string()});
  EXPECT_EQ(step.status, 2);
  EXPECT_NE(step.err.find("bad.csv:3: error: t = 0.2"), std::string::npos) << step.err;
  (void)row3;
  dir.write("away.csv", "t,x,y,z,heading\n0.000,2,0,2,0\n0.100,500,0,2,0\n");
  const auto away = runTourgen({"plan", tour, "--guide", (dir.dir / "away.csv").string(), "--out", (dir.dir / "y").string()});
  EXPECT_EQ(away.status, 2);
  EXPECT_NE(away.err.find("away.csv:3: error: the guide at (500, 2) lies outside the model"), std::string::npos) << away.err;
  EXPECT_FALSE(fs::exists(dir.dir / "x"));
  EXPECT_FALSE(fs::exists(dir.dir / "y"));
  // A point 1 mm past the map's far z edge (z = -origin v, from the plan's walk.yaml): the
  // message's bounds must not hold it (they were rounded to 0.1 m and the point to 0.01 m,
  // so "z -0.0 .. 12.8" seemed to hold a point printed as z = 0.00).
  const std::string map_yaml = slurp(dir.dir / "first" / "walk.yaml");
  double u0 = 0, v0 = 0;
  ASSERT_EQ(std::sscanf(map_yaml.c_str() + map_yaml.find("origin: ["), "origin: [%lf, %lf", &u0, &v0), 2) << map_yaml;
  const double z_past = -v0 + 0.001;
  char row[160];
  std::snprintf(row, sizeof row, "t,x,y,z,heading\n0.000,2,0,2,0\n0.100,2,0,%.6f,0\n", z_past);
  dir.write("edge.csv", row);
  const auto edge = runTourgen({"plan", tour, "--guide", (dir.dir / "edge.csv").string(), "--out", (dir.dir / "e").string()});
  EXPECT_EQ(edge.status, 2);
  const std::size_t at = edge.err.find("lies outside the model (x ");
  ASSERT_NE(at, std::string::npos) << edge.err;
  double x_lo = 0, x_hi = 0, z_lo = 0, z_hi = 0, shown_x = 0, shown_z = 0;
  ASSERT_EQ(std::sscanf(edge.err.c_str() + at, "lies outside the model (x %lf .. %lf, z %lf .. %lf)", &x_lo, &x_hi, &z_lo, &z_hi), 4)
      << edge.err;
  ASSERT_EQ(std::sscanf(edge.err.c_str() + edge.err.find("the guide at ("), "the guide at (%lf, %lf)", &shown_x, &shown_z), 2);
  EXPECT_FALSE(shown_z >= z_lo && shown_z <= z_hi) << edge.err;  // the point as shown lies outside the bounds shown
  EXPECT_NEAR(shown_z, z_past, 1e-9);
  EXPECT_NEAR(z_hi, -v0, 1e-9);
  EXPECT_NEAR(x_lo, u0, 1e-9);
}

TEST(CliReceding, BadInputIsExitTwoAtItsLine) {
  const test::ScratchDir dir("receding_bad");
  struct Case {
    std::string guide, rest, says;
    int status;
  } cases[] = {
      {"", "planner: receding\ncamera: {window: 0}\n", "t.yaml:10: error: camera.window must be a whole number", 2},
      {"  perturb: {detour: {via: [500, 5], before_stop: 1}}\n", "", "t.yaml:5: error: guide.perturb.detour.via (500, 5) lies outside the model", 2},
      {"", "planner: receding\nonline: {mode: safe-path, commands: [{from: 1, to: 2, distance: 0.1}]}\n",
       "error: online.mode and commands execute a plan made in advance", 2},
  };
  int n = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.says);
    const std::string tour = roomsTour(dir, "t.yaml", c.guide, c.rest);
    const auto r = runTourgen({"plan", tour, "--out", (dir.dir / ("o" + std::to_string(n++))).string()});
    EXPECT_EQ(r.status, c.status) << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
  }
  // Pauses that would make the walk longer than the memory budget allows: refused before
  // any sample is made.
  const std::string bomb = roomsTour(dir, "bomb.yaml", "  perturb: {pauses: 1000, pause: 600}\n", "");
  const auto big = runTourgen({"plan", bomb, "--max-memory", "1G", "--out", (dir.dir / "bomb").string()});
  EXPECT_EQ(big.status, 2) << big.err;
  EXPECT_NE(big.err.find("bomb.yaml:5: error: guide.perturb: the perturbed walk lasts 6"), std::string::npos) << big.err;
  EXPECT_NE(big.err.find("more than the memory budget"), std::string::npos) << big.err;
  // A detour the guide can walk: the walk passes within a guide's radius of the point.
  const std::string tour = roomsTour(dir, "d.yaml", "  perturb: {detour: {via: [6, 3], before_stop: 1}}\n", "");
  ASSERT_EQ(runTourgen({"plan", tour, "--out", (dir.dir / "d").string()}).status, 0);
  std::ifstream in(dir.dir / "d" / "guide.csv");
  std::string line;
  std::getline(in, line);
  double best = 1e9;
  while (std::getline(in, line)) {
    double t, x, y, z, h;
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf", &t, &x, &y, &z, &h) == 5) best = std::min(best, std::hypot(x - 6, z - 3));
  }
  EXPECT_LT(best, 0.35);
}

TEST(CliReceding, AWholeTourWindowOverTheMemoryBudgetIsRefusedBeforePlanning) {
  // Issue 31 item 10: planReceding checks its request as the other planners do. A dwell of
  // 600 s at 0.1 s steps with angles every 0.5 deg: the whole-tour window's CT'' (6051 steps
  // of 51 x 721 cells) needs about 78 MB, over --max-memory 64M: exit 2 naming the figure
  // (the old code planned it for 10 s past the budget). Window 5 fits and is planned.
  const test::ScratchDir dir("receding_budget");
  dir.write("rooms.wrl", slurp(test::sourcePath("tests/data/good/two_rooms.wrl")));
  const std::string head = "model: rooms.wrl\ntime_step: 0.1\nguide:\n  start: {position: [2, 2], heading: 0}\n  stops:\n"
                           "    - {position: [3, 5], dwell: 600}\nplanner: receding\n";
  const std::string whole = dir.write("whole.yaml", head + "camera: {window: whole, angle: {range: 180, step: 0.5}}\n");
  const std::string five = dir.write("five.yaml", head + "camera: {window: 5, angle: {range: 180, step: 0.5}}\n");
  const auto big = runTourgen({"plan", whole, "--max-memory", "64M", "--out", (dir.dir / "w").string()});
  EXPECT_EQ(big.status, 2) << big.out << big.err;
  EXPECT_NE(big.err.find("the whole-tour window's CT'' (6051 steps of 51 x 721) needs about 78 MB, more than the memory "
                         "budget of 67.1 MB (--max-memory); give a smaller camera.window"),
            std::string::npos)
      << big.err;
  EXPECT_FALSE(fs::exists(dir.dir / "w" / "camera.csv"));
  const auto small = runTourgen({"plan", five, "--max-memory", "64M", "--out", (dir.dir / "f").string()});
  EXPECT_EQ(small.status, 0) << small.err;
}

TEST(CliReceding, BenchHorizonMeasuresEveryWindowBesideTheBaselines) {
  // Two walks on the paper scenario (the documented run uses 50 on both scenarios).
  const auto r = runTourgen({"bench", "horizon", "--json", "--walks", "2", "--tour", test::sourcePath("tours/paper-scenario.yaml")});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["scenarios"].size(), 1u);
  const auto& c = j["scenarios"][0]["cameras"];
  for (const char* k : {"window_1", "window_2", "window_5", "window_10", "window_20", "window_whole", "reactive",
                        "optimal_knowing_the_walk"}) {
    SCOPED_TRACE(k);
    ASSERT_TRUE(c.contains(k));
    EXPECT_EQ(c[k]["walks"], 2);
    EXPECT_GT(c[k]["in_view_mean"].get<double>(), 0.5);
    EXPECT_LE(c[k]["in_view_mean"].get<double>(), 1.0);
  }
  // The upper bound sees every step of the walks it has a path for.
  if (c["optimal_knowing_the_walk"]["no_path_walks"] == 0) {
    EXPECT_EQ(c["optimal_knowing_the_walk"]["in_view_mean"], 1.0);
  }
  EXPECT_GT(c["window_5"]["step_us"]["p99"].get<double>(), 0);
  EXPECT_EQ(j["scenarios"][0]["anytime"].size(), 3u);
  EXPECT_EQ(j["scenarios"][0]["harder_guides"].size(), 3u);
  EXPECT_EQ(runTourgen({"bench", "horizon", "--seed", "3"}).status, 2);
  EXPECT_EQ(runTourgen({"bench", "online", "--walks", "3"}).status, 2);
}

}  // namespace
}  // namespace tourgen
