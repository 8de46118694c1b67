// Frame poses between planner steps: the camera follows in the guide's frame, every
// pose is legal (checked like the planned steps), or flagged when none near is.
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
    s.l_m = 2, s.alpha_rad = 0;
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

}  // namespace
}  // namespace tourgen
