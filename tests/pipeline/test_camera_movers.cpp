// world.movers for the camera (camera_movers.h): the exact segment tests against a mover's body
// and the planners' per-step disks.
#include <gtest/gtest.h>

#include <cmath>

#include "tourgen/pipeline/camera_movers.h"
#include "tourgen/pipeline/movers.h"

namespace tourgen {
namespace {

MoverSpec box(double heading_deg) {
  MoverSpec m;
  m.label = "Box";
  m.shape = MoverSpec::Shape::Box;
  m.size_m[0] = 2, m.size_m[1] = 1.5, m.size_m[2] = 1;  // length, height, width
  const double h = heading_deg * M_PI / 180;
  // From (0, 0) along the heading (map: counter-clockwise from +x, seen from above: z = -v).
  m.path_xz_m = {{0, 0}, {10 * std::cos(h), -10 * std::sin(h)}};
  m.speed_mps = 1;
  m.start_s = 100;  // waiting at its first point, facing along the path
  return m;
}

TEST(CameraMovers, ASegmentAgainstAMoversBoxAgreesWithDenseSamplingOfItsFootprintAndHeight) {
  for (const double heading : {0.0, 30.0, 90.0, 135.0}) {
    const MoverSpec m = box(heading);
    int hits = 0, checked = 0;
    for (int a = 0; a < 20; ++a)
      for (int b = 0; b < 20; ++b) {
        // Segments from a ring 3 m out to points near the box, at heights across its top.
        const double ang = a * 2 * M_PI / 20;
        const double u0 = 3 * std::cos(ang), v0 = 3 * std::sin(ang), y0 = 0.5 + 0.1 * b;
        const double u1 = 0.3 * std::cos(ang * 3), v1 = -0.2 * std::sin(ang * 2), y1 = 2.0 - 0.08 * b;
        bool dense = false;
        for (int i = 0; i <= 2000 && !dense; ++i) {
          const double f = i / 2000.0, u = u0 + f * (u1 - u0), v = v0 + f * (v1 - v0), y = y0 + f * (y1 - y0);
          dense = y <= m.size_m[1] && moverFootprintDistance(m, 0, u, -v) == 0;
        }
        const bool exact = segmentHitsMover(m, 0, u0, v0, y0, u1, v1, y1);
        if (exact != dense) {
          // Only a graze the samples step over may differ: then the segment passes within a
          // sample's length of the body.
          EXPECT_TRUE(exact) << heading << " " << a << " " << b;
        }
        hits += exact, ++checked;
      }
    EXPECT_GT(hits, checked / 10) << heading;
    EXPECT_LT(hits, checked) << heading;
  }
}

TEST(CameraMovers, ALineOfSightPassesOverAMoverLowerThanItAndThroughOneAsTallAsIt) {
  MoverSpec m = box(0);
  m.shape = MoverSpec::Shape::Cylinder;
  m.size_m[0] = 0.5, m.size_m[1] = 1.2, m.size_m[2] = 0;
  // Across its axis at 1.3 m, then at 1.2 m exactly (its top: not below it, so clear), then 1.19 m.
  EXPECT_FALSE(segmentHitsMover(m, 0, -3, 0, 1.3, 3, 0, 1.3));
  EXPECT_FALSE(segmentHitsMover(m, 0, -3, 0, 1.2, 3, 0, 1.2));
  EXPECT_TRUE(segmentHitsMover(m, 0, -3, 0, 1.19, 3, 0, 1.19));
  // Tangent to its side (0.5 m from the axis) is clear; 1 mm inside is not.
  EXPECT_FALSE(segmentHitsMover(m, 0, -3, 0.5, 1.0, 3, 0.5, 1.0));
  EXPECT_TRUE(segmentHitsMover(m, 0, -3, 0.499, 1.0, 3, 0.499, 1.0));
  // Slanted lines: rising from 0.2 m to 2.2 m over u in [-3, 3] it enters the disk (u = -0.5)
  // at 1.03 m, below the top; falling from 1.7 m to 1.25 m it stays above the top all the way;
  // rising from 1.0 m to 1.6 m it is at 1.25 m where it enters (above 1.2) and higher after.
  EXPECT_TRUE(segmentHitsMover(m, 0, -3, 0, 0.2, 3, 0, 2.2));
  EXPECT_FALSE(segmentHitsMover(m, 0, -3, 0, 1.7, 3, 0, 1.25));
  EXPECT_FALSE(segmentHitsMover(m, 0, -3, 0, 1.0, 3, 0, 1.6));
  EXPECT_TRUE(segmentHitsMover(m, 0, -3, 0, 0.9, 3, 0, 1.5));  // enters at 1.15 m
}

/// Every corner of mover m's footprint over [t - dt/2, t + dt/2] (21 times) lies in body b.
void expectHeldOverTheWindow(const MoverSpec& m, double t_step, double dt, const MovingBody& b) {
  for (int s = -10; s <= 10; ++s) {
    const double t = t_step + s * dt / 20;
    const MoverPose p = moverPose(m, t);
    const double fu = std::cos(p.heading_rad), fv = std::sin(p.heading_rad);
    for (const double a : {-0.5 * m.size_m[0], 0.5 * m.size_m[0]})
      for (const double c : {-0.5 * m.size_m[2], 0.5 * m.size_m[2]}) {
        const double u = p.x_m + a * fu - c * fv, v = -p.z_m + a * fv + c * fu;
        EXPECT_LE(movingBodyDistance(b, u, v), 1e-9) << t_step << " " << s;
      }
  }
}

TEST(CameraMovers, TheStepsBodiesHoldTheMoverOverHalfAStepEitherSideAndOnlyNearTheGuide) {
  MoverSpec m = box(0);
  m.start_s = 0, m.speed_mps = 2;
  const double dt = 0.1;
  std::vector<TargetState> guide;
  for (int k = 0; k < 30; ++k) guide.push_back({1.0, 0.0, 0.0});  // the guide stands at (1, 0)
  MovingObstacles out;
  std::string why;
  ASSERT_TRUE(movingObstaclesOf({m}, guide, dt, 0, 2.0, out, why)) << why;
  ASSERT_EQ(out.steps(), 30);
  int kept = 0;
  for (int k = 0; k < 30; ++k) {
    const double centre_u = 2.0 * k * dt;
    // A box along +u, lengthened by 2 m/s x 0.05 s at each end; kept while within 2 m plus its
    // half-diagonal of the guide.
    const bool near = std::fabs(centre_u - 1.0) <= 2.0 + std::hypot(1.1, 0.5) + 1e-12;
    ASSERT_EQ(out.first[k + 1] - out.first[k], near ? 1u : 0u) << k;
    if (!near) continue;
    ++kept;
    const MovingBody& b = out.bodies[out.first[k]];
    EXPECT_NEAR(b.u_m, centre_u, 1e-9);
    EXPECT_FALSE(b.round) << "a straight path";
    EXPECT_NEAR(b.half_length_m, 1.0 + 0.1, 1e-12);
    EXPECT_NEAR(b.half_width_m, 0.5, 1e-12);
    EXPECT_EQ(b.top_m, 1.5);
    if (k > 0) expectHeldOverTheWindow(m, k * dt, dt, b);
  }
  EXPECT_GT(kept, 10);
  EXPECT_LT(kept, 30);
}

TEST(CameraMovers, AStepWhoseHalfStepWindowHoldsACornerGetsTheGrownCircumscribedDisk) {
  MoverSpec m = box(0);
  m.start_s = 0, m.speed_mps = 1;
  m.path_xz_m = {{0, 0}, {5, 0}, {5, -5}};  // east, then a left turn north (map +v)
  const double dt = 0.1;
  // The corner at t = 5 s: steps 49, 50 and 51 (their windows [4.85, 4.95], [4.95, 5.05],
  // [5.05, 5.15]) — only step 50's window holds it.
  std::vector<TargetState> guide(60, TargetState{5.0, 0.0, 0.0});
  MovingObstacles out;
  std::string why;
  ASSERT_TRUE(movingObstaclesOf({m}, guide, dt, 0, 5.0, out, why)) << why;
  for (const int k : {49, 50, 51}) {
    ASSERT_EQ(out.first[k + 1] - out.first[k], 1u) << k;
    const MovingBody& b = out.bodies[out.first[k]];
    EXPECT_EQ(b.round, k == 50) << k;
    if (b.round) {
      EXPECT_NEAR(b.half_length_m, std::hypot(1.0, 0.5) + 0.05, 1e-12);
    }
    expectHeldOverTheWindow(m, k * dt, dt, b);
  }
}

}  // namespace
}  // namespace tourgen
