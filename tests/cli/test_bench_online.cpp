// tourgen bench online: the paper's on-line experiment (§4.1, Figures 5-7) on the paper's
// scenario, run by the real binary: both modes under both drags, every executed path
// audited legal, from every state the viability mode accepting what Figure 5 accepts, and
// --maps written through a staged output folder that never takes a user's folder.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli/run_tourgen.h"
#include "test_paths.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

using test::runTourgen;
using test::slurp;

class CliBenchOnline : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tourgen_bench_online_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(CliBenchOnline, BothModesRunBothDragsLegallyAndViabilityAcceptsWhatFigure5AcceptsFromEachState) {
  const std::string tour = test::sourcePath("tours/paper-scenario.yaml");
  // The scenario's time steps from `tourgen plan` of the same tour (camera.csv: a header and
  // one row per step), not from the bench.
  const fs::path planned = dir_ / "planned";
  const auto p = runTourgen({"plan", tour, "--out", planned.string(), "--no-smoothing"});
  ASSERT_EQ(p.status, 0) << p.err;
  const std::string camera_csv = slurp(planned / "camera.csv");
  const int time_steps = static_cast<int>(std::count(camera_csv.begin(), camera_csv.end(), '\n')) - 1;
  ASSERT_GT(time_steps, 100);
  const int exec_steps = time_steps - 1;  // one command per step t_c = 0 .. steps - 2
  fs::remove_all(planned);
  const fs::path maps = dir_ / "figures";  // a new folder: written
  const auto r = runTourgen({"bench", "online", "--json", "--runs", "1", "--maps", maps.string(), "--tour", tour});
  ASSERT_TRUE(r.exited) << r.err;
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["scenario"]["time_steps"], time_steps);
  EXPECT_EQ(j["scenario"]["execution_steps"], exec_steps);
  EXPECT_EQ(j["plan"]["planner"], "best-first");
  // The viability table against the optimal planner: both measured, with the teams asked.
  for (const char* team : {"automatic_threads", "one_thread"}) {
    const auto& c = j["viability_precompute_vs_optimal"][team];
    EXPECT_EQ(c["runs"], 9) << team;
    EXPECT_GT(c["viability_pass_median_s"].get<double>(), 0) << team;
    EXPECT_GT(c["optimal_planner_median_s"].get<double>(), 0) << team;
  }
  EXPECT_EQ(j["viability_precompute_vs_optimal"]["one_thread"]["threads"], 1);
  ASSERT_EQ(j["drags"].size(), 2u);
  EXPECT_EQ(j["drags"][0]["name"], "figure6");
  EXPECT_EQ(j["drags"][1]["name"], "figure7");
  for (const auto& d : j["drags"]) {
    const std::string name = d["name"];
    ASSERT_EQ(d["commands_dl_dalpha_steps"].size(), static_cast<std::size_t>(exec_steps)) << name;
    int nonzero = 0;
    for (const auto& c : d["commands_dl_dalpha_steps"]) {
      const int di = c[0], dj = c[1];
      EXPECT_LE(std::abs(di), 1) << name;
      EXPECT_LE(std::abs(dj), 1) << name;
      nonzero += di != 0 || dj != 0;
    }
    for (const char* mode : {"paper", "viability"}) {
      const auto& m = d["modes"][mode];
      SCOPED_TRACE(name + " " + mode);
      EXPECT_EQ(m["commands"], nonzero);
      EXPECT_EQ(m["zero_commands"], exec_steps - nonzero);
      // Every command is accepted or refused for one reason.
      const auto& refused = m["refused"];
      EXPECT_EQ(m["accepted"].get<int>() + refused["collision"].get<int>() + refused["no_return"].get<int>() +
                    refused["speed"].get<int>() + refused["out_of_range"].get<int>(),
                nonzero);
      // The executed path is legal by the exact audit (CGAL), not the executor's own checks.
      EXPECT_EQ(m["audit"]["occluded_steps"], 0);
      EXPECT_EQ(m["audit"]["vmax_violations"], 0);
      EXPECT_EQ(m["micros_per_step"]["samples"], exec_steps);
      EXPECT_LE(m["micros_per_step"]["p99"].get<double>(), m["micros_per_step"]["max"].get<double>());
      EXPECT_GT(m["executed_off_plan_steps"].get<int>(), 0) << "the drag moved the camera off its plan";
    }
    const auto& p = d["modes"]["paper"];
    const auto& v = d["modes"]["viability"];
    // From one and the same state the viability mode accepts every command Figure 5 accepts
    // (a theorem; over a whole drag the two executions part, each from its own decisions, so
    // "at least as many accepted" is none). Every command decided on its merits (legal,
    // within speed and range) is compared: those viability accepts, and those it refuses
    // with no way back.
    EXPECT_EQ(v["paper_accepted_unsafe"], 0) << name;
    EXPECT_EQ(v["paper_compared"].get<int>(), v["accepted"].get<int>() + v["refused"]["no_return"].get<int>()) << name;
    EXPECT_LE(v["paper_refused_safe"].get<int>(), v["accepted"].get<int>()) << name << ": refused although safe";
    EXPECT_GT(p["visited"]["searches"].get<int>(), 0) << name;
    EXPECT_EQ(v["visited"]["max"], 0) << name << ": the viability mode looks its commands up";
  }
  // Figure 6: four phases of min(30, quarter) pushes at the start of each quarter of the
  // execution steps (+alpha, -alpha, +l, -l), zero commands between; each phase's first and
  // last push and the step after it.
  const auto& f6 = j["drags"][0];
  const int quarter = exec_steps / 4, active = std::min(30, quarter);
  EXPECT_EQ(f6["modes"]["paper"]["commands"], 4 * active);
  const int dir[4][2] = {{0, 1}, {0, -1}, {1, 0}, {-1, 0}};
  for (int q = 0; q < 4; ++q) {
    EXPECT_EQ(f6["commands_dl_dalpha_steps"][q * quarter], nlohmann::json({dir[q][0], dir[q][1]})) << q;
    EXPECT_EQ(f6["commands_dl_dalpha_steps"][q * quarter + active - 1], nlohmann::json({dir[q][0], dir[q][1]})) << q;
    EXPECT_EQ(f6["commands_dl_dalpha_steps"][q * quarter + active], nlohmann::json({0, 0})) << q;
  }
  // Figure 7: every step a modification; the paper's mode accepts some and refuses some.
  const auto& f7 = j["drags"][1]["modes"]["paper"];
  EXPECT_EQ(f7["commands"], exec_steps);
  EXPECT_GT(f7["accepted"].get<int>(), 0);
  EXPECT_LT(f7["accepted"].get<int>(), exec_steps);
  // The pictures, through the staged folder (its marker, no staging folder left beside it).
  for (const char* f : {"figure6_safe_path", "figure6_viability", "figure7_safe_path", "figure7_viability"}) {
    EXPECT_TRUE(fs::exists(maps / (std::string(f) + ".png"))) << f;
    EXPECT_TRUE(fs::exists(maps / (std::string(f) + ".svg"))) << f;
  }
  EXPECT_TRUE(fs::exists(maps / ".tourgen-output"));
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir_)) ++entries, (void)e;
  EXPECT_EQ(entries, 1);
}

TEST_F(CliBenchOnline, MapsIntoAUsersFolderIsRefusedAndItsFileKept) {
  const fs::path user = dir_ / "precious";
  fs::create_directories(user);
  std::ofstream(user / "thesis.txt") << "four years of work\n";
  const auto r = runTourgen({"bench", "online", "--runs", "1", "--maps", user.string(), "--tour",
                             test::sourcePath("tours/paper-scenario.yaml")});
  ASSERT_TRUE(r.exited);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(user.string()), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_EQ(slurp(user / "thesis.txt"), "four years of work\n");
  int entries = 0;
  for (const auto& e : fs::directory_iterator(user)) ++entries, (void)e;
  EXPECT_EQ(entries, 1) << "nothing added to the user's folder";
  entries = 0;
  for (const auto& e : fs::directory_iterator(dir_)) ++entries, (void)e;
  EXPECT_EQ(entries, 1) << "no staging folder beside it";
}

TEST_F(CliBenchOnline, ATourWithItsOwnOnlineSectionIsRefusedAtItsLine) {
  // The scenario with online.mode: the plan would be replaced by its execution (online_run.h).
  std::string text = slurp(test::sourcePath("tours/paper-scenario.yaml"));
  const std::string model = "model: paper-scenario.wrl";
  ASSERT_NE(text.find(model), std::string::npos);
  text.replace(text.find(model), model.size(), "model: " + test::sourcePath("tours/paper-scenario.wrl"));
  const fs::path tour = dir_ / "scenario-online.yaml";
  std::ofstream(tour) << text << "online:\n  mode: viability\n";
  const int line = static_cast<int>(std::count(text.begin(), text.end(), '\n')) + 2;  // the mode's line
  const auto r = runTourgen({"bench", "online", "--runs", "1", "--tour", tour.string()});
  ASSERT_TRUE(r.exited);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(tour.string() + ":" + std::to_string(line) + ": error:"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST_F(CliBenchOnline, SeedIsRefusedByBenchPaper) {
  const auto r = runTourgen({"bench", "paper", "--seed", "7", "--runs", "1", "--tour", test::sourcePath("tours/paper-scenario.yaml")});
  ASSERT_TRUE(r.exited);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--seed"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace tourgen
