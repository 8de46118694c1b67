// A tour edited and played live (pipeline/live_tour.h), driven as tourgen serve's session
// drives it: plan, edit and plan again, drag through the executor while frames are taken,
// steer with the receding camera, draw, save.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "test_paths.h"
#include "tourgen/pipeline/live_tour.h"
#include "tourgen/tour/tour.h"

namespace tourgen {
namespace {

std::string firstError(const Diagnostics& d) {
  const Diagnostic* e = d.firstError();
  return e ? formatDiagnostic(*e) : "";
}

class LiveTourTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    Diagnostics diag;
    base_ = readTourFile(test::sourcePath("tests/data/serve/short.yaml"), diag);
    ASSERT_TRUE(base_) << firstError(diag);
    world_ = loadLiveWorld(*base_, diag);
    ASSERT_TRUE(world_) << firstError(diag);
  }
  static void TearDownTestSuite() { world_.reset(), base_.reset(); }

  static std::unique_ptr<LiveTour> planned(const TourEdit& e = {}) {
    auto live = std::make_unique<LiveTour>(*base_, world_, 160, 90, 80);
    live->edit(e);
    std::string why;
    const std::optional<PipelineStatus> status = live->plan(why);
    EXPECT_TRUE(status) << why;
    EXPECT_EQ(status.value_or(PipelineStatus::Internal), PipelineStatus::Ok) << firstError(live->plan().diag);
    return live;
  }

  static std::optional<Tour> base_;
  static std::shared_ptr<const LiveWorld> world_;
};
std::optional<Tour> LiveTourTest::base_;
std::shared_ptr<const LiveWorld> LiveTourTest::world_;

TEST_F(LiveTourTest, PlansTheTourAsEditedAndNamesTheStopAPlanFailsAt) {
  const auto live = planned();
  ASSERT_TRUE(live->planned());
  EXPECT_EQ(live->onlineMode(), "none");
  EXPECT_EQ(live->tour().online_mode, "none");
  EXPECT_GT(live->duration_s(), 3);
  EXPECT_EQ(live->frames(), static_cast<int>(std::floor(live->duration_s() * 15 + 1e-9)) + 1);
  EXPECT_EQ(live->plan().camera_as_executed.steps.size(), live->plan().walk.samples.size());
  LiveTour::Map map;
  std::string why;
  ASSERT_TRUE(live->map(map, why)) << why;
  EXPECT_NE(map.svg.find("<svg"), std::string::npos);
  EXPECT_GT(map.scale_px_per_m, 0);

  // A second stop far outside the factory: the plan fails, its error at that stop's line.
  TourEdit e;
  e.stops = std::vector<TourEdit::Stop>{{0, 15, 0, "Near"}, {5000, 5000, 0, ""}};
  live->edit(e);
  EXPECT_EQ(live->tour().guide.stops[1].label, "Stop 2");
  std::string no;
  const std::optional<PipelineStatus> status = live->plan(no);
  ASSERT_TRUE(status);
  EXPECT_NE(*status, PipelineStatus::Ok);
  EXPECT_FALSE(live->planned());
  const Diagnostic* err = live->plan().diag.firstError();
  ASSERT_NE(err, nullptr);
  EXPECT_EQ(err->line, LiveTour::kStopLine0 + 1) << err->message;
}

TEST_F(LiveTourTest, DragsGoThroughTheExecutorFrameByFrame) {
  TourEdit e;
  e.online = "safe-path";
  e.planner = "best-first";
  const auto live = planned(e);
  ASSERT_TRUE(live->dragsApply());
  std::string field;
  EXPECT_EQ(live->whyNoDrags(field), "");
  std::string why;
  ASSERT_TRUE(live->seek(0, why)) << why;
  ASSERT_TRUE(live->executing());
  EXPECT_EQ(live->executorStep(), 0);
  // A drag to the right (farther) for the first 30 frames, then none.
  live->drag(0.5, 0);
  int last_step = 0;
  for (int n = 0; n < 30; ++n) {
    const std::optional<FramePose> pose = live->playFrame(n);
    ASSERT_TRUE(pose);
    EXPECT_NEAR(pose->t_s, n / 15.0, 1e-9);
    // The eye at the executed steps' height (one level: the tour's camera.height).
    EXPECT_EQ(pose->camera_h_m, live->plan().camera_as_executed.steps[0].h_m);
    EXPECT_EQ(pose->camera.eye[1], live->plan().layout->floor_y_m + pose->camera_h_m);
    EXPECT_GE(live->executorStep(), last_step);
    last_step = live->executorStep();
  }
  EXPECT_GT(live->pushes(), 0);
  const OnlineCounts& c = live->executorCounts();
  EXPECT_GT(c.accepted + c.collision + c.no_return + c.speed + c.out_of_range, 0);
  const auto executed = live->takeExecuted();
  EXPECT_EQ(executed.size(), static_cast<std::size_t>(live->executorStep()) + 1);
  EXPECT_TRUE(live->takeExecuted().empty()) << "each executed step is taken once";
  live->endDrag();
  const int pushes = live->pushes();
  ASSERT_TRUE(live->playFrame(40));
  EXPECT_EQ(live->pushes(), pushes) << "no push without a drag";
  // Seeking back starts again from the plan.
  ASSERT_TRUE(live->seek(0, why)) << why;
  EXPECT_EQ(live->executorStep(), 0);
  EXPECT_EQ(live->pushes(), 0);

  // Without an online mode a drag says which field to change.
  TourEdit off;
  off.online = "none";
  live->edit(off);
  EXPECT_FALSE(live->dragsApply());
  EXPECT_FALSE(live->executing());
  EXPECT_NE(live->whyNoDrags(field), "");
  EXPECT_EQ(field, "online");
  EXPECT_TRUE(live->seek(1, why)) << "nothing to place";
}

TEST(LiveTourHeights, AShiftDragPushesTheCamerasHeightLevelByLevel) {
  // tours/hall-heights.yaml has camera height levels: a vertical drag with height (the page's
  // Shift) pushes the level up, one per step, where a plain one would push alpha.
  Diagnostics diag;
  const std::optional<Tour> base = readTourFile(test::sourcePath("tours/hall-heights.yaml"), diag);
  ASSERT_TRUE(base) << firstError(diag);
  const auto world = loadLiveWorld(*base, diag);
  ASSERT_TRUE(world) << firstError(diag);
  LiveTour live(*base, world, 160, 90, 80);
  TourEdit e;
  e.online = "viability";
  e.planner = "best-first";
  live.edit(e);
  std::string why;
  const std::optional<PipelineStatus> status = live.plan(why);
  ASSERT_TRUE(status) << why;
  ASSERT_EQ(*status, PipelineStatus::Ok) << firstError(live.plan().diag);
  ASSERT_TRUE(live.seek(0, why)) << why;
  ASSERT_TRUE(live.executing());
  live.drag(0, -0.5, true);  // up, with Shift
  // Frames (30 a second) are closer than time steps (0.1 s): at most one execution step per
  // frame, so the step before it (lastExecuted) is q' of the next one. An accepted push is one
  // level up, l and alpha kept.
  int level_ups = 0, other = 0, steps = 0;
  for (int n = 1; n < 120; ++n) {
    const int before = live.executorStep();
    const CameraStep q1 = live.lastExecuted().executed;
    ASSERT_TRUE(live.playFrame(n));
    ASSERT_LE(live.executorStep(), before + 1);
    if (live.executorStep() != before + 1 || before == 0) continue;
    ++steps;
    const OnlineStepResult& r = live.lastExecuted();
    if (!r.accepted || r.zero_command) continue;
    const bool up = r.executed.h == q1.h + 1 && r.executed.i == q1.i && r.executed.j == q1.j;
    level_ups += up, other += !up;
  }
  EXPECT_GT(steps, 20);
  EXPECT_GT(level_ups, 0);
  EXPECT_EQ(other, 0) << "a Shift-drag pushes the height only";
  EXPECT_GT(live.pushes(), 0);
  live.endDrag();
}

TEST(LiveTourHeights, AnEditKeepsEachWindowsPreferredHeightAndItsWeight) {
  // The page sends h0 and the fifth weight back as the tour gave them; a window without them
  // (the page's "+") gets the levels' neutral height and weight 1.
  Diagnostics diag;
  const std::optional<Tour> base = readTourFile(test::sourcePath("tests/data/serve/heights.yaml"), diag);
  ASSERT_TRUE(base) << firstError(diag);
  ASSERT_TRUE(base->camera.height_levels);
  const auto world = loadLiveWorld(*base, diag);
  ASSERT_TRUE(world) << firstError(diag);
  LiveTour live(*base, world, 160, 90, 80);
  TourEdit e;
  e.preferences.emplace(2);
  (*e.preferences)[0].to_s = 5, (*e.preferences)[0].h0_m = 2.5, (*e.preferences)[0].w5 = 2;
  (*e.preferences)[1].from_s = 5, (*e.preferences)[1].to_s = 100;
  live.edit(e);
  ASSERT_EQ(live.tour().preferences.size(), 2u);
  EXPECT_DOUBLE_EQ(live.tour().preferences[0].h0_m, 2.5);
  EXPECT_DOUBLE_EQ(live.tour().preferences[0].w5, 2);
  EXPECT_DOUBLE_EQ(live.tour().preferences[1].h0_m, base->camera.height_neutral_m);
  EXPECT_DOUBLE_EQ(live.tour().preferences[1].w5, 1);
}

TEST_F(LiveTourTest, SteeringWalksTheGuideAndTheRecedingCameraFollows) {
  const auto live = planned();
  std::string why;
  ASSERT_TRUE(live->startSteering(0, why)) << why;
  ASSERT_TRUE(live->steering());
  const double u0 = live->plan().walk.samples[0].u_m, v0 = live->plan().walk.samples[0].v_m;
  live->steerKeys(1, 0);
  for (int k = 0; k < 20; ++k) ASSERT_TRUE(live->steerStep(why)) << why;
  const SteerStatus s = live->steerStatus();
  EXPECT_EQ(s.step, 20);
  EXPECT_GT(s.speed_mps, 0);
  EXPECT_GT(std::hypot(s.guide_u_m - u0, s.guide_v_m - v0), 0.3) << "walked ahead";
  EXPECT_GT(s.step_us_max, 0);
  const FramePose pose = live->steeringFrame();
  EXPECT_EQ(pose.guide_u_m, s.guide_u_m);
  EXPECT_EQ(pose.camera_v_m, s.camera_v_m);
  EXPECT_NEAR(pose.t_s, 19 * live->dt_s(), 1e-12);
  EXPECT_EQ(pose.camera_h_m, live->plan().op.h_min_m) << "the receding camera's step's height";
  EXPECT_EQ(pose.camera.eye[1], live->plan().layout->floor_y_m + pose.camera_h_m);
  live->stopSteering();
  EXPECT_FALSE(live->steering());

  // Unplanned, steering is refused.
  LiveTour fresh(*base_, world_, 160, 90, 80);
  EXPECT_FALSE(fresh.startSteering(0, why));
  EXPECT_NE(why.find("plan the tour first"), std::string::npos);
}

TEST_F(LiveTourTest, DrawsFramesAndSavesTheTourAsEdited) {
  TourEdit e;
  e.online = "viability";
  const auto live = planned(e);
  const std::optional<FramePose> pose = live->playFrame(3);
  ASSERT_TRUE(pose);
  const LiveImage img = live->drawFrame(*pose);
  ASSERT_TRUE(img.ok) << img.error;
  ASSERT_GT(img.jpeg.size(), 2u);
  EXPECT_EQ(img.jpeg[0], 0xFF);
  EXPECT_EQ(img.jpeg[1], 0xD8);
  EXPECT_GT(img.visible, 0);
  live->releaseRenderer();

  const test::ScratchDir scratch("live_tour_save");  // made here, removed with what is in it
  const std::filesystem::path& dir = scratch.dir;
  const std::string path = (dir / "saved.yaml").string();
  std::string why;
  ASSERT_TRUE(live->save(path, why)) << why;
  Diagnostics diag;
  const std::optional<Tour> back = readTourFile(path, diag);
  ASSERT_TRUE(back) << firstError(diag);
  EXPECT_EQ(back->online_mode, "viability") << "the drag's mode is saved as the tour's";
  EXPECT_EQ(back->guide.stops.size(), 1u);
}

}  // namespace
}  // namespace tourgen

namespace tourgen {
namespace {

TEST(LiveTourAnimation, ThePreviewDrawsTheModelsAnimationAtTourTimePlusTheWorldsOffset) {
  // two_rooms.wrl with its crate's colour animated (red, blue, red over a looped 2 s cycle).
  const test::ScratchDir scratch("live_tour_anim");  // made here, removed with what is in it
  const std::filesystem::path& dir = scratch.dir;
  std::ofstream(dir / "t.yaml") << "model: " << test::sourcePath("tests/data/scene/anim/two_rooms_tinted.wrl")
                                 << "\nguide:\n  start: {position: [2, 2], heading: 0}\n  stops:\n"
                                    "    - {position: [3, 5], dwell: 0.5}\nrender: {fps: 10}\n";
  Diagnostics diag;
  std::optional<Tour> tour = readTourFile((dir / "t.yaml").string(), diag);
  ASSERT_TRUE(tour) << firstError(diag);
  const auto world = loadLiveWorld(*tour, diag);
  ASSERT_TRUE(world) << firstError(diag);
  ASSERT_FALSE(world->scene.animation.empty());
  auto planned = [&](double offset) {
    Tour t = *tour;
    t.world.time_offset_s = offset;
    auto live = std::make_unique<LiveTour>(t, world, 96, 64, 90);
    std::string why;
    const std::optional<PipelineStatus> status = live->plan(why);
    EXPECT_EQ(status.value_or(PipelineStatus::Internal), PipelineStatus::Ok) << why;
    return live;
  };
  const auto at0 = planned(0), at1 = planned(1);
  const std::optional<FramePose> pose = at0->playFrame(12);
  ASSERT_TRUE(pose);
  auto jpeg = [](LiveTour& live, FramePose p, double dt_s) {
    p.t_s += dt_s;
    const LiveImage img = live.drawFrame(p);
    EXPECT_TRUE(img.ok) << img.error;
    return img.jpeg;
  };
  // Each LiveTour makes its GL context current when it first draws: at0's frames first.
  const std::vector<uint8_t> now = jpeg(*at0, *pose, 0), half = jpeg(*at0, *pose, 1);
  EXPECT_EQ(jpeg(*at0, *pose, 2), now) << "a whole cycle later: the same colour";
  EXPECT_NE(half, now) << "half a cycle later: the crate is blue";
  at0->releaseRenderer();
  EXPECT_EQ(jpeg(*at1, *pose, 0), half) << "world.time_offset 1 s: the world half a cycle on";
}

}  // namespace
}  // namespace tourgen
