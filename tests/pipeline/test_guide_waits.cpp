// The guide's waits for world.movers (guide_waits.h) and the re-timing that honours them
// (guide.h retimeGuide), on an open floor with a guide walking along +x.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tourgen/pipeline/guide_waits.h"
#include "tourgen/pipeline/movers.h"

namespace tourgen {
namespace {

/// An open 30 m x 12 m floor, map u in [-5, 25], v in [-6, 6], walls one cell thick.
OccupancyGrid openFloor() {
  OccupancyGrid g;
  g.origin_u_m = -5, g.origin_v_m = -6, g.cell_m = 0.1, g.width = 300, g.height = 120;
  g.blocked.assign(static_cast<std::size_t>(g.width) * g.height, 0);
  for (int i = 0; i < g.width; ++i) g.blocked[i] = g.blocked[static_cast<std::size_t>(g.height - 1) * g.width + i] = 1;
  for (int j = 0; j < g.height; ++j) g.blocked[static_cast<std::size_t>(j) * g.width] = g.blocked[static_cast<std::size_t>(j) * g.width + g.width - 1] = 1;
  return g;
}

/// From (0, 0) along +x to a stop at (20, 0) (map and world: z = -v = 0).
GuidePlan straightWalk(const GuideParams& gp) {
  const std::vector<GuideStop> stops{{20, 0, 1, std::nullopt, "end"}};
  GuidePlan plan = planGuide(openFloor(), gp, 0, 0, 0, stops);
  EXPECT_EQ(plan.status, GuideStatus::Ok);
  return plan;
}

/// A cylinder of radius 0.4 m crossing the guide's line at x = 10 from z = -5 to z = 5 at
/// `speed` m/s, leaving at `start_s` (world time).
MoverSpec crossingCart(double start_s, double speed = 1) {
  MoverSpec m;
  m.label = "Cart";
  m.shape = MoverSpec::Shape::Cylinder;
  m.size_m[0] = 0.4, m.size_m[1] = 1.0, m.size_m[2] = 0;
  m.path_xz_m = {{10, -5}, {10, 5}};
  m.speed_mps = speed, m.start_s = start_s;
  return m;
}

/// The test's own look at the closest the guide's centre came to the cart's axis, minus both
/// radii, over its samples (the cart's centre is z = -5 + speed (t - start) on x = 10 while moving).
double sampledClearance(const GuidePlan& plan, const MoverSpec& cart, double guide_r) {
  double least = 1e9;
  for (const GuideSample& s : plan.samples) {
    const double z = -5 + cart.speed_mps * std::clamp(s.t_s - cart.start_s, 0.0, 10.0 / cart.speed_mps);
    least = std::min(least, std::hypot(s.u_m - 10, -s.v_m - z) - cart.size_m[0] - guide_r);
  }
  return least;
}

/// The last time the planned walk is at or before x = 10 (where the cart crosses).
double crossingTime(const GuidePlan& plan) {
  double t = 0;
  for (const GuideSample& s : plan.samples)
    if (s.u_m <= 10) t = s.t_s;
  return t;
}

std::vector<TimedPoint> timed(const GuidePlan& plan) {
  std::vector<TimedPoint> out;
  for (const GuideSample& s : plan.samples) out.push_back({s.t_s, s.u_m, -s.v_m});
  return out;
}

TEST(GuideWaits, RetimingWithoutWaitsGivesThePlannedTimingAndArcLengths) {
  GuideParams gp;
  GuidePlan plan = straightWalk(gp);
  const GuidePlan again = [&] {
    GuidePlan p = plan;
    retimeGuide(p, gp);
    return p;
  }();
  ASSERT_EQ(again.samples.size(), plan.samples.size());
  for (std::size_t k = 0; k < plan.samples.size(); ++k) {
    EXPECT_EQ(again.samples[k].u_m, plan.samples[k].u_m);
    EXPECT_EQ(again.samples[k].t_s, plan.samples[k].t_s);
  }
  // Arc length walked: 0 at the start, the path's length at the end, never decreasing.
  ASSERT_EQ(plan.sample_path_s_m.size(), plan.samples.size());
  EXPECT_EQ(plan.sample_path_s_m.front(), 0);
  EXPECT_NEAR(plan.sample_path_s_m.back(), plan.length_m, 1e-9);
  for (std::size_t k = 1; k < plan.samples.size(); ++k) {
    EXPECT_GE(plan.sample_path_s_m[k], plan.sample_path_s_m[k - 1]);
    EXPECT_NEAR(plan.sample_path_s_m[k], plan.samples[k].u_m, 1e-6) << "a straight walk along +x from 0";
  }
}

TEST(GuideWaits, AWaitHoldsTheGuideAtRestThereWithinTheAccelerationLimit) {
  GuideParams gp;
  GuidePlan plan = straightWalk(gp);
  const double before = plan.duration_s;
  plan.waits.push_back({7.5, 3.0, "x"});
  retimeGuide(plan, gp);
  ASSERT_EQ(plan.status, GuideStatus::Ok);
  const GuideWait& w = plan.waits[0];
  EXPECT_NEAR(w.u_m, 7.5, 1e-9);
  EXPECT_NEAR(w.v_m, 0, 1e-9);
  // Longer by the wait and the time to slow down and speed up again.
  EXPECT_GT(plan.duration_s, before + 3.0);
  std::size_t at_rest = 0;
  for (std::size_t k = 0; k < plan.samples.size(); ++k) {
    const GuideSample& s = plan.samples[k];
    if (s.t_s >= w.t_s - 1e-9 && s.t_s <= w.t_s + 3.0 + 1e-9) {
      EXPECT_NEAR(s.u_m, 7.5, 1e-9) << s.t_s;
      EXPECT_EQ(s.speed_mps, 0) << s.t_s;
      ++at_rest;
    }
    if (k > 0) {
      EXPECT_LE(std::fabs(s.speed_mps - plan.samples[k - 1].speed_mps), gp.acceleration_mps2 * gp.time_step_s + 1e-6);
    }
  }
  EXPECT_GE(at_rest, 30u);
  // A wait at the path's very end holds there, after the stop.
  GuidePlan end = straightWalk(gp);
  end.waits.push_back({1e6, 2.0, "y"});
  retimeGuide(end, gp);
  EXPECT_NEAR(end.duration_s, before + 2.0, gp.time_step_s + 1e-9);
  EXPECT_NEAR(end.waits[0].u_m, 20, 1e-9);
}

TEST(GuideWaits, TheGuideWaitsForACartCrossingItsWayAndPassesBehindIt) {
  GuideParams gp;
  const GuidePlan planned = straightWalk(gp);
  // Time a slow cart (0.5 m/s) to be on the guide's line when the guide gets there.
  const double t_cross = crossingTime(planned);
  const std::vector<MoverSpec> movers{crossingCart(t_cross - 10, 0.5)};
  const WaitParams wp;
  ASSERT_TRUE(firstMoverConflict(planned, movers, 0, gp.radius_m, wp).any) << "the test must make them meet";
  ASSERT_LT(sampledClearance(planned, movers[0], gp.radius_m), 0);

  GuidePlan walk = planned;
  const WaitOutcome out = planMoverWaits(walk, gp, movers, 0, wp);
  ASSERT_TRUE(out.ok) << out.message;
  ASSERT_GE(walk.waits.size(), 1u);
  const GuideWait& w = walk.waits[0];
  EXPECT_EQ(w.reason, "Cart");
  EXPECT_LT(w.u_m, 10 - movers[0].size_m[0] - gp.radius_m) << "it waits before the cart's lane";
  EXPECT_GT(w.u_m, 10 - movers[0].size_m[0] - gp.radius_m - 3) << "and not far before it";
  EXPECT_GT(w.duration_s, 0);
  // The path is the planned one; only the clock changed.
  EXPECT_EQ(walk.pieces.size(), planned.pieces.size());
  EXPECT_GT(walk.duration_s, planned.duration_s);
  // Clear of the cart: by the test's own look at every sample, and by closestApproach between
  // samples (its bound below what it reports included).
  EXPECT_GE(sampledClearance(walk, movers[0], gp.radius_m), wp.margin_m);
  const MoverApproach a = closestApproach(movers[0], timed(walk), gp.radius_m);
  EXPECT_GE(a.clearance_m - a.within_m, wp.margin_m - 2 * wp.check_step_m) << a.t_s;
  EXPECT_FALSE(firstMoverConflict(walk, movers, 0, gp.radius_m, wp).any);
}

TEST(GuideWaits, WorldTimeIsTourTimePlusTheOffset) {
  GuideParams gp;
  const GuidePlan planned = straightWalk(gp);
  const double t_cross = crossingTime(planned);
  // The same meeting, with the cart's start given in world time 100 s later.
  const std::vector<MoverSpec> movers{crossingCart(100 + t_cross - 5)};
  EXPECT_TRUE(firstMoverConflict(planned, movers, 100, gp.radius_m, WaitParams{}).any);
  EXPECT_FALSE(firstMoverConflict(planned, movers, 0, gp.radius_m, WaitParams{}).any) << "it has not left yet at tour time 0..";
}

TEST(GuideWaits, AMoverParkedOnThePathCannotBeWaitedForAndIsSaidWhereAndWhen) {
  GuideParams gp;
  GuidePlan walk = straightWalk(gp);
  MoverSpec m = crossingCart(0);
  m.label = "Forklift";
  m.path_xz_m = {{10, -5}, {10, 0}};  // once, it stops on the guide's line and stays
  const GuidePlan before = walk;
  const WaitOutcome out = planMoverWaits(walk, gp, {m}, 0, WaitParams{});
  ASSERT_FALSE(out.ok);
  EXPECT_NE(out.message.find("the guide cannot keep clear of mover Forklift: at t = "), std::string::npos) << out.message;
  EXPECT_NE(out.message.find("move the mover's path or start, or the stops"), std::string::npos) << out.message;
  EXPECT_EQ(out.conflict.mover, 0);
  EXPECT_NEAR(out.conflict.z_m, 0, 1e-9);
  EXPECT_LT(out.conflict.x_m, 10);
  EXPECT_EQ(walk.samples.size(), before.samples.size()) << "the walk is left as it was";
  EXPECT_TRUE(walk.waits.empty());
}

TEST(GuideWaits, AMoverComingHeadOnAlongThePathHasNoPlaceToBeWaitedFor) {
  GuideParams gp;
  GuidePlan walk = straightWalk(gp);
  MoverSpec m = crossingCart(0);
  m.label = "Tug";
  m.path_xz_m = {{24, 0}, {-4, 0}};  // along the guide's line the other way
  const WaitOutcome out = planMoverWaits(walk, gp, {m}, 0, WaitParams{});
  EXPECT_FALSE(out.ok);
  EXPECT_NE(out.message.find("mover Tug"), std::string::npos) << out.message;
}

TEST(GuideWaits, AWaitCanBeExactlyTheLongestAllowedAndNoLonger) {
  GuideParams gp;
  const GuidePlan planned = straightWalk(gp);
  // The cart stands in the guide's lane from t = 0 until it leaves at `start` and crosses.
  MoverSpec m = crossingCart(0);
  m.path_xz_m = {{10, 0}, {10, 5}};
  m.start_s = 20;
  GuidePlan walk = planned;
  WaitParams wp;
  wp.max_back_m = gp.radius_m + wp.margin_m;  // one place to wait: the first the search tries
  const WaitOutcome roomy = planMoverWaits(walk, gp, {m}, 0, wp);
  ASSERT_TRUE(roomy.ok) << roomy.message;
  ASSERT_EQ(walk.waits.size(), 1u);
  const double needed = walk.waits[0].duration_s;
  EXPECT_GT(needed, 0);
  // The longest allowed wait at exactly what it needed is enough; a step less is not.
  wp.max_wait_s = needed;
  GuidePlan exact = planned;
  EXPECT_TRUE(planMoverWaits(exact, gp, {m}, 0, wp).ok);
  wp.max_wait_s = needed - gp.time_step_s;
  GuidePlan short_of = planned;
  const WaitOutcome out = planMoverWaits(short_of, gp, {m}, 0, wp);
  EXPECT_FALSE(out.ok);
}

TEST(GuideWaits, TheSearchsWorkIsBoundedAndAnInputOverTheBoundIsSaidNotPlanned) {
  GuideParams gp;
  const GuidePlan planned = straightWalk(gp);
  const double t_cross = crossingTime(planned);
  const std::vector<MoverSpec> movers{crossingCart(t_cross - 10, 0.5)};
  // The first scan alone evaluates a path point of the cart per sample (more than 100): a bound below it
  // stops the search with the numbers, the walk as it was.
  WaitParams wp;
  wp.max_work = 100;
  GuidePlan walk = planned;
  const WaitOutcome out = planMoverWaits(walk, gp, movers, 0, wp);
  EXPECT_FALSE(out.ok);
  EXPECT_TRUE(out.too_much_work);
  EXPECT_NE(out.message.find("1 movers, 2 path points) takes more than 100 path-point evaluations"), std::string::npos)
      << out.message;
  EXPECT_TRUE(walk.waits.empty());
  EXPECT_EQ(walk.samples.size(), planned.samples.size());
  // With room, the same search is planned.
  wp.max_work = 1e9;
  walk = planned;
  EXPECT_TRUE(planMoverWaits(walk, gp, movers, 0, wp).ok);
}

}  // namespace
}  // namespace tourgen
