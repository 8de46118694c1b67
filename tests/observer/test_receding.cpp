// The receding-horizon camera (issue 19): with the real walk as its prediction and the whole
// tour as its window it is never occluded where the full planner finds a path; whatever the
// guide does, no move breaks v_max and the camera is never in an obstacle (exact audit).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "observer/random_instances.h"
#include "observer/small_instances.h"
#include "tourgen/guide/perturb.h"
#include "tourgen/layout/audit.h"
#include "tourgen/observer/receding.h"

namespace tourgen {
namespace {

using test::randomInstance;
using test::smallParams;

/// Every executed move within v_max and the camera's disk clear, by CGAL's exact predicates
/// (layout/audit.h), not the planner's checks.
void expectSafe(const OccupancyGrid& g, const CameraPlan& plan, const ObserverParams& p) {
  const ObstacleAudit audit(g);
  for (std::size_t k = 0; k < plan.steps.size(); ++k) {
    const CameraStep& s = plan.steps[k];
    EXPECT_TRUE(audit.diskClear(s.u_m, s.v_m, p.camera_radius_m)) << "step " << k << " in an obstacle";
    if (k > 0) {
      const CameraStep& q = plan.steps[k - 1];
      EXPECT_LE(std::hypot(s.u_m - q.u_m, s.v_m - q.v_m), p.v_max_mps * p.dt_s) << "step " << k << " breaks v_max";
    }
  }
}

TEST(Receding, WithTheRealWalkAsPredictionAndTheWholeTourAsWindowItIsNeverOccludedWhereAPathExists) {
  std::mt19937 rng(20261217);
  int compared = 0;
  for (int trial = 0; trial < 40 && compared < 12; ++trial) {
    OccupancyGrid g;
    std::vector<TargetState> walk;
    if (!randomInstance(rng, 60, 120, g, walk)) continue;
    const ObserverParams p = smallParams();
    const SightIndex sight(g, p.camera_radius_m);
    const CameraPlan full = planBestFirst(sight, walk, p, {});
    if (!full.found) continue;
    ++compared;
    KnownWalkPredictor perfect(walk);
    RecedingParams rp;
    rp.window = 0;
    RecedingStats st;
    const CameraPlan r = planReceding(sight, walk, p, {}, rp, perfect, &st);
    ASSERT_TRUE(r.found);
    ASSERT_EQ(r.steps.size(), walk.size());
    EXPECT_EQ(st.occluded_steps, 0) << "trial " << trial;
    EXPECT_EQ(st.fallback_steps, 0) << "trial " << trial;
    EXPECT_GT(st.reused_steps, 0) << "the perfect prediction keeps the first path";
    expectSafe(g, r, p);
    // The exact audit of the whole plan agrees: every step legal, no speed violation.
    CameraPlan audited = r;
    auditCameraPlan(g, walk, p, audited);
    EXPECT_EQ(audited.occluded_steps, 0);
    EXPECT_EQ(audited.vmax_violations, 0);
  }
  EXPECT_GE(compared, 8);
}

TEST(Receding, WhateverTheGuideDoesNoMoveBreaksVmaxOrEntersAnObstacle) {
  // Guides the predictor cannot foresee: the planned walk re-timed with large seeded speed
  // changes and pauses, and a guide that jumps about at random (no walk at all).
  std::mt19937 rng(7);
  int runs = 0, occluded = 0, fallbacks = 0;
  for (int trial = 0; trial < 30 && runs < 10; ++trial) {
    OccupancyGrid g;
    std::vector<TargetState> walk;
    if (!randomInstance(rng, 60, 150, g, walk)) continue;
    ++runs;
    const ObserverParams p = smallParams();
    const SightIndex sight(g, p.camera_radius_m);
    GuidePlan plan;
    for (std::size_t k = 0; k < walk.size(); ++k)
      plan.samples.push_back({k * p.dt_s, walk[k].u_m, walk[k].v_m, walk[k].heading_rad, 1.2});
    GuidePerturbation q;
    q.seed = static_cast<uint32_t>(trial + 1), q.speed_change = 0.8, q.change_every_s = 1, q.pauses = 3, q.pause_s = 1;
    const GuidePlan shaken = perturbWalk(plan, q, p.dt_s);
    std::vector<TargetState> actual;
    for (const GuideSample& s : shaken.samples) actual.push_back({s.u_m, s.v_m, s.heading_rad});
    std::vector<TargetState> jumping = walk;  // teleports: nothing a predictor could follow
    std::uniform_real_distribution<double> P(0.5, 5.5), H(-M_PI, M_PI);
    for (std::size_t k = 5; k < jumping.size(); k += 7) jumping[k] = {P(rng), P(rng), H(rng)};
    for (const std::vector<TargetState>* guide : {&actual, &jumping})
      for (int window : {1, 5, 20}) {
        SCOPED_TRACE(window);
        ConstantTurnPredictor predictor;
        RecedingParams rp;
        rp.window = window;
        RecedingStats st;
        const CameraPlan r = planReceding(sight, *guide, p, {}, rp, predictor, &st);
        if (!r.found) continue;  // no legal start at all
        ASSERT_EQ(r.steps.size(), guide->size());
        expectSafe(g, r, p);
        EXPECT_EQ(st.step_us.size(), guide->size() - 1);
        occluded += st.occluded_steps, fallbacks += st.fallback_steps;
      }
  }
  EXPECT_GE(runs, 5);
  // The guides did lose the camera (so the safety held where it was tested hardest).
  EXPECT_GT(occluded, 0);
  EXPECT_GT(fallbacks, 0);
  std::printf("%d runs: %d occluded steps, %d steps without a legal window start\n", 6 * runs, occluded, fallbacks);
}

TEST(Receding, AWindowedCameraFollowsAPredictableGuideInAnOpenRoom) {
  // An open room, a guide walking a straight line at constant speed: constant-turn
  // prediction is exact, so the 5-step window never loses it.
  const OccupancyGrid g = test::room(120, 60);
  std::vector<TargetState> walk;
  for (int k = 0; k < 60; ++k) walk.push_back({3.0 + 0.1 * k, 3.0, 0.0});
  const ObserverParams p = smallParams();
  const SightIndex sight(g, p.camera_radius_m);
  ConstantTurnPredictor predictor;
  RecedingStats st;
  const CameraPlan r = planReceding(sight, walk, p, {}, RecedingParams{}, predictor, &st);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(st.occluded_steps, 0);
  expectSafe(g, r, p);
  EXPECT_EQ(st.window_used.front(), 5);
}

TEST(Receding, ConstantTurnPredictionKeepsTheArc) {
  ConstantTurnPredictor predictor;
  std::vector<TargetState> seen = {{0, 0, 0}, {0.1, 0, 0}};
  std::vector<TargetState> out;
  predictor.predict(seen, 3, 0.1, out);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_NEAR(out[2].u_m, 0.4, 1e-12);
  EXPECT_NEAR(out[2].v_m, 0.0, 1e-12);
  // Turning 0.1 rad per step at 0.1 m per step: a circle of radius 1 m.
  seen = {{1, 0, M_PI / 2 - 0.1}, {1, 0, M_PI / 2}};
  seen[0] = {std::cos(-0.1), std::sin(-0.1), M_PI / 2 - 0.1};
  seen[1] = {1, 0, M_PI / 2};
  predictor.predict(seen, 10, 0.1, out);
  for (const TargetState& s : out) EXPECT_NEAR(std::hypot(s.u_m, s.v_m), 1.0, 2e-3);
  predictor.predict({{2, 3, 1}}, 2, 0.1, out);  // one state seen: standing still
  EXPECT_EQ(out[1].u_m, 2);
  EXPECT_EQ(out[1].v_m, 3);
}

TEST(Receding, APerturbedWalkKeepsThePathAndIsSeeded) {
  GuidePlan plan;
  for (int k = 0; k <= 100; ++k) plan.samples.push_back({0.1 * k, 0.05 * k, 1.0, 0.0, 0.5});
  plan.arrival_s = {5.0}, plan.departure_s = {6.0};
  GuidePerturbation q;
  q.seed = 3, q.speed_change = 0.4, q.pauses = 2, q.pause_s = 1.5;
  const GuidePlan a = perturbWalk(plan, q, 0.1), b = perturbWalk(plan, q, 0.1);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t k = 0; k < a.samples.size(); ++k) EXPECT_EQ(a.samples[k].u_m, b.samples[k].u_m);
  // The same path: every sample on the planned line, in order, ending at its end.
  for (std::size_t k = 1; k < a.samples.size(); ++k) {
    EXPECT_NEAR(a.samples[k].v_m, 1.0, 1e-12);
    EXPECT_GE(a.samples[k].u_m, a.samples[k - 1].u_m - 1e-12);
  }
  EXPECT_NEAR(a.samples.back().u_m, 5.0, 1e-9);
  // Two pauses of 1.5 s: at least 3 s of standing still; times differ from the plan's.
  int still = 0;
  for (std::size_t k = 1; k < a.samples.size(); ++k) still += a.samples[k].u_m == a.samples[k - 1].u_m;
  EXPECT_GE(still, 28);
  EXPECT_NE(a.samples.size(), plan.samples.size());
  EXPECT_GT(a.arrival_s[0], 0);
  q.seed = 4;
  const GuidePlan c = perturbWalk(plan, q, 0.1);
  EXPECT_NE(c.samples.size() == a.samples.size() && c.samples[40].u_m == a.samples[40].u_m, true);
}

}  // namespace
}  // namespace tourgen
