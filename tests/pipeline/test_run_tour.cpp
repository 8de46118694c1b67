// The output of render and run once a tour is planned (pipeline/run_tour.h): a render
// part's files in a folder opened in place, a whole run's staged folder, the render stages'
// times, and where each error goes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "test_paths.h"
#include "tourgen/pipeline/frame_poses.h"
#include "tourgen/pipeline/plan_report.h"
#include "tourgen/pipeline/run_tour.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

std::string firstError(const Diagnostics& d) {
  const Diagnostic* e = d.firstError();
  return e ? formatDiagnostic(*e) : "";
}

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class RunTourTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { quietVideoLibraries(); }
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tourgen_run_tour_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    rs_.width = 64, rs_.height = 36, rs_.samples = 1, rs_.fps = 15;
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// The short serve tour, planned for frames of rs_.
  void plan(PlannedTour& t) {
    ASSERT_EQ(readTour(test::sourcePath("tests/data/serve/short.yaml"), t), PipelineStatus::Ok) << firstError(t.diag);
    PipelineOptions req;
    req.frame_width_px = rs_.width, req.frame_height_px = rs_.height, req.frames_per_s = rs_.fps;
    ASSERT_EQ(planTour(req, t), PipelineStatus::Ok) << firstError(t.diag);
  }

  fs::path dir_;
  RenderSettings rs_;
};

TEST_F(RunTourTest, ARenderPartWritesItsFramesAndFilesAndTimesTheRender) {
  PlannedTour t;
  plan(t);
  const int frames = frameCount(t.walk, rs_.fps);
  ASSERT_GT(frames, 3);
  const std::string out = (dir_ / "part").string();
  TourRender r;
  int calls = 0;
  ASSERT_EQ(renderTourPart(t, rs_, frames, 1, 3, out, [&](int, int) { ++calls; }, r), PipelineStatus::Ok)
      << firstError(t.diag) << firstError(r.render_diag);
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(r.frames_dir, out + "/frames");
  EXPECT_EQ(r.result.frames, 2);
  for (const char* f : {"frame_000001.png", "frame_000002.png", "part_000001_000003.csv", "part_000001_000003.json",
                        "part_000001_000003.done"})
    EXPECT_TRUE(fs::exists(r.frames_dir + "/" + f)) << f;
  EXPECT_FALSE(fs::exists(r.frames_dir + "/frame_000000.png"));
  EXPECT_FALSE(fs::exists(out + "/frames.csv")) << "only a part that is the whole tour writes it";
  EXPECT_EQ(readText(r.frames_dir + "/part_000001_000003.csv"), r.result.csv);
  const nlohmann::json part = nlohmann::json::parse(readText(r.frames_dir + "/part_000001_000003.json"));
  EXPECT_EQ(part, r.report);
  EXPECT_EQ(part["tour"], t.tour_path);
  EXPECT_EQ(part["frames"], nlohmann::json::array({1, 3}));
  EXPECT_EQ(part["frames_total"], frames);
  EXPECT_EQ(renderPartReportError(part), "");
  EXPECT_TRUE(t.stage_times.has("render"));
  EXPECT_GT(t.stage_times.seconds("render"), 0);
}

TEST_F(RunTourTest, AFolderThatIsNotTourgensIsRefusedBeforeAnyFrame) {
  PlannedTour t;
  plan(t);
  const fs::path out = dir_ / "theirs";
  fs::create_directories(out);
  std::ofstream(out / "notes.txt") << "mine\n";
  TourRender r;
  EXPECT_EQ(renderTourPart(t, rs_, frameCount(t.walk, rs_.fps), 0, 1, out.string(), {}, r), PipelineStatus::BadInput);
  EXPECT_NE(t.diag.firstError(), nullptr) << "the folder's error goes into the plan's diagnostics";
  EXPECT_EQ(r.render_diag.firstError(), nullptr);
  EXPECT_FALSE(fs::exists(out / "frames"));
  EXPECT_FALSE(t.stage_times.has("render"));
}

TEST_F(RunTourTest, APlanWithAStepWithoutAHeightRendersNoFrameAndIsAnInternalError) {
  PlannedTour t;
  plan(t);
  t.camera_as_executed.steps[2].h_m = std::nan("");
  const std::string out = (dir_ / "no_height").string();
  TourRender r;
  EXPECT_EQ(renderTourPart(t, rs_, frameCount(t.walk, rs_.fps), 0, 2, out, {}, r), PipelineStatus::Internal);
  const std::string e = firstError(r.render_diag);
  EXPECT_NE(e.find("internal error: camera step 2 of"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(out + "/frames/" + frameName(0)));
}

TEST_F(RunTourTest, ARunWritesEveryFrameTheVideoAndTheReportWithTheRenderStageTimes) {
  PlannedTour t;
  plan(t);
  const int frames = frameCount(t.walk, rs_.fps);
  const std::string out = (dir_ / "run").string();
  OutputFolder folder;
  ASSERT_TRUE(folder.begin(out, t.inputs, t.diag)) << firstError(t.diag);
  ASSERT_TRUE(writePlanFiles(t, folder.path(), out)) << firstError(t.diag);
  TourRender r;
  ASSERT_EQ(runTourOutput(t, rs_, folder, out, planReport(t), {}, r), PipelineStatus::Ok)
      << firstError(t.diag) << firstError(r.render_diag);
  EXPECT_EQ(r.result.frames, frames);
  EXPECT_GT(fs::file_size(out + "/tour.mp4"), 0u);
  EXPECT_TRUE(fs::exists(out + "/frames/" + frameName(frames - 1)));
  EXPECT_EQ(readText(out + "/frames.csv"), "frame,t,visible_fraction\n" + r.result.csv);
  const nlohmann::json report = nlohmann::json::parse(readText(out + "/report.json"));
  EXPECT_EQ(report, r.report);
  EXPECT_EQ(report["render"]["frames_total"], frames);
  const nlohmann::json& times = report["stage_times_s"];
  for (const char* stage : kPlanStages) EXPECT_TRUE(times.contains(stage)) << stage;
  for (const char* stage : kRenderStages) {
    EXPECT_TRUE(t.stage_times.has(stage)) << stage;
    EXPECT_EQ(times[stage].get<double>(), t.stage_times.seconds(stage)) << stage;
  }
  EXPECT_GE(times["total"].get<double>(), times["render"].get<double>() + times["encode_finish"].get<double>());
}

}  // namespace
}  // namespace tourgen
