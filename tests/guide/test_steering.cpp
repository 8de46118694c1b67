// The guide walked by hand (guide/steering.h): the speed follows the keys within the
// acceleration limit and never passes the top speed (half of it walking back), the heading
// turns at the turn rate, and the guide stops at a wall of the walk layout or the map's edge.
#include <gtest/gtest.h>

#include <cmath>

#include "tourgen/guide/steering.h"

namespace tourgen {
namespace {

/// A 10 m x 4 m walk layout of 0.1 m cells with a wall across it at u = 6 .. 6.2 m.
OccupancyGrid walledGrid() {
  OccupancyGrid g;
  g.cell_m = 0.1, g.width = 100, g.height = 40;
  g.blocked.assign(std::size_t(g.width) * g.height, 0);
  for (int j = 0; j < g.height; ++j)
    for (int i = 60; i < 62; ++i) g.blocked[std::size_t(j) * g.width + i] = 1;
  return g;
}

GuideParams limits() {
  GuideParams p;
  p.radius_m = 0.3, p.speed_mps = 1.2, p.acceleration_mps2 = 0.8, p.turn_rate_radps = 1.5;
  return p;
}

TEST(Steering, TheSpeedFollowsTheKeysWithinTheAccelerationAndTopSpeed) {
  const OccupancyGrid grid = walledGrid();
  const ObstacleAudit walk(grid);
  const GuideParams p = limits();
  const double dt = 0.1, dv = p.acceleration_mps2 * dt;
  SteeredGuide g{1, 2, 0, 0, 0};
  // Full ahead: exactly one acceleration step per time step until the top speed, which is
  // reached exactly and never passed.
  double before = g.speed_mps;
  for (int k = 0; k < 30; ++k) {
    const double u_before = g.u_m;
    ASSERT_TRUE(steerGuide(g, {1, 0}, p, dt, walk));
    EXPECT_LE(g.speed_mps, p.speed_mps);
    EXPECT_LE(g.speed_mps - before, dv + 1e-15) << "at step " << k;
    if (before + dv <= p.speed_mps) {
      EXPECT_NEAR(g.speed_mps - before, dv, 1e-12) << "at step " << k;
    }
    EXPECT_NEAR(g.u_m - u_before, g.speed_mps * dt, 1e-12);  // moves at the new speed
    before = g.speed_mps;
  }
  EXPECT_EQ(g.speed_mps, p.speed_mps);
  EXPECT_NEAR(g.v_m, 2, 1e-12);
  // Half ahead: slows down to half the top speed, one acceleration step at a time.
  SteeredGuide h = g;
  ASSERT_TRUE(steerGuide(h, {0.5, 0}, p, dt, walk));
  EXPECT_NEAR(h.speed_mps, p.speed_mps - dv, 1e-12);
  for (int k = 0; k < 10; ++k) steerGuide(h, {0.5, 0}, p, dt, walk);
  EXPECT_NEAR(h.speed_mps, 0.5 * p.speed_mps, 1e-12);
  // Back: at most half the top speed backwards.
  SteeredGuide b{4, 2, 0, 0, 0};
  for (int k = 0; k < 30; ++k) {
    ASSERT_TRUE(steerGuide(b, {-1, 0}, p, dt, walk));
    EXPECT_GE(b.speed_mps, -0.5 * p.speed_mps - 1e-12);
  }
  EXPECT_NEAR(b.speed_mps, -0.5 * p.speed_mps, 1e-12);
  EXPECT_LT(b.u_m, 4);
  EXPECT_NEAR(b.walked_m, 4 - b.u_m, 1e-9);  // the distance walked, either way
}

TEST(Steering, TheHeadingTurnsAtTheTurnRateAndStaysInRange) {
  const OccupancyGrid grid = walledGrid();
  const ObstacleAudit walk(grid);
  const GuideParams p = limits();
  const double dt = 0.1;
  SteeredGuide g{3, 2, 0, 0, 0};
  ASSERT_TRUE(steerGuide(g, {0, 1}, p, dt, walk));
  EXPECT_NEAR(g.heading_rad, p.turn_rate_radps * dt, 1e-12);  // full left
  ASSERT_TRUE(steerGuide(g, {0, -0.5}, p, dt, walk));
  EXPECT_NEAR(g.heading_rad, 0.5 * p.turn_rate_radps * dt, 1e-12);  // half right
  for (int k = 0; k < 100; ++k) {  // 15 rad of turning: wrapped, never outside [-pi, pi]
    ASSERT_TRUE(steerGuide(g, {0, 1}, p, dt, walk));
    EXPECT_LE(std::fabs(g.heading_rad), M_PI);
  }
  EXPECT_NEAR(std::remainder(g.heading_rad - (0.5 + 100) * p.turn_rate_radps * dt, 2 * M_PI), 0, 1e-9);
  EXPECT_EQ(g.u_m, 3);  // turning in place: no key ahead, no move
  EXPECT_EQ(g.v_m, 2);
  EXPECT_EQ(g.walked_m, 0);
}

TEST(Steering, TheGuideStopsAtAWallAndAtTheMapsEdge) {
  const OccupancyGrid grid = walledGrid();
  const ObstacleAudit walk(grid);
  const GuideParams p = limits();
  const double dt = 0.1;
  SteeredGuide g{4, 2, 0, 0, 0};
  int bumps = 0;
  for (int k = 0; k < 200; ++k) {
    const SteeredGuide before = g;
    if (!steerGuide(g, {1, 0}, p, dt, walk)) {
      ++bumps;
      EXPECT_EQ(g.speed_mps, 0) << "stands after bumping";
      EXPECT_EQ(g.u_m, before.u_m) << "where it was";
      EXPECT_EQ(g.walked_m, before.walked_m);
    }
    EXPECT_TRUE(walk.diskClear(g.u_m, g.v_m, p.radius_m));
    EXPECT_LE(g.u_m, 6 - p.radius_m);
  }
  EXPECT_GT(bumps, 0);
  EXPECT_GT(g.u_m, 6 - p.radius_m - 0.1) << "walked up to the wall";
  // Turned round, it walks away from the wall again.
  g.heading_rad = M_PI;
  for (int k = 0; k < 10; ++k) EXPECT_TRUE(steerGuide(g, {1, 0}, p, dt, walk));
  EXPECT_LT(g.u_m, 6 - p.radius_m - 0.1);
  // The map's edge (v = 0) is a wall too.
  SteeredGuide e{2, 1, -M_PI / 2, 0, 0};
  for (int k = 0; k < 100; ++k) steerGuide(e, {1, 0}, p, dt, walk);
  EXPECT_GE(e.v_m, p.radius_m);
  EXPECT_LT(e.v_m, p.radius_m + 0.1);
}

}  // namespace
}  // namespace tourgen
