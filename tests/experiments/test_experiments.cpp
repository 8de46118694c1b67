// The bench's experiments as a library (tourgen/experiments): the scripted drags, and each
// experiment run on the paper's scenario returning its figures as data and printing nothing.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "../test_paths.h"
#include "tourgen/experiments/horizon_experiment.h"
#include "tourgen/experiments/online_experiment.h"
#include "tourgen/experiments/paper_experiment.h"

namespace tourgen {
namespace {

TEST(Experiments, Figure6DragPushesEachWayForThirtyStepsOfEachQuarterThenFollows) {
  const ScriptedDrag d = figure6Drag(200);  // quarters of 50 steps
  ASSERT_EQ(d.di_dj.size(), 200u);
  EXPECT_EQ(d.nonzero(), 120);
  EXPECT_EQ(d.di_dj[0], (std::pair<int, int>{0, 1}));
  EXPECT_EQ(d.di_dj[29], (std::pair<int, int>{0, 1}));
  EXPECT_EQ(d.di_dj[30], (std::pair<int, int>{0, 0}));
  EXPECT_EQ(d.di_dj[50], (std::pair<int, int>{0, -1}));
  EXPECT_EQ(d.di_dj[100], (std::pair<int, int>{1, 0}));
  EXPECT_EQ(d.di_dj[150], (std::pair<int, int>{-1, 0}));
  EXPECT_EQ(d.di_dj[199], (std::pair<int, int>{0, 0}));
  EXPECT_EQ(d.script["quarter_steps"], 50);
}

TEST(Experiments, Figure7DragIsTheSameForTheSameSeedAndEveryCommandMoves) {
  const ScriptedDrag a = figure7Drag(346, 2002), b = figure7Drag(346, 2002), c = figure7Drag(346, 7);
  EXPECT_EQ(a.di_dj, b.di_dj);
  EXPECT_NE(a.di_dj, c.di_dj);
  EXPECT_EQ(a.nonzero(), 346);
  EXPECT_EQ(a.script["seed"], 2002);
}

TEST(Experiments, PaperExperimentReturnsBothWeightSetsAndPrintsNothing) {
  PaperExperimentOptions o;
  o.tour = test::sourcePath("tours/paper-scenario.yaml");
  o.runs = 1;
  nlohmann::json j;
  Diagnostics diag;
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  const PipelineStatus status = runPaperExperiment(o, j, diag);
  const std::string out = testing::internal::GetCapturedStdout(), err = testing::internal::GetCapturedStderr();
  ASSERT_EQ(status, PipelineStatus::Ok) << (diag.firstError() ? diag.firstError()->message : "");
  EXPECT_EQ(out, "");
  EXPECT_EQ(err, "");
  EXPECT_EQ(j["scenario"]["runs_per_median"], 1);
  ASSERT_EQ(j["results"].size(), 2u);
  for (const auto& r : j["results"]) {
    EXPECT_TRUE(r["best_first"]["found"].get<bool>()) << r["weights"];
    EXPECT_TRUE(r["optimal"]["found"].get<bool>()) << r["weights"];
    // Optimal is optimal: no cheaper path than best-first's on the same CT''.
    EXPECT_LE(r["optimal"]["cost"].get<double>(), r["best_first"]["cost"].get<double>() + 1e-9) << r["weights"];
  }
}

TEST(Experiments, AMissingTourIsBadInputNamingIt) {
  PaperExperimentOptions o;
  o.tour = test::sourcePath("tours/no-such-tour.yaml");
  nlohmann::json j;
  Diagnostics diag;
  EXPECT_EQ(runPaperExperiment(o, j, diag), PipelineStatus::BadInput);
  ASSERT_NE(diag.firstError(), nullptr);
  EXPECT_NE(formatDiagnostic(*diag.firstError()).find("no-such-tour.yaml"), std::string::npos);
  OnlineExperimentOptions oo;
  oo.tour = o.tour;
  OnlineExperiment r;
  Diagnostics odiag;
  EXPECT_EQ(runOnlineExperiment(oo, r, odiag), PipelineStatus::BadInput);
  EXPECT_EQ(r.failed_check, "");
  ASSERT_NE(odiag.firstError(), nullptr);
}

TEST(Experiments, HorizonExperimentReportsEachScenarioAsItIsDone) {
  HorizonExperiment r;
  Diagnostics diag;
  int done = 0;
  const std::vector<std::string> tours{test::sourcePath("tours/paper-scenario.yaml")};
  ASSERT_EQ(runHorizonExperiment(tours, 1, r, diag, [&](const HorizonScenario&) { ++done; }), PipelineStatus::Ok);
  EXPECT_EQ(done, 1);
  ASSERT_EQ(r.scenarios.size(), 1u);
  EXPECT_GT(r.scenarios[0].dt_s, 0);
  const nlohmann::json& cameras = r.scenarios[0].figures["cameras"];
  for (int w : kHorizonWindows) EXPECT_TRUE(cameras.contains(horizonWindowKey(w))) << w;
  EXPECT_TRUE(cameras.contains("window_whole"));
  EXPECT_EQ(cameras["window_5"]["walks"].get<int>() + cameras["window_5"]["no_path_walks"].get<int>(), 1);
  const nlohmann::json j = r.json();
  EXPECT_EQ(j["walks"], 1);
  EXPECT_EQ(j["scenarios"].size(), 1u);
}

}  // namespace
}  // namespace tourgen
