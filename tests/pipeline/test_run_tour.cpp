// The output of render and run once a tour is planned (pipeline/run_tour.h): a render
// part's files in a folder opened in place, a whole run's staged folder, the render stages'
// times, and where each error goes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "test_paths.h"
#include "tourgen/layout/audit3d.h"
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

/// One row of frames.csv.
struct FrameRow {
  int frame = -1, sight_exact = -1;
  double t_s = 0, visible = 0, camera_h_m = 0;
};

/// frames.csv's rows (no header), each of exactly its five columns.
std::vector<FrameRow> frameRows(const std::string& csv) {
  std::vector<FrameRow> rows;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) {
    FrameRow r;
    char tail = 0;
    EXPECT_EQ(std::sscanf(line.c_str(), "%d,%lf,%lf,%lf,%d%c", &r.frame, &r.t_s, &r.visible, &r.camera_h_m, &r.sight_exact, &tail), 5)
        << line;
    rows.push_back(r);
  }
  return rows;
}

/// The test's own statement of sight_exact: both segments from the frame's eye to the guide's
/// chest (camera.look_at_height) and head (guide.height − 0.05 m) meet none of `audit`'s triangles.
bool clearToGuide(const TriangleAudit& audit, const FramePose& p, double floor_y_m, const Tour& tour) {
  const WorldPoint eye{p.camera.eye[0], p.camera.eye[1], p.camera.eye[2]};
  for (const double h : {tour.camera.look_at_height_m, tour.guide.height_m - 0.05})
    if (!audit.segmentClear(eye, {p.guide_u_m, floor_y_m + h, -p.guide_v_m})) return false;
  return true;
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

  /// Renders frames [0, last) of `t` as a part and checks every row of its frames.csv
  /// against the poses framePoses gives for rs_ (the frame, its time, camera_h to 3
  /// decimals) and sight_exact against clearToGuide with `whole`, the test's audit of every
  /// triangle of the model. Returns the rows.
  std::vector<FrameRow> renderAndCheck(PlannedTour& t, const TriangleAudit& whole, int last, const std::string& name) {
    TourRender r;
    EXPECT_EQ(renderTourPart(t, rs_, frameCount(t.walk, rs_.fps), 0, last, (dir_ / name).string(), {}, r), PipelineStatus::Ok)
        << firstError(t.diag) << firstError(r.render_diag);
    FramePoseParams fp;
    fp.fps = rs_.fps, fp.keep_given_poses = rs_.keep_given_poses;
    fp.floor_y_m = t.layout->floor_y_m, fp.look_at_height_m = t.tour->camera.look_at_height_m;
    const std::vector<FramePose> poses = framePoses(t.walk, t.camera_as_executed, *t.sight, fp, 0, last);
    const std::vector<FrameRow> rows = frameRows(r.result.csv);
    EXPECT_EQ(rows.size(), poses.size());
    int blocked = 0;
    for (std::size_t q = 0; q < std::min(rows.size(), poses.size()); ++q) {
      EXPECT_EQ(rows[q].frame, static_cast<int>(q));
      EXPECT_NEAR(rows[q].t_s, poses[q].t_s, 5e-5);
      EXPECT_NEAR(rows[q].camera_h_m, poses[q].camera_h_m, 5e-4 + 1e-9) << "frame " << q;
      EXPECT_EQ(rows[q].sight_exact, clearToGuide(whole, poses[q], t.layout->floor_y_m, *t.tour) ? 1 : 0) << "frame " << q;
      blocked += rows[q].sight_exact == 0;
    }
    EXPECT_EQ(r.result.sight_blocked, blocked);
    EXPECT_EQ(r.report["sight_exact"]["frames_blocked"], blocked);
    return rows;
  }

  fs::path dir_;
  RenderSettings rs_;
};

/// The test's own audit of every triangle of `t`'s model, any height.
std::optional<TriangleAudit> wholeAudit(const PlannedTour& t) {
  Diagnostics why;
  std::optional<TriangleAudit> a = buildTriangleAudit(*t.scene, {}, why);
  EXPECT_TRUE(a) << firstError(why);
  return a;
}

/// The height demo tour, planned for frames of `rs`.
void planHallHeights(const RenderSettings& rs, PlannedTour& t) {
  ASSERT_EQ(readTour(test::sourcePath("tours/hall-heights.yaml"), t), PipelineStatus::Ok) << firstError(t.diag);
  PipelineOptions req;
  req.frame_width_px = rs.width, req.frame_height_px = rs.height, req.frames_per_s = rs.fps;
  ASSERT_EQ(planTour(req, t), PipelineStatus::Ok) << firstError(t.diag);
  ASSERT_TRUE(t.triangles) << "a plan with height levels keeps its exact audit";
}

TEST_F(RunTourTest, FramesCsvOfAHeightsTourHasEachFramesHeightAndTheExactAuditsVerdict) {
  PlannedTour t;
  planHallHeights(rs_, t);
  // The plan as made: the exact audit clears every frame (report.json's audit3d), and so
  // does every row.
  ASSERT_EQ(t.audit3d.frame_occluded, 0);
  const int last = std::min(frameCount(t.walk, rs_.fps), 90);
  const std::optional<TriangleAudit> whole = wholeAudit(t);
  ASSERT_TRUE(whole);
  for (const FrameRow& row : renderAndCheck(t, *whole, last, "as_planned")) EXPECT_EQ(row.sight_exact, 1) << "frame " << row.frame;
  // The camera across the low row from the guide (aisle 2 while the guide walks aisle 1,
  // 5.41 m away at alpha 90 deg), drawn where it is given: at 1.3 m, then rising to 4.1 m
  // over the first 6 s. Low, the row blocks the lines of sight; high, it looks over.
  rs_.keep_given_poses = true;
  std::vector<CameraStep>& steps = t.camera_as_executed.steps;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const double s = static_cast<double>(k) * t.op.dt_s;
    steps[k].l_m = 5.41, steps[k].alpha_rad = M_PI / 2, steps[k].beta_rad = 0;
    steps[k].h_m = s < 3 ? 1.3 : std::min(4.1, 1.3 + (s - 3) * 1.0);
  }
  const std::vector<FrameRow> rows = renderAndCheck(t, *whole, last, "across_the_row");
  int low_blocked = 0, high_clear = 0;
  double h_min = 1e9, h_max = -1e9;
  for (const FrameRow& row : rows) {
    low_blocked += row.camera_h_m < 1.31 && row.sight_exact == 0;
    high_clear += row.camera_h_m > 3.5 && row.sight_exact == 1;
    h_min = std::min(h_min, row.camera_h_m), h_max = std::max(h_max, row.camera_h_m);
  }
  EXPECT_GT(low_blocked, 0) << "the row hides the guide from a camera at 1.3 m";
  EXPECT_GT(high_clear, 0) << "a raised camera sees it over the row";
  EXPECT_NEAR(h_min, 1.3, 1e-9);
  EXPECT_GT(h_max, 4.0);
}

TEST_F(RunTourTest, FramesCsvOfAOneHeightTourDecidesSightExactOverTheWholeHeightOfItsFrames) {
  PlannedTour t;
  plan(t);
  ASSERT_FALSE(t.triangles) << "one height: no exact audit in the plan; the render builds its own";
  const int frames = std::min(frameCount(t.walk, rs_.fps), 30);  // 2 s: the factory's frames are slow to draw
  const std::optional<TriangleAudit> whole = wholeAudit(t);
  ASSERT_TRUE(whole);
  for (const FrameRow& row : renderAndCheck(t, *whole, frames, "as_planned"))
    EXPECT_NEAR(row.camera_h_m, t.tour->camera.height_m, 5e-4) << "frame " << row.frame;
  // Heights the band does not hold (0.4 m rising to 7 m over those 2 s, given as they
  // are): the render's audit must hold the triangles of every height its frames' lines of
  // sight pass.
  rs_.keep_given_poses = true;
  std::vector<CameraStep>& steps = t.camera_as_executed.steps;
  for (std::size_t k = 0; k < steps.size(); ++k) steps[k].h_m = 0.4 + 6.6 * std::min(1.0, k * t.op.dt_s / 1.9);
  const std::vector<FrameRow> rows = renderAndCheck(t, *whole, frames, "every_height");
  ASSERT_FALSE(rows.empty());
  EXPECT_LT(rows.front().camera_h_m, 0.5);
  EXPECT_GT(rows.back().camera_h_m, 6.9);
}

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
  EXPECT_EQ(readText(out + "/frames.csv"), kFramesCsvHeader + r.result.csv);
  EXPECT_EQ(readText(out + "/frames.csv").rfind("frame,t,visible_fraction,camera_h,sight_exact\n", 0), 0u);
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
