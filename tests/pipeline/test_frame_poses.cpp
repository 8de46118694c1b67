// Frame poses between planner steps: the camera follows in the guide's frame at its
// planned heights, every pose is legal (checked like the planned steps, in the height
// columns when the sight index has them), or flagged when none near is.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "tourgen/pipeline/frame_poses.h"

namespace tourgen {
namespace {

TEST(FramePoses, BetweenStepsTheCameraFollowsInTheGuidesFrameAndStaysLegal) {
  // A guide walking along +u at 1 m/s past a pillar; the camera 2 m behind.
  OccupancyGrid g;
  g.cell_m = 0.1, g.width = 200, g.height = 100;
  g.blocked.assign(std::size_t(g.width) * g.height, 0);
  GuidePlan walk;
  CameraPlan cam;
  for (int k = 0; k <= 100; ++k) {
    walk.samples.push_back({0.1 * k, 5 + 0.1 * k, 5, 0, 1.0});
    CameraStep s;
    s.l_m = 2, s.alpha_rad = 0, s.h_m = 1.7;
    s.u_m = 3 + 0.1 * k, s.v_m = 5;
    cam.steps.push_back(s);
  }
  const SightIndex sight(g, 0.2);
  FramePoseParams p;
  p.fps = 25;
  EXPECT_EQ(frameCount(walk, 25), 251);
  const auto poses = framePoses(walk, cam, sight, p, 0, 1000);
  ASSERT_EQ(poses.size(), 251u);
  for (const FramePose& f : poses) {
    EXPECT_NEAR(f.guide_u_m, 5 + f.t_s, 1e-9);
    EXPECT_NEAR(f.camera_u_m, f.guide_u_m - 2, 1e-9) << "2 m behind at every frame, not only at steps";
    EXPECT_FALSE(f.snapped);
    EXPECT_NEAR(f.camera.eye[1], 1.7, 1e-12);
    EXPECT_NEAR(f.camera.eye[2], -5, 1e-12);  // world z = -v
  }
  // A shard of the frames is the same poses.
  const auto part = framePoses(walk, cam, sight, p, 100, 150);
  ASSERT_EQ(part.size(), 50u);
  EXPECT_EQ(part[0].t_s, poses[100].t_s);
  EXPECT_EQ(part[49].camera.eye[0], poses[149].camera.eye[0]);
  // A post the camera passes at u = 8.0 (0.2 m across; the steps here ignore it):
  // interpolated poses that touch it are detected and replaced by legal ones (here the
  // camera pulled in towards the guide) where there are any, and flagged where there are
  // none (the guide itself next to the post, the camera straight behind it).
  for (int j = 48; j < 52; ++j) g.blocked[std::size_t(j) * g.width + 80] = g.blocked[std::size_t(j) * g.width + 81] = 1;
  const SightIndex posted(g, 0.2);
  int snapped = 0, illegal = 0;
  for (const FramePose& f : framePoses(walk, cam, posted, p, 0, 1000)) {
    snapped += f.snapped, illegal += f.illegal;
    if (f.illegal) {
      EXPECT_LT(std::fabs(f.guide_u_m - 8.1), 1.0) << "t = " << f.t_s << ": a legal pose exists this far from the post";
      continue;
    }
    EXPECT_TRUE(posted.cameraFree(f.camera_u_m, f.camera_v_m)) << "t = " << f.t_s;
    EXPECT_TRUE(posted.lineOfSight(f.camera_u_m, f.camera_v_m, f.guide_u_m, f.guide_v_m)) << "t = " << f.t_s;
  }
  EXPECT_GT(snapped - illegal, 10) << "poses repaired by pulling the camera in";
}

TEST(FramePoses, NoPoseIsIllegalWithoutBeingFlaggedOnRandomPlansAmongRandomPosts) {
  // Random camera steps (each legal for its own guide sample) around a guide walking
  // among random posts: whatever the steps, a returned pose is legal or flagged.
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> unit(0, 1);
  int snapped = 0, illegal = 0, frames = 0;
  for (int trial = 0; trial < 40; ++trial) {
    OccupancyGrid g;
    g.cell_m = 0.1, g.width = 120, g.height = 120;
    g.blocked = std::vector<uint8_t>(std::size_t(120) * 120, 0);
    for (int q = 0; q < 25; ++q) {
      const int i = 5 + static_cast<int>(unit(rng) * 110), j = 5 + static_cast<int>(unit(rng) * 110);
      for (int dj = 0; dj < 3; ++dj)
        for (int di = 0; di < 3; ++di) g.blocked[std::size_t(j + dj - 1) * g.width + i + di - 1] = 1;
    }
    const SightIndex sight(g, 0.2);
    GuidePlan walk;
    CameraPlan cam;
    double u = 2 + unit(rng), v = 2 + unit(rng), h = unit(rng) * 2 * M_PI;
    for (int k = 0; k < 30; ++k) {
      h += (unit(rng) - 0.5) * 0.8;
      u = std::clamp(u + 0.15 * std::cos(h), 1.0, 11.0), v = std::clamp(v + 0.15 * std::sin(h), 1.0, 11.0);
      walk.samples.push_back({0.1 * k, u, v, h, 1.5});
      CameraStep s;
      s.h_m = 1.7;
      for (int attempt = 0; attempt < 200; ++attempt) {
        s.l_m = 1 + 3 * unit(rng), s.alpha_rad = (unit(rng) - 0.5) * 3;
        s.u_m = u + s.l_m * std::cos(h + M_PI + s.alpha_rad), s.v_m = v + s.l_m * std::sin(h + M_PI + s.alpha_rad);
        if (sight.cameraFree(s.u_m, s.v_m) && sight.lineOfSight(s.u_m, s.v_m, u, v)) break;
      }
      cam.steps.push_back(s);
    }
    FramePoseParams p;
    p.fps = 60;
    for (const FramePose& f : framePoses(walk, cam, sight, p, 0, 1000)) {
      ++frames, snapped += f.snapped, illegal += f.illegal;
      if (f.illegal) continue;
      EXPECT_TRUE(sight.cameraFree(f.camera_u_m, f.camera_v_m) &&
                  sight.lineOfSight(f.camera_u_m, f.camera_v_m, f.guide_u_m, f.guide_v_m))
          << "trial " << trial << ", t = " << f.t_s << (f.snapped ? " (snapped)" : "");
    }
  }
  std::printf("random plans: %d frames, %d snapped, %d without a legal pose near the steps\n", frames, snapped, illegal);
  EXPECT_GT(snapped, 50) << "the random plans should cut corners, or this tests nothing";
}

/// A guide walking along +u at 1 m/s at v = 5 for 10 s, the camera 2 m from it at alpha
/// (0: straight behind; pi/2: beside it at v = 3) at height h_at(k) of step k; over a
/// 20 m x 10 m grid of 0.1 m cells.
struct Walk {
  OccupancyGrid grid;
  GuidePlan walk;
  CameraPlan cam;
};
template <class H>
Walk walkWith(H h_at, double alpha_rad = 0) {
  Walk w;
  w.grid.cell_m = 0.1, w.grid.width = 200, w.grid.height = 100;
  w.grid.blocked.assign(std::size_t(w.grid.width) * w.grid.height, 0);
  for (int k = 0; k <= 100; ++k) {
    w.walk.samples.push_back({0.1 * k, 5 + 0.1 * k, 5, 0, 1.0});
    CameraStep s;
    s.l_m = 2, s.alpha_rad = alpha_rad, s.h_m = h_at(k);
    s.u_m = 5 + 0.1 * k + 2 * std::cos(M_PI + alpha_rad), s.v_m = 5 + 2 * std::sin(M_PI + alpha_rad);
    w.cam.steps.push_back(s);
  }
  return w;
}

/// Height columns over `grid` from world height floor_y up to 6 m above it, 0.1 m levels;
/// cells [i0, i1] x [j0, j1] occupied from lo_m to hi_m above the floor.
HeightColumns columnsOver(const OccupancyGrid& grid, double floor_y_m) {
  HeightColumns c;
  c.frame = grid, c.frame.blocked.clear();
  c.floor_y_m = floor_y_m, c.level_m = 0.1, c.levels = 60, c.words = 1;
  c.bits.assign(std::size_t(grid.width) * grid.height, 0);
  return c;
}
void occupy(HeightColumns& c, int i0, int i1, int j0, int j1, double lo_m, double hi_m) {
  const int k0 = static_cast<int>(std::lround(lo_m / c.level_m)), k1 = static_cast<int>(std::lround(hi_m / c.level_m)) - 1;
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i)
      for (int k = k0; k <= k1; ++k) c.bits[c.cellWord(i, j)] |= std::uint64_t{1} << k;
}

TEST(FramePoses, TheEyeIsAtEachStepsHeightAndGoesLinearlyBetweenSteps) {
  // 1.7 m for the first 5 s, 3.3 m after: at the steps the eye is floor + h_m, between
  // steps 49 and 50 it climbs linearly like l and alpha; the look point stays at the
  // look-at height, so the camera pitches down.
  Walk w = walkWith([](int k) { return k < 50 ? 1.7 : 3.3; });
  const SightIndex sight(w.grid, 0.2);
  FramePoseParams p;
  p.fps = 25, p.floor_y_m = 2.0;
  const auto poses = framePoses(w.walk, w.cam, sight, p, 0, 1000);
  ASSERT_EQ(poses.size(), 251u);
  for (const FramePose& f : poses) {
    const double s = f.t_s / 0.1;  // in steps
    const double want = s <= 49 ? 1.7 : s >= 50 ? 3.3 : 1.7 + (s - 49) * 1.6;
    EXPECT_NEAR(f.camera_h_m, want, 1e-9) << "t = " << f.t_s;
    EXPECT_NEAR(f.camera.eye[1], 2.0 + f.camera_h_m, 1e-12) << "t = " << f.t_s;
    EXPECT_NEAR(f.camera.target[1], 2.0 + 1.3, 1e-12);
    EXPECT_FALSE(f.snapped);
  }
  EXPECT_NEAR(poses[123].camera_h_m, 1.7 + 0.2 * 1.6, 1e-9) << "t = 4.92 s: a fifth of the way up";
}

TEST(FramePoses, WithHeightColumnsPosesAreCheckedIn3dAtTheirHeight) {
  // The camera beside the guide (at v = 3), a 2.0 m machine at u = 7.9 .. 8.1 right on
  // the camera's path. The sight layout (one band) blocks it at every height; the columns
  // block it up to 2.0 m only.
  Walk w = walkWith([](int) { return 3.3; }, M_PI / 2);
  for (int j = 28; j <= 32; ++j)
    for (int i = 79; i <= 81; ++i) w.grid.blocked[std::size_t(j) * w.grid.width + i] = 1;
  HeightColumns cols = columnsOver(w.grid, 0.0);
  occupy(cols, 79, 81, 28, 32, 0.0, 2.0);
  SightIndex sight(w.grid, 0.2);
  FramePoseParams p;
  p.fps = 25;
  int snapped_2d = 0;
  for (const FramePose& f : framePoses(w.walk, w.cam, sight, p, 0, 1000)) snapped_2d += f.snapped;
  EXPECT_GT(snapped_2d, 5) << "in the band alone the machine is in the way";
  sight.setColumns(&cols, 1.3, 1.7);
  for (const FramePose& f : framePoses(w.walk, w.cam, sight, p, 0, 1000)) {
    EXPECT_FALSE(f.snapped) << "t = " << f.t_s << ": at 3.3 m the camera passes over the machine";
    EXPECT_NEAR(f.camera.eye[1], 3.3, 1e-12);
  }
  // At 1.7 m the camera's body meets the machine: repaired or flagged, never passed.
  Walk low = walkWith([](int) { return 1.7; }, M_PI / 2);
  int snapped = 0;
  for (const FramePose& f : framePoses(low.walk, low.cam, sight, p, 0, 1000)) {
    snapped += f.snapped;
    if (f.illegal) continue;
    EXPECT_TRUE(sight.bodyFree3d(f.camera_u_m, f.camera_v_m, f.camera_h_m) &&
                sight.sight3d(f.camera_u_m, f.camera_v_m, f.camera_h_m, f.guide_u_m, f.guide_v_m))
        << "t = " << f.t_s;
  }
  EXPECT_GT(snapped, 5);
}

TEST(FramePoses, ASnappedPoseTakesItsStepsHeight) {
  // Steps at 1.7 m, then 3.3 m from step 50; a beam 2.2 .. 2.8 m above the floor over
  // the camera where it climbs (u = 7.6 .. 8.3). Both steps are legal (under the beam,
  // over it), the heights between them are not: those frames go to a step's
  // configuration at that step's height.
  Walk w = walkWith([](int k) { return k < 50 ? 1.7 : 3.3; });
  HeightColumns cols = columnsOver(w.grid, 1.0);
  occupy(cols, 76, 82, 45, 54, 2.2, 2.8);
  SightIndex sight(w.grid, 0.2);
  sight.setColumns(&cols, 1.3, 1.7);
  FramePoseParams p;
  p.fps = 25, p.floor_y_m = 1.0;
  int snapped = 0;
  for (const FramePose& f : framePoses(w.walk, w.cam, sight, p, 0, 1000)) {
    EXPECT_FALSE(f.illegal) << "t = " << f.t_s;
    EXPECT_TRUE(sight.bodyFree3d(f.camera_u_m, f.camera_v_m, f.camera_h_m) &&
                sight.sight3d(f.camera_u_m, f.camera_v_m, f.camera_h_m, f.guide_u_m, f.guide_v_m))
        << "t = " << f.t_s;
    EXPECT_NEAR(f.camera.eye[1], 1.0 + f.camera_h_m, 1e-12);
    if (!f.snapped) continue;
    ++snapped;
    EXPECT_TRUE(f.camera_h_m == 1.7 || f.camera_h_m == 3.3) << "t = " << f.t_s << ": h = " << f.camera_h_m;
  }
  EXPECT_EQ(snapped, 2) << "the frames at 4.92 s and 4.96 s (2.02 m and 2.34 m: the body in the beam)";
}

TEST(FramePoses, AStepWithoutAHeightGivesNoPosesAndSaysWhich) {
  Walk w = walkWith([](int k) { return k == 7 ? std::nan("") : 1.7; });
  const SightIndex sight(w.grid, 0.2);
  EXPECT_TRUE(framePoses(w.walk, w.cam, sight, FramePoseParams{}, 0, 1000).empty());
  const std::string why = cameraHeightsError(w.cam);
  EXPECT_EQ(why.rfind("internal error: camera step 7 of 101 has no planned height", 0), 0u) << why;
  w.cam.steps[7].h_m = 1.7;
  EXPECT_EQ(cameraHeightsError(w.cam), "");
  EXPECT_EQ(framePoses(w.walk, w.cam, sight, FramePoseParams{}, 0, 1000).size(), 301u);
}

}  // namespace
}  // namespace tourgen
