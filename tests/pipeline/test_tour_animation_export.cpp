// tour.wrl and tour.x3d play the movers and an embedded model's moving parts on the tour's clock
// (tour_export.h TourMovingPart): read back with tourgen's own loader, the exported animation at
// each tour time puts them where the plan's world has them at that time + world.time_offset.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "test_paths.h"
#include "tourgen/pipeline/movers.h"
#include "tourgen/pipeline/pipeline.h"
#include "tourgen/scene/load.h"

namespace tourgen {
namespace {

std::string firstError(const Diagnostics& d) {
  const Diagnostic* e = d.firstError();
  return e ? e->message : std::string();
}

/// The centre of the rest triangles of `object` moved by its node's delta at `t`.
std::array<double, 3> centreAt(const Scene& s, std::uint32_t object, double t) {
  AnimPose pose;
  evaluateAt(s.animation, t, pose);
  const int n = object < s.animation.object_node.size() ? s.animation.object_node[object] : -1;
  const Mat4d d = n >= 0 ? pose.node_delta[static_cast<std::size_t>(n)] : Mat4d{};
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (std::size_t tri = 0; tri < s.triangleCount(); ++tri) {
    if (s.object_ids[tri] != object) continue;
    for (int v = 0; v < 3; ++v) {
      const float* p = &s.positions[9 * tri + 3 * v];
      for (int r = 0; r < 3; ++r) {
        const double x = d.m[r] * p[0] + d.m[4 + r] * p[1] + d.m[8 + r] * p[2] + d.m[12 + r];
        lo[r] = std::min(lo[r], x), hi[r] = std::max(hi[r], x);
      }
    }
  }
  return {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
}

std::uint32_t objectNamed(const Scene& s, const std::string& name) {
  for (std::uint32_t o = 0; o < s.objects.size(); ++o)
    if (s.objects[o].name == name) return o;
  ADD_FAILURE() << "no object " << name;
  return 0;
}

TEST(TourAnimationExport, TheTourFilesPlayTheMoversAndTheModelsMovingPartsOnTheTourClock) {
  const test::ScratchDir dir("tourgen_tour_anim");
  // The sliding crate's model, embedded, and a cart crossing the east room; world time = tour + 3.
  const std::string tour = (dir.dir / "t.yaml").string();
  std::ofstream(tour) << "model: " << test::sourcePath("tests/data/scene/anim/two_rooms_sliding.wrl") << "\n"
                      << "guide:\n  start: {position: [2, 2], heading: 0}\n  stops:\n    - {position: [3, 8], dwell: 4}\n"
                      << "world:\n  time_offset: 3\n  movers:\n"
                      << "    - {label: Cart, shape: {box: [1.2, 0.8, 0.6]}, path: [[12, 2], [18, 2], [18, 8]], speed: 1, loop: true}\n";
  PlannedTour t;
  ASSERT_EQ(readTour(tour, t), PipelineStatus::Ok) << firstError(t.diag);
  PipelineOptions req;
  req.embed_model = true;
  ASSERT_EQ(planTour(req, t), PipelineStatus::Ok) << firstError(t.diag);
  const std::string out = (dir.dir / "out").string();
  std::filesystem::create_directories(out);
  ASSERT_TRUE(writePlanFiles(t, out)) << firstError(t.diag);
  const double duration = t.walk.duration_s;
  ASSERT_GT(duration, 8);
  for (const char* file : {"tour.wrl", "tour.x3d"}) {
    SCOPED_TRACE(file);
    Diagnostics diag;
    const std::optional<Scene> back = loadScene(out + "/" + file, LoadOptions{}, diag);
    ASSERT_TRUE(back) << firstError(diag);
    ASSERT_FALSE(back->animation.empty());
    const std::uint32_t cart = objectNamed(*back, "Part1"), crate = objectNamed(*back, "Part2");
    const std::uint32_t crate_rest = objectNamed(*t.scene, "Crate");
    for (double tau = 0.05; tau < duration - 0.1; tau += 0.37) {
      // The cart: its body's centre where moverPose says (its keys are decimated to 5 mm).
      const MoverPose m = moverPose(t.tour->world.movers[0], tau + 3);
      const std::array<double, 3> c = centreAt(*back, cart, tau);
      EXPECT_NEAR(c[0], m.x_m, 0.01) << tau;
      EXPECT_NEAR(c[2], m.z_m, 0.01) << tau;
      EXPECT_NEAR(c[1], t.layout->floor_y_m + 0.4, 0.01) << tau;
      // The crate: where the model's own animation has it at world time tau + 3.
      const std::array<double, 3> want = centreAt(*t.scene, crate_rest, tau + 3), got = centreAt(*back, crate, tau);
      for (int r = 0; r < 3; ++r) EXPECT_NEAR(got[r], want[r], 0.01) << tau << " axis " << r;
    }
  }
}

TEST(MovingModelPlans, APlanDependsOnItsTourAloneNotOnWhatTheSamePlannedTourSweptBefore) {
  // The page plans edit after edit in one PlannedTour: each plan must be the one a fresh
  // PlannedTour makes of the same tour file (the walk, the swept layouts, the camera).
  const test::ScratchDir dir("tourgen_moving_replan");
  const auto write = [&](const std::string& name, double dwell) {
    const std::string p = (dir.dir / name).string();
    std::ofstream(p) << "model: " << test::sourcePath("tests/data/scene/anim/two_rooms_sliding.wrl") << "\n"
                     << "guide:\n  start: {position: [2, 2], heading: 0}\n  stops:\n    - {position: [8, 8], dwell: " << dwell
                     << "}\n";
    return p;
  };
  const std::string long_tour = write("long.yaml", 30), short_tour = write("short.yaml", 1);
  const auto plan = [](PlannedTour& t, const std::string& path) {
    ASSERT_EQ(readTour(path, t), PipelineStatus::Ok) << firstError(t.diag);
    ASSERT_EQ(planTour(PipelineOptions{}, t), PipelineStatus::Ok) << firstError(t.diag);
  };
  PlannedTour reused;
  plan(reused, long_tour);
  plan(reused, short_tour);  // after a longer tour's sweep
  PlannedTour fresh;
  plan(fresh, short_tour);
  ASSERT_EQ(reused.walk.samples.size(), fresh.walk.samples.size());
  for (std::size_t k = 0; k < fresh.walk.samples.size(); ++k) {
    EXPECT_EQ(reused.walk.samples[k].u_m, fresh.walk.samples[k].u_m) << k;
    EXPECT_EQ(reused.walk.samples[k].v_m, fresh.walk.samples[k].v_m) << k;
  }
  EXPECT_EQ(reused.layout->walk_grid.blocked, fresh.layout->walk_grid.blocked);
  EXPECT_EQ(reused.layout->sight_grid.blocked, fresh.layout->sight_grid.blocked);
  EXPECT_EQ(reused.sweep_t1_s, fresh.sweep_t1_s);
  ASSERT_EQ(reused.camera_as_executed.steps.size(), fresh.camera_as_executed.steps.size());
  for (std::size_t k = 0; k < fresh.camera_as_executed.steps.size(); ++k)
    EXPECT_EQ(reused.camera_as_executed.steps[k].u_m, fresh.camera_as_executed.steps[k].u_m) << k;
  // The longer tour's window is longer: its sweep was not the short one's.
  PlannedTour longer;
  plan(longer, long_tour);
  EXPECT_GT(longer.sweep_t1_s, fresh.sweep_t1_s);
}

}  // namespace
}  // namespace tourgen
