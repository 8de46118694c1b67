// The swept occupancy of a model's moving parts (moving_occupancy.h): a swinging box blocks
// its annulus sector, a sliding box its strip over the window only, a window before the
// clock starts the rest pose exactly; a chain of turning nodes against a dense sampling (the
// chord bound measured); hidden objects; the work limits; no allocation per sample.
// Expected regions are worked out here by hand (polar and box geometry), not by the sweep.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include "layout/synthetic.h"
#include "tourgen/layout/layout.h"
#include "tourgen/layout/moving_occupancy.h"

#include "counting_new.h"

namespace tourgen {
namespace {

using test::addBox;
constexpr double kPi = 3.14159265358979323846;

AnimClock clock(double cycle_s, bool loop, double start_s = 0) {
  AnimClock c;
  c.cycle_s = cycle_s, c.loop = loop, c.start_s = start_s, c.name = "Clock";
  return c;
}

int addCurve(AnimationSet& a, CurveKind kind, int clk, const std::vector<float>& keys,
             const std::vector<float>& values, std::uint32_t width) {
  AnimCurve c;
  c.kind = kind, c.clock = clk, c.width = width, c.name = "Curve";
  c.key_first = std::uint32_t(a.keys.size()), c.key_count = std::uint32_t(keys.size());
  c.value_first = std::uint32_t(a.values.size());
  a.keys.insert(a.keys.end(), keys.begin(), keys.end());
  a.values.insert(a.values.end(), values.begin(), values.end());
  a.curves.push_back(c);
  return int(a.curves.size()) - 1;
}

OccupancyGrid grid(double u0, double v0, int w, int h, double cell = 0.1) {
  OccupancyGrid g;
  g.origin_u_m = u0, g.origin_v_m = v0, g.cell_m = cell, g.width = w, g.height = h;
  g.blocked.assign(std::size_t(w) * std::size_t(h), 0);
  return g;
}

/// A box x in [2, 3], y in [0.5, 1], z in [-0.1, 0.1] turning about +y through the origin by
/// 0 → π/2 in 4 s (not looped): on the map (u = x, v = −z) it sweeps the quarter annulus
/// r in [2, 3.002], angle in [−2.9°, 92.9°].
Scene swingingBox() {
  Scene s;
  const uint32_t o = addBox(s, "Arm", {2, 0.5f, -0.1f}, {3, 1, 0.1f});
  AnimationSet& a = s.animation;
  a.clocks.push_back(clock(4, false));
  const int turn = addCurve(a, CurveKind::Orientation, 0, {0, 1}, {0, 1, 0, 0, 0, 1, 0, float(kPi / 2)}, 4);
  AnimNode n;
  n.name = "Pivot";
  a.nodes.push_back(n);
  a.routes.push_back({turn, AnimField::Rotation, 0});
  a.object_node.assign(s.objects.size(), -1);
  a.object_node[o] = 0;
  return s;
}

/// A box x in [0, 1], y in [0.5, 1], z in [-0.5, 0.5] sliding +10 m along x in 10 s from
/// `start_s` (not looped).
Scene slidingBox(double start_s = 0) {
  Scene s;
  addBox(s, "Floor", {-2, -0.1f, -3}, {12, 0, 3});  // still: never rasterised by the sweep
  const uint32_t o = addBox(s, "Cart", {0, 0.5f, -0.5f}, {1, 1, 0.5f});
  AnimationSet& a = s.animation;
  a.clocks.push_back(clock(10, false, start_s));
  const int slide = addCurve(a, CurveKind::Position, 0, {0, 1}, {0, 0, 0, 10, 0, 0}, 3);
  AnimNode n;
  n.name = "Track";
  a.nodes.push_back(n);
  a.routes.push_back({slide, AnimField::Translation, 0});
  a.object_node.assign(s.objects.size(), -1);
  a.object_node[o] = 0;
  return s;
}

TEST(MovingOccupancy, ASwingingBoxBlocksItsAnnulusSectorAndNothingElse) {
  const Scene s = swingingBox();
  OccupancyGrid g = grid(-5, -5, 100, 100);
  const SweepResult r = sweepMovingParts(s, 0, 4, 0.2, 1.8, g);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.moving_objects, 1u);
  EXPECT_EQ(r.moving_triangles, 12u);
  EXPECT_GT(r.chord_m, 0);
  EXPECT_LE(r.chord_m, 0.05);
  EXPECT_EQ(r.dilation_cells, 1);
  EXPECT_EQ(r.cells_blocked, g.blockedCount());
  std::size_t inside = 0;
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) {
      const double u = g.centreU(i), v = g.centreV(j), rho = std::hypot(u, v);
      const double deg = std::atan2(v, u) * 180 / kPi;
      if (rho >= 2.05 && rho <= 2.95 && deg >= 0 && deg <= 90) {
        EXPECT_TRUE(g.isBlocked(i, j)) << "swept cell (" << u << ", " << v << ") free";
        ++inside;
      }
      // At least 0.3 m away from the sector: more than a cell's half diagonal + a cell of
      // dilation.
      if (rho < 1.7 || rho > 3.35 || deg < -15 || deg > 105) {
        EXPECT_FALSE(g.isBlocked(i, j)) << u << ", " << v;
      }
    }
  // Those are the cells of the quarter annulus r in [2.05, 2.95]: π/4 (2.95² − 2.05²) m².
  EXPECT_NEAR(double(inside), kPi / 4 * (2.95 * 2.95 - 2.05 * 2.05) / 0.01, 15);
}

TEST(MovingOccupancy, ASlidingBoxBlocksTheStripItCoversInTheWindowOnly) {
  const Scene s = slidingBox();
  OccupancyGrid g = grid(-2, -3, 140, 60);
  // At t = 2 the box is at x in [2, 3], at t = 5 at [5, 6]: the strip x in [2, 6], v in [-0.5, 0.5].
  const SweepResult r = sweepMovingParts(s, 2, 5, 0.2, 1.8, g);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.moving_triangles, 12u);  // the floor is not a moving part
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) {
      const double u = g.centreU(i), v = g.centreV(j);
      if (u >= 2.05 && u <= 5.95 && std::abs(v) <= 0.45) {
        EXPECT_TRUE(g.isBlocked(i, j)) << u << ", " << v;
      }
      if (u < 1.75 || u > 6.25 || std::abs(v) > 0.75) {
        EXPECT_FALSE(g.isBlocked(i, j)) << u << ", " << v;
      }
    }
  // Out of the band (the box's y is [0.5, 1]): nothing.
  OccupancyGrid high = grid(-2, -3, 140, 60);
  ASSERT_TRUE(sweepMovingParts(s, 2, 5, 1.2, 1.8, high).ok);
  EXPECT_EQ(high.blockedCount(), 0u);
}

TEST(MovingOccupancy, AWindowBeforeTheClockStartsBlocksTheRestPoseExactly) {
  Scene s = slidingBox(10);
  OccupancyGrid g = grid(-2, -3, 140, 60);
  const SweepResult r = sweepMovingParts(s, 0, 5, 0.2, 1.8, g);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.chord_m, 0);
  EXPECT_EQ(r.dilation_cells, 0);
  // The rest pose of the cart alone, as the layouts rasterise a scene.
  Scene cart;
  addBox(cart, "Cart", {0, 0.5f, -0.5f}, {1, 1, 0.5f});
  OccupancyGrid expected = grid(-2, -3, 140, 60);
  rasterizeBand(cart, 0.2, 1.8, expected);
  EXPECT_GT(expected.blockedCount(), 0u);
  EXPECT_EQ(g.blocked, expected.blocked);
  // A window that reaches past the start blocks more.
  OccupancyGrid later = grid(-2, -3, 140, 60);
  ASSERT_TRUE(sweepMovingParts(s, 0, 11, 0.2, 1.8, later).ok);
  EXPECT_GT(later.blockedCount(), expected.blockedCount() + 50);
}

/// A chain: a base turning about +y by 0 → π in 4 s (looped), and on it, 2 m out and 1 m up,
/// an arm turning about +z by 0 → π/2: its box x in [0, 1], y and z in [-0.1, 0.1] (local)
/// lifts out of a band [0.5, 1.5] as it turns.
Scene armOnBase() {
  Scene s;
  addBox(s, "Arm", {2, 0.9f, -0.1f}, {3, 1.1f, 0.1f});
  AnimationSet& a = s.animation;
  a.clocks.push_back(clock(4, true));
  const int base = addCurve(a, CurveKind::Orientation, 0, {0, 1}, {0, 1, 0, 0, 0, 1, 0, float(kPi)}, 4);
  const int lift = addCurve(a, CurveKind::Orientation, 0, {0, 1}, {0, 0, 1, 0, 0, 0, 1, float(kPi / 2)}, 4);
  AnimNode b, arm;
  b.name = "Base";
  arm.name = "Arm", arm.parent = 0;
  arm.above.m[12] = 2;
  arm.translation[1] = 1;
  a.nodes = {b, arm};
  a.routes = {{base, AnimField::Rotation, 0}, {lift, AnimField::Rotation, 1}};
  a.object_node = {1};
  return s;
}

/// The scene's moving triangles moved to where they are at t (the delta applied by hand).
Scene posed(const Scene& s, const AnimPose& p) {
  Scene out = s;
  for (std::size_t t = 0; t < s.triangleCount(); ++t) {
    const int node = s.animation.object_node[s.object_ids[t]];
    if (node < 0) continue;
    const Mat4d& d = p.node_delta[std::size_t(node)];
    for (int v = 0; v < 3; ++v) {
      const float* r = &s.positions[9 * t + 3 * v];
      for (int k = 0; k < 3; ++k)
        out.positions[9 * t + 3 * v + k] = float(d.m[k] * r[0] + d.m[4 + k] * r[1] + d.m[8 + k] * r[2] + d.m[12 + k]);
    }
  }
  return out;
}

std::array<double, 3> moved(const Mat4d& d, const double* p) {
  return {d.m[0] * p[0] + d.m[4] * p[1] + d.m[8] * p[2] + d.m[12], d.m[1] * p[0] + d.m[5] * p[1] + d.m[9] * p[2] + d.m[13],
          d.m[2] * p[0] + d.m[6] * p[1] + d.m[10] * p[2] + d.m[14]};
}

// Dense: 20,000 poses of the window, each rasterised without any dilation; every cell they
// block must be blocked by the sweep. And the chord bound as claimed: between two
// consecutive samples of the sweep (32 poses in between), no corner of the arm's rest box
// (hence no point of it) is farther than r from where it was at the sample before.
TEST(MovingOccupancy, AChainOfTurningNodesAgainstADenseSampling) {
  const Scene s = armOnBase();
  std::vector<double> times;
  SweepOptions o;
  o.sample_times = &times;
  OccupancyGrid g = grid(-4, -4, 80, 80);
  const SweepResult r = sweepMovingParts(s, 0.3, 3.7, 0.5, 1.5, g, o);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(times.size(), r.samples);
  OccupancyGrid dense = grid(-4, -4, 80, 80);
  AnimPose p;
  const int n = 20000;
  for (int k = 0; k <= n; ++k) {
    evaluateAt(s.animation, 0.3 + 3.4 * k / n, p);
    rasterizeBand(posed(s, p), 0.5, 1.5, dense);
  }
  std::size_t missed = 0;
  for (std::size_t c = 0; c < dense.blocked.size(); ++c) missed += dense.blocked[c] && !g.blocked[c];
  EXPECT_EQ(missed, 0u);
  EXPECT_GE(g.blockedCount(), dense.blockedCount());
  std::printf("chain: %zu samples, r %.4f m, %d cell(s) of dilation; dense %zu cells, swept %zu (+%.0f %%)\n",
              r.samples, r.chord_m, r.dilation_cells, dense.blockedCount(), g.blockedCount(),
              100.0 * (double(g.blockedCount()) / double(dense.blockedCount()) - 1));
  const double corners[8][3] = {{2, 0.9, -0.1}, {3, 0.9, -0.1}, {2, 1.1, -0.1}, {3, 1.1, -0.1},
                                {2, 0.9, 0.1},  {3, 0.9, 0.1},  {2, 1.1, 0.1},  {3, 1.1, 0.1}};
  double worst = 0, sagitta = 0;
  AnimPose a, b, m;
  for (std::size_t k = 0; k + 1 < times.size(); ++k) {
    evaluateAt(s.animation, times[k], a);
    evaluateAt(s.animation, times[k + 1], b);
    for (int q = 1; q < 32; ++q) {
      evaluateAt(s.animation, times[k] + (times[k + 1] - times[k]) * q / 32, m);
      for (const auto& c : corners) {
        const auto pa = moved(a.node_delta[1], c), pb = moved(b.node_delta[1], c), pm = moved(m.node_delta[1], c);
        worst = std::max(worst, std::hypot(pm[0] - pa[0], pm[1] - pa[1], pm[2] - pa[2]));
        // distance of pm from the chord pa-pb
        const double d[3] = {pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]}, e[3] = {pm[0] - pa[0], pm[1] - pa[1], pm[2] - pa[2]};
        const double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        const double f = dd > 0 ? std::clamp((d[0] * e[0] + d[1] * e[1] + d[2] * e[2]) / dd, 0.0, 1.0) : 0;
        sagitta = std::max(sagitta, std::hypot(e[0] - f * d[0], e[1] - f * d[1], e[2] - f * d[2]));
      }
    }
  }
  std::printf("chain: farthest a point got from its place at the sample before: %.5f m (r %.5f m); "
              "farthest from the chord: %.6f m\n", worst, r.chord_m, sagitta);
  EXPECT_LE(worst, r.chord_m + 1e-9);
  EXPECT_LT(sagitta, 0.1 * r.chord_m);
}

TEST(MovingOccupancy, AHiddenObjectBlocksNothingWhileHidden) {
  Scene s = slidingBox();
  AnimationSet& a = s.animation;
  // Shown (choice 0) until t = 5, then hidden (choice -1: none).
  const int blink = addCurve(a, CurveKind::Integer, 0, {0, 0.5f}, {0, -1}, 1);
  AnimSwitch sw;
  sw.rest_choice = 0, sw.members = {{0, 1}}, sw.name = "Show";
  a.switches.push_back(sw);
  a.routes.push_back({blink, AnimField::WhichChoice, 0});
  ASSERT_TRUE(animationProblems(a, s.objects.size(), s.materials.size()).empty());
  OccupancyGrid hidden = grid(-2, -3, 140, 60);
  ASSERT_TRUE(sweepMovingParts(s, 6, 9, 0.2, 1.8, hidden).ok);
  EXPECT_EQ(hidden.blockedCount(), 0u);
  OccupancyGrid g = grid(-2, -3, 140, 60);
  ASSERT_TRUE(sweepMovingParts(s, 0, 9, 0.2, 1.8, g).ok);
  EXPECT_TRUE(g.isBlocked(g.cellU(3.5), g.cellV(0)));
  EXPECT_TRUE(g.isBlocked(g.cellU(5.5), g.cellV(0)));   // [5, 6] just before it hides
  EXPECT_FALSE(g.isBlocked(g.cellU(6.5), g.cellV(0)));  // where it would be after
}

TEST(MovingOccupancy, TooMuchWorkIsRefusedWithItsNumbersAndTheGridUntouched) {
  const Scene s = swingingBox();
  OccupancyGrid g = grid(-5, -5, 100, 100);
  SweepOptions o;
  o.max_work = 100;
  const SweepResult r = sweepMovingParts(s, 0, 4, 0.2, 1.8, g, o);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find(std::to_string(r.samples) + " samples x 12 moving triangles"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("limit of 100"), std::string::npos) << r.message;
  EXPECT_EQ(g.blockedCount(), 0u);
  // A loop of 1 ms over a window of a day: refused on the count of breakpoints, before any.
  Scene fast = slidingBox();
  fast.animation.clocks[0] = clock(0.001, true);
  const SweepResult b = sweepMovingParts(fast, 0, 86400, 0.2, 1.8, g);
  EXPECT_FALSE(b.ok);
  EXPECT_NE(b.message.find("breakpoints"), std::string::npos) << b.message;
  EXPECT_NE(b.message.find("limit of 200000"), std::string::npos) << b.message;
  // Bad arguments name what is wrong.
  EXPECT_NE(sweepMovingParts(s, 4, 0, 0.2, 1.8, g).message.find("time window"), std::string::npos);
  EXPECT_NE(sweepMovingParts(s, 0, 4, 1.8, 0.2, g).message.find("height band"), std::string::npos);
  OccupancyGrid unsized;
  EXPECT_NE(sweepMovingParts(s, 0, 4, 0.2, 1.8, unsized).message.find("not sized"), std::string::npos);
  EXPECT_EQ(g.blockedCount(), 0u);
}

TEST(MovingOccupancy, NoAllocationPerSample) {
  const Scene s = armOnBase();
  long counts[2];
  std::size_t samples[2];
  int k = 0;
  for (double chord : {0.2, 0.01}) {
    OccupancyGrid g = grid(-4, -4, 80, 80);
    SweepOptions o;
    o.chord_m = chord;
    g_allocations = 0;
    g_count = true;
    const SweepResult r = sweepMovingParts(s, 0.3, 3.7, 0.5, 1.5, g, o);
    g_count = false;
    ASSERT_TRUE(r.ok);
    counts[k] = g_allocations.load(), samples[k] = r.samples, ++k;
  }
  EXPECT_GT(samples[1], 8 * samples[0]);
  EXPECT_EQ(counts[0], counts[1]) << samples[0] << " and " << samples[1] << " samples";
}

}  // namespace
}  // namespace tourgen
