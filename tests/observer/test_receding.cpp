// The receding-horizon camera (issue 19): with the real walk as its prediction and the whole
// tour as its window it is never occluded where the full planner finds a path; whatever the
// guide does and whatever boxes appear, no move breaks v_max and the camera is never in an
// obstacle but while it leaves a box that appeared over it (exact audit; issue 31).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "layout/synthetic.h"
#include "observer/random_instances.h"
#include "observer/height_hall.h"
#include "observer/small_instances.h"
#include "tourgen/base/limits.h"
#include "tourgen/guide/perturb.h"
#include "tourgen/layout/audit.h"
#include "tourgen/layout/height_columns.h"
#include "tourgen/observer/receding.h"
#include "tourgen/observer/speed_limit.h"

namespace tourgen {
namespace {

using test::randomInstance;
using test::smallParams;

/// The camera's disk clear of `g`: by CGAL's exact predicates (layout/audit.h), not the
/// planner's checks, and its centre in a free cell. (ObstacleAudit::diskClear alone calls a
/// disk clear that lies wholly inside an obstacle standing in a room: it tests the edges,
/// and its inside test stops at the room's free pocket.)
bool diskClear(const ObstacleAudit& audit, const OccupancyGrid& g, double u, double v, double r) {
  const int i = g.cellU(u), j = g.cellV(v);
  return g.inside(i, j) && !g.isBlocked(i, j) && audit.diskClear(u, v, r);
}

/// Every executed move within v_max and the camera's disk clear (diskClear above).
void expectSafe(const OccupancyGrid& g, const CameraPlan& plan, const ObserverParams& p) {
  const ObstacleAudit audit(g);
  for (std::size_t k = 0; k < plan.steps.size(); ++k) {
    const CameraStep& s = plan.steps[k];
    EXPECT_TRUE(diskClear(audit, g, s.u_m, s.v_m, p.camera_radius_m)) << "step " << k << " in an obstacle";
    if (k > 0) {
      const CameraStep& q = plan.steps[k - 1];
      EXPECT_TRUE(moveWithinLimit(s.u_m - q.u_m, s.v_m - q.v_m, stepLimit_m(p.v_max_mps, p.dt_s)))
          << "step " << k << " breaks v_max: " << std::hypot(s.u_m - q.u_m, s.v_m - q.v_m) << " m";
    }
  }
}

/// A copy of `g` with the cells [i0, i1] x [j0, j1] blocked (clamped inside the wall).
OccupancyGrid withBox(const OccupancyGrid& g, int i0, int j0, int i1, int j1) {
  OccupancyGrid out = g;
  test::block(out, std::max(i0, 1), std::max(j0, 1), std::min(i1, g.width - 2), std::min(j1, g.height - 2));
  return out;
}

/// The guarantee of receding.h on a world where `after` appears at step `from`, checked
/// exactly (layout/audit.h), not by the camera's own tests: every move within the one v_max
/// predicate; every step's disk clear in the layout in force, except a run of escaping steps
/// that begins at `from` and goes straight out at full speed (each move v_max · dt, the last
/// no longer), through the box only (clear in `before` at every 1/8 cell), for ⌈d / (v_max · dt)⌉
/// steps; or the plan stopped at `from` (NoPath, caught). Returns the escaping steps (-1: caught).
int expectSafeAcrossTheChange(const OccupancyGrid& before, const OccupancyGrid& after, int from, const CameraPlan& plan,
                              const RecedingStats& st, const ObserverParams& p, std::size_t steps) {
  if (!plan.found) {
    EXPECT_EQ(plan.status, CameraStatus::NoPath);
    EXPECT_EQ(plan.fail_step, from);
    EXPECT_EQ(st.caught_step, from) << "the only way the camera stops: shut in by the box";
    return -1;
  }
  EXPECT_EQ(st.caught_step, -1);
  EXPECT_EQ(plan.steps.size(), steps);
  EXPECT_EQ(st.escaping.size(), plan.steps.size());
  const ObstacleAudit audit_before(before), audit_after(after);
  const double step_m = p.v_max_mps * p.dt_s, limit_m = stepLimit_m(p.v_max_mps, p.dt_s);
  int escaping = 0;
  for (std::size_t k = 0; k < plan.steps.size() && k < st.escaping.size(); ++k) {
    const CameraStep& s = plan.steps[k];
    if (k > 0) {
      EXPECT_TRUE(moveWithinLimit(s.u_m - plan.steps[k - 1].u_m, s.v_m - plan.steps[k - 1].v_m, limit_m))
          << "step " << k << " breaks v_max";
    }
    const bool in_force_after = static_cast<int>(k) >= from;
    const bool clear = in_force_after ? diskClear(audit_after, after, s.u_m, s.v_m, p.camera_radius_m)
                                      : diskClear(audit_before, before, s.u_m, s.v_m, p.camera_radius_m);
    if (!st.escaping[k]) {
      EXPECT_TRUE(clear) << "step " << k << " in an obstacle and not leaving one";
      continue;
    }
    ++escaping;
    EXPECT_TRUE(static_cast<int>(k) == from || (k > 0 && st.escaping[k - 1])) << "an escape begins where the box appears";
    if (static_cast<int>(k) == from) {
      EXPECT_FALSE(clear) << "step " << k << ": an escape begins in the box";
      EXPECT_FALSE(s.legal) << "a step in the box counts as occluded";
    }
  }
  EXPECT_EQ(escaping, st.escape_steps);
  if (escaping > 0 && static_cast<std::size_t>(from + escaping) < plan.steps.size()) {
    const CameraStep &a = plan.steps[static_cast<std::size_t>(from)], &b = plan.steps[static_cast<std::size_t>(from + escaping)];
    const double d = std::hypot(b.u_m - a.u_m, b.v_m - a.v_m);
    EXPECT_EQ(escaping, static_cast<int>(std::ceil(d / step_m - 1e-9))) << "straight out at full speed";
    for (int m = 1; m <= escaping; ++m) {
      const CameraStep &q = plan.steps[static_cast<std::size_t>(from + m - 1)], &s = plan.steps[static_cast<std::size_t>(from + m)];
      const double moved = std::hypot(s.u_m - q.u_m, s.v_m - q.v_m);
      if (m < escaping) {
        EXPECT_NEAR(moved, step_m, 1e-12) << "escape move " << m << " not at v_max";
      } else {
        EXPECT_LE(moved, step_m + 1e-12);
      }
    }
    const double ds_m = before.cell_m / 8;  // receding.h: sampled 1/8 cell apart
    for (int n = 0; n * ds_m < d; ++n)
      EXPECT_TRUE(diskClear(audit_before, before, a.u_m + (b.u_m - a.u_m) * n * ds_m / d,
                            a.v_m + (b.v_m - a.v_m) * n * ds_m / d, p.camera_radius_m))
          << "the way out crosses an obstacle that was there before, " << n * ds_m << " m out";
  }
  return escaping;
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

TEST(Receding, WhateverTheGuideDoesAndWhateverAppearsNoMoveBreaksVmaxOrEntersAnObstacle) {
  // Guides the predictor cannot foresee: the planned walk re-timed with large seeded speed
  // changes and pauses, and a guide that jumps about at random (no walk at all); each on the
  // fixed world and on worlds where a box appears a third of the way in: over the camera
  // (centred on it, and the one cell under its centre: the smallest box that catches it),
  // and just out of its reach (the box's near side v_max · dt + its radius ahead of it, where
  // a full-speed move would touch it).
  std::mt19937 rng(7);
  int runs = 0, occluded = 0, fallbacks = 0, escapes = 0, caught = 0, changed_runs = 0;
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
        EXPECT_EQ(st.escape_steps, 0) << "nothing appeared";
        occluded += st.occluded_steps, fallbacks += st.fallback_steps;
        // The world changes at step K: the camera there is where this run put it (it is the
        // same run up to K − 1: the box is not seen before it appears).
        const int K = static_cast<int>(guide->size()) / 3;
        const CameraStep& at = r.steps[static_cast<std::size_t>(K)];
        const int ci = g.cellU(at.u_m), cj = g.cellV(at.v_m);
        const double reach_m = p.v_max_mps * p.dt_s + p.camera_radius_m;
        const double ahead_u = std::cos(at.alpha_rad), ahead_v = std::sin(at.alpha_rad);  // any direction will do
        const int bi = g.cellU(at.u_m + reach_m * ahead_u + 0.5 * g.cell_m * ahead_u);
        const int bj = g.cellV(at.v_m + reach_m * ahead_v + 0.5 * g.cell_m * ahead_v);
        const OccupancyGrid boxes[] = {withBox(g, ci - 3, cj - 3, ci + 3, cj + 3), withBox(g, ci, cj, ci, cj),
                                       withBox(g, bi - 1, bj - 1, bi + 1, bj + 1)};
        for (const OccupancyGrid& after : boxes) {
          SCOPED_TRACE(&after == &boxes[0] ? "a box centred on the camera" : &after == &boxes[1] ? "the cell under the camera"
                                                                                               : "a box just out of reach");
          const SightIndex sight_after(after, p.camera_radius_m);
          ConstantTurnPredictor again;
          RecedingStats sc;
          const CameraPlan c = planReceding({{0, &sight}, {K, &sight_after}}, *guide, p, {}, rp, again, &sc);
          ++changed_runs;
          for (int k = 0; k < K && c.found; ++k) {  // the same camera until the box appears
            EXPECT_EQ(c.steps[static_cast<std::size_t>(k)].u_m, r.steps[static_cast<std::size_t>(k)].u_m);
            EXPECT_EQ(c.steps[static_cast<std::size_t>(k)].v_m, r.steps[static_cast<std::size_t>(k)].v_m);
          }
          const int n = expectSafeAcrossTheChange(g, after, K, c, sc, p, guide->size());
          if (n < 0) ++caught;
          else escapes += n > 0;
        }
      }
  }
  EXPECT_GE(runs, 5);
  // The guides did lose the camera, and boxes did catch it (so the safety held where it was
  // tested hardest).
  EXPECT_GT(occluded, 0);
  EXPECT_GT(fallbacks, 0);
  EXPECT_GT(escapes, changed_runs / 3) << "the boxes over the camera caught it";
  std::printf("%d runs: %d occluded steps, %d steps without a legal window start; %d runs on a changing world: %d "
              "escapes, %d shut in\n",
              6 * runs, occluded, fallbacks, changed_runs, escapes, caught);
}

TEST(Receding, ABoxThatAppearsOverTheCameraIsLeftAtVmaxOrTheCameraStopsWhereItIsShutIn) {
  // An open room, a predictable guide; at step 20 a box appears over the camera: one of
  // 0.7 m centred on it, and the one cell under its centre. It leaves at v_max, straight,
  // through the box only, and follows the guide again.
  const OccupancyGrid g = test::room(120, 60);
  std::vector<TargetState> walk;
  for (int k = 0; k < 60; ++k) walk.push_back({3.0 + 0.05 * k, 3.0, 0.0});
  const ObserverParams p = smallParams();
  const SightIndex sight(g, p.camera_radius_m);
  ConstantTurnPredictor predictor;
  const CameraPlan r = planReceding(sight, walk, p, {}, RecedingParams{}, predictor);
  ASSERT_TRUE(r.found);
  const int K = 20;
  const CameraStep at = r.steps[K];
  const int ci = g.cellU(at.u_m), cj = g.cellV(at.v_m);
  for (const OccupancyGrid& after : {withBox(g, ci - 3, cj - 3, ci + 3, cj + 3), withBox(g, ci, cj, ci, cj)}) {
    const SightIndex sight_after(after, p.camera_radius_m);
    ConstantTurnPredictor again;
    RecedingStats st;
    const CameraPlan c = planReceding({{0, &sight}, {K, &sight_after}}, walk, p, {}, RecedingParams{}, again, &st);
    ASSERT_TRUE(c.found) << c.message;
    EXPECT_EQ(c.steps[K].u_m, at.u_m);  // where the box caught it
    const int n = expectSafeAcrossTheChange(g, after, K, c, st, p, walk.size());
    EXPECT_GE(n, 1);
    EXPECT_LE(n, 3) << "0.35 m + its radius out of the box at 0.2 m a step";
    // Out of the box it sees the guide again (an open room).
    EXPECT_TRUE(c.steps[static_cast<std::size_t>(K + n)].legal);
    EXPECT_LT(st.occluded_steps, n + 5);
  }
  // Shut in: a wall across the room (x = 4.0 .. 4.1 m) with the guide and the camera west
  // of it, and a box that fills the whole west part: every way out crosses the wall or the
  // map's edge. The camera stops at the step the box appears (NoPath there), not inside it.
  OccupancyGrid walled = g;
  test::block(walled, 40, 1, 40, 58);
  std::vector<TargetState> west;
  for (int k = 0; k < 40; ++k) west.push_back({3.5 - 0.02 * k, 3.0, M_PI});
  const SightIndex walled_sight(walled, p.camera_radius_m);
  const OccupancyGrid filled = withBox(walled, 1, 1, 39, 58);
  const SightIndex filled_sight(filled, p.camera_radius_m);
  ConstantTurnPredictor third;
  RecedingStats st;
  const CameraPlan c = planReceding({{0, &walled_sight}, {10, &filled_sight}}, west, p, {}, RecedingParams{}, third, &st);
  EXPECT_EQ(c.status, CameraStatus::NoPath);
  EXPECT_EQ(c.fail_step, 10);
  EXPECT_EQ(st.caught_step, 10);
  EXPECT_LT(st.caught_u_m, 4.0);
  EXPECT_NE(c.message.find("no free position can be reached"), std::string::npos) << c.message;
}

TEST(Receding, AGuideWalkingAtExactlyVmaxIsFollowedWithMovesOfExactlyVmaxDt) {
  // The boundary of the one v_max predicate (speed_limit.h): a guide walking straight at
  // v_max, so that keeping its configuration moves the camera by exactly v_max · dt a step
  // (in exact arithmetic; the positions computed from (l, α) round a few ulps either way).
  // Every such move is within the limit: the camera keeps its configuration the whole walk,
  // never falls back, never loses the guide. (Tested without tolerance, the moves an ulp over
  // were refused and the camera fell behind.)
  const OccupancyGrid g = test::room(200, 60);
  const ObserverParams p = smallParams();
  const double step_m = p.v_max_mps * p.dt_s;
  std::vector<TargetState> walk;
  for (int k = 0; k < 60; ++k) walk.push_back({4.0 + step_m * k, 3.0, 0.0});
  int over = 0;  // moves of the guide that measure longer than v_max · dt in floating point
  for (std::size_t k = 1; k < walk.size(); ++k) over += walk[k].u_m - walk[k - 1].u_m > step_m;
  ASSERT_GT(over, 0) << "the walk does not test the boundary";
  const SightIndex sight(g, p.camera_radius_m);
  for (int window : {1, 5, 0}) {
    SCOPED_TRACE(window);
    KnownWalkPredictor perfect(walk);
    RecedingParams rp;
    rp.window = window;
    RecedingStats st;
    const CameraPlan r = planReceding(sight, walk, p, {}, rp, perfect, &st);
    ASSERT_TRUE(r.found);
    expectSafe(g, r, p);
    EXPECT_EQ(st.fallback_steps, 0);
    EXPECT_EQ(st.occluded_steps, 0);
    int at_vmax = 0;
    for (std::size_t k = 1; k < r.steps.size(); ++k) {
      EXPECT_EQ(r.steps[k].i, r.steps[1].i) << "step " << k;
      EXPECT_EQ(r.steps[k].j, r.steps[1].j) << "step " << k;
      at_vmax += std::fabs(std::hypot(r.steps[k].u_m - r.steps[k - 1].u_m, r.steps[k].v_m - r.steps[k - 1].v_m) - step_m) < 1e-12;
    }
    EXPECT_GE(at_vmax, static_cast<int>(r.steps.size()) - 3);
  }
}

TEST(Receding, TheWholeTourWindowEndsWhereThePredictedGuideRunsIntoAWall) {
  // A hall 20 m long: the guide walks its length at 1 m/s, stands 5 s, walks back. Predicted
  // at constant turn, it walks on through the end wall and off the map; searching to the
  // tour's end from every step spent max_expansions each time (no slice past the wall has a
  // legal camera) — the O(T · max_expansions) of issue 31 (2.6 s on the demo against 5 ms
  // for window 5). The whole-tour window ends where the prediction enters the wall.
  const OccupancyGrid g = test::room(200, 60);
  std::vector<TargetState> walk;
  for (int k = 0; k <= 150; ++k) walk.push_back({2.5 + 0.1 * k, 3.0, 0.0});
  for (int k = 0; k < 50; ++k) walk.push_back(walk.back());
  for (int k = 1; k <= 150; ++k) walk.push_back({17.5 - 0.1 * k, 3.0, M_PI});
  const ObserverParams p = smallParams();
  const SightIndex sight(g, p.camera_radius_m);
  RecedingParams whole, five;
  whole.window = 0, five.window = 5;
  ConstantTurnPredictor a, b;
  RecedingStats sw, s5;
  const CameraPlan rw = planReceding(sight, walk, p, {}, whole, a, &sw);
  const CameraPlan r5 = planReceding(sight, walk, p, {}, five, b, &s5);
  ASSERT_TRUE(rw.found);
  ASSERT_TRUE(r5.found);
  expectSafe(g, rw, p);
  const std::size_t N = walk.size();
  EXPECT_LT(sw.expansions, 100 * N) << "window 5 made " << s5.expansions;
  std::printf("whole-tour window: %zu expansions over %zu steps (window 5: %zu)\n", sw.expansions, N, s5.expansions);
  EXPECT_LE(sw.occluded_steps, s5.occluded_steps);
  // Every step's window while it walks east reaches no further than the wall ahead of the
  // predicted guide (0.1 m a step; the east wall's cell starts at 19.9 m).
  for (std::size_t k = 1; k + 1 < 150 && k < sw.window_used.size(); ++k)  // from step 1: two states seen
    EXPECT_LE(sw.window_used[k], static_cast<int>(std::ceil((19.9 - walk[k].u_m) / 0.1)) + 1) << "step " << k;
}

TEST(Receding, ARequestOutOfItsLimitsIsRefusedBeforeAnythingIsPlanned) {
  // As planCamera's checkRequest: BadRequest or TooLarge with a message, nothing planned.
  const OccupancyGrid g = test::room(60, 60);
  std::vector<TargetState> walk;
  for (int k = 0; k < 30; ++k) walk.push_back({2.0 + 0.05 * k, 3.0, 0.0});
  const ObserverParams good = smallParams();
  const SightIndex sight(g, good.camera_radius_m), other(g, 0.3);
  struct Case {
    const char* says;
    CameraStatus status;
    ObserverParams p;
    RecedingParams rp;
    std::vector<TargetState> walk;
    const SightIndex* sight;
  };
  std::vector<Case> cases;
  auto add = [&](const char* says, CameraStatus st, auto&& edit) {
    Case c{says, st, good, RecedingParams{}, walk, &sight};
    edit(c);
    cases.push_back(c);
  };
  add("window must be >= 0", CameraStatus::BadRequest, [](Case& c) { c.rp.window = -1; });
  add("max_expansions must be >= 1", CameraStatus::BadRequest, [](Case& c) { c.rp.max_expansions = 0; });
  add("max_window must be >= 1", CameraStatus::BadRequest, [](Case& c) { c.rp.max_window = 0; });
  add("budget_us must be >= 0", CameraStatus::BadRequest, [](Case& c) { c.rp.budget_us = std::nan(""); });
  add("margin_weight must be >= 0", CameraStatus::BadRequest, [](Case& c) { c.rp.margin_weight = -1e-300; });
  add("v_max_mps must be > 0", CameraStatus::BadRequest, [](Case& c) { c.p.v_max_mps = 0; });
  add("dt_s must be > 0", CameraStatus::BadRequest, [](Case& c) { c.p.dt_s = INFINITY; });
  add("guide state 29 is not finite", CameraStatus::BadRequest, [](Case& c) { c.walk.back().v_m = std::nan(""); });
  add("the guide has no time step", CameraStatus::BadRequest, [](Case& c) { c.walk.clear(); });
  add("built for a camera radius of 0.3 m", CameraStatus::BadRequest, [&](Case& c) { c.sight = &other; });
  add("the planners take at most 32768 each", CameraStatus::TooLarge, [](Case& c) { c.p.l_step_m = 1e-5; });
  for (const Case& c : cases) {
    SCOPED_TRACE(c.says);
    ConstantTurnPredictor predictor;
    RecedingStats st;
    st.occluded_steps = 7;
    const CameraPlan r = planReceding(*c.sight, c.walk, c.p, {}, c.rp, predictor, &st);
    EXPECT_EQ(r.status, c.status);
    EXPECT_FALSE(r.found);
    EXPECT_TRUE(r.steps.empty());
    EXPECT_NE(r.message.find(c.says), std::string::npos) << r.message;
    EXPECT_EQ(st.occluded_steps, 0) << "the stats are reset";
  }
  // The boundary values themselves are taken: window 0 (whole), one expansion, margin 0.
  RecedingParams edge;
  edge.window = 0, edge.max_expansions = 1, edge.margin_weight = 0;
  ConstantTurnPredictor predictor;
  EXPECT_TRUE(planReceding(sight, walk, good, {}, edge, predictor).found);
  // The memory budget: a whole-tour window over 3000 steps needs 3001 slices of 31 x 23
  // cells (~17 MB); under a budget of 4 MB it is refused, window 5 is planned.
  std::vector<TargetState> long_walk(3000, walk[0]);
  setMemoryBudgetBytes(4u << 20);
  RecedingParams whole, five;
  whole.window = 0, five.window = 5;
  ConstantTurnPredictor p1, p2;
  const CameraPlan big = planReceding(sight, long_walk, good, {}, whole, p1);
  const CameraPlan small = planReceding(sight, long_walk, good, {}, five, p2);
  setMemoryBudgetBytes(0);
  EXPECT_EQ(big.status, CameraStatus::TooLarge);
  EXPECT_NE(big.message.find("whole-tour window's CT'' (3000 steps of 31 x 23)"), std::string::npos) << big.message;
  EXPECT_NE(big.message.find("memory budget"), std::string::npos) << big.message;
  EXPECT_TRUE(small.found) << small.message;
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

// Height levels: the hall of test_heights.cpp. A 24 x 16 m hall (x −12..12, z −8..8, v = −z)
// with a low wall 1.8 m high along x at z = 0 (u −6..6) and an overhead beam (y 2.8..3.2)
// over z −3..−2 (v 2..3); the guide walks along v = −2 at 1 m/s and the preferred camera
// (α0 = −90°, l0 = 4.5 m) stands at v = 2.5: behind the wall, under the beam, once the guide
// has walked from u = −11 past the wall's end (u = −6).
struct HeightsHall : test::HeightHall {
  const std::vector<TargetState>& walk = target;
  HeightsHall() : HeightHall(-11.0, 71) {}  // from west of the wall
};

constexpr double kDeg = M_PI / 180;

ObserverParams hallParams(bool levels) { return test::heightHallParams(levels); }

std::vector<ViewPreference> hallPrefs() {
  ViewPreference w;
  w.l0_m = 4.5, w.alpha0_rad = -90 * kDeg, w.h0_m = 1.7, w.w5 = 0.2;
  return {w};
}

double meanAlphaGap(const CameraPlan& c) {
  double sum = 0;
  for (const CameraStep& s : c.steps) sum += std::fabs(s.alpha_rad + 90 * kDeg);
  return sum / c.steps.size();
}

/// The camera's body (a cylinder of radius r from h − r to h + r) meets the box [lo, hi]
/// (world x, y, z; the map's v is −z): the exact geometry, not the columns' cells.
bool bodyMeetsBox(double u, double v, double h, double r, const Vec3f& lo, const Vec3f& hi) {
  const double z = -v, cx = std::clamp(u, double(lo.x), double(hi.x)), cz = std::clamp(z, double(lo.z), double(hi.z));
  return std::hypot(u - cx, z - cz) < r && h + r > lo.y && h - r < hi.y;
}

/// receding.h's guarantee in 3D, checked on the geometry: no body in the wall or the beam,
/// at the steps nor along the moves between them (64 points a move), every move within v_max
/// and within vz_max (one level step at most).
void expectSafeIn3d(const CameraPlan& plan, const ObserverParams& p) {
  const double r = p.camera_radius_m;
  auto inModel = [&](double u, double v, double h) {
    return bodyMeetsBox(u, v, h, r, {-6, 0, -0.2f}, {6, 1.8f, 0.2f}) || bodyMeetsBox(u, v, h, r, {-7, 2.8f, -3}, {7, 3.2f, -2});
  };
  for (std::size_t k = 0; k < plan.steps.size(); ++k) {
    const CameraStep& s = plan.steps[k];
    EXPECT_DOUBLE_EQ(s.h_m, p.h_min_m + s.h * p.h_step_m) << "step " << k;
    EXPECT_FALSE(inModel(s.u_m, s.v_m, s.h_m)) << "step " << k << " in the wall or the beam";
    if (k == 0) continue;
    const CameraStep& q = plan.steps[k - 1];
    for (int n = 1; n < 64; ++n) {
      const double f = n / 64.0;
      EXPECT_FALSE(inModel(q.u_m + f * (s.u_m - q.u_m), q.v_m + f * (s.v_m - q.v_m), q.h_m + f * (s.h_m - q.h_m)))
          << "the move to step " << k << " passes through the wall or the beam at " << f;
    }
    EXPECT_TRUE(moveWithinLimit(s.u_m - q.u_m, s.v_m - q.v_m, stepLimit_m(p.v_max_mps, p.dt_s))) << "step " << k;
    EXPECT_TRUE(climbWithinLimit(s.h_m - q.h_m, stepLimit_m(p.vz_max_mps, p.dt_s))) << "step " << k;
    EXPECT_LE(std::abs(s.h - q.h), 1) << "step " << k;
  }
}

TEST(RecedingHeights, WithLevelsItRisesOverTheLowWallAndKeepsOutOfTheBeam) {
  const HeightsHall hall;
  SightIndex s(hall.sight, 0.2);
  s.setColumns(&hall.columns, 1.3, 1.7);
  // Windows of a few steps. (The whole-tour window with the real walk as its prediction
  // finds a path round the wall's end at 1.7 m first and keeps it: best-first's f, taken at
  // each node on its own, does not see what a climb gains later; it is checked below for
  // its guarantee.)
  for (int window : {3, 5, 10}) {
    SCOPED_TRACE(window);
    RecedingParams rp;
    rp.window = window;
    KnownWalkPredictor a(hall.walk), b(hall.walk);
    RecedingStats st_one, st_many;
    // It starts at the preference, at 1.7 m (in sight there: the guide is west of the wall).
    const ObserverParams flat = hallParams(false), levels = hallParams(true);
    const CameraPlan one = planReceding(s, hall.walk, flat, hallPrefs(), rp, a, &st_one);
    const CameraPlan many = planReceding(s, hall.walk, levels, hallPrefs(), rp, b, &st_many);
    ASSERT_TRUE(one.found) << one.message;
    ASSERT_TRUE(many.found) << many.message;
    ASSERT_EQ(many.steps.size(), hall.walk.size());
    // Over the wall, nearer the preferred side than the camera held at 1.7 m.
    EXPECT_LT(meanAlphaGap(many), meanAlphaGap(one));
    int rose = 0, level_changes = 0;
    for (std::size_t k = 0; k < many.steps.size(); ++k) {
      const CameraStep& c = many.steps[k];
      rose += c.h_m > 1.8 + 0.2 && c.v_m > 0.2 && c.legal;  // above the wall, behind it, seeing the guide
      if (k > 0) level_changes += c.h != many.steps[k - 1].h;
    }
    EXPECT_DOUBLE_EQ(many.steps[0].h_m, 1.7);
    EXPECT_GT(rose, 10);
    EXPECT_GT(level_changes, 0) << "the boundary vz_max dt == h_step is taken";
    expectSafeIn3d(many, levels);
    // The columns' audit agrees: no speed violation, and no more steps out of sight than
    // the camera recorded (its own record is in the columns too).
    CameraPlan audited = many;
    auditCameraPlanInColumns(s, hall.walk, levels, audited);
    EXPECT_EQ(audited.vmax_violations, 0);
    EXPECT_EQ(audited.occluded_steps, st_many.occluded_steps);
    EXPECT_LE(st_many.occluded_steps, st_one.occluded_steps);
    for (const CameraStep& c : many.steps) EXPECT_TRUE(s.bodyFree3d(c.u_m, c.v_m, c.h_m));
    EXPECT_GT(many.cost.f5, 0.0);
  }
  RecedingParams whole;
  whole.window = 0;
  KnownWalkPredictor perfect(hall.walk);
  RecedingStats st;
  const CameraPlan w = planReceding(s, hall.walk, hallParams(true), hallPrefs(), whole, perfect, &st);
  ASSERT_TRUE(w.found) << w.message;
  EXPECT_EQ(st.occluded_steps, 0);
  expectSafeIn3d(w, hallParams(true));
}

TEST(RecedingHeights, AConstantTurnGuessKeepsTheGuaranteeWithLevels) {
  // The guide turns and walks away from the constant-turn guess: the camera may lose it,
  // but never puts its body in the model nor breaks v_max or vz_max.
  const HeightsHall hall;
  SightIndex s(hall.sight, 0.2);
  s.setColumns(&hall.columns, 1.3, 1.7);
  std::vector<TargetState> walk;
  double u = -8, v = -2, heading = 0;
  for (int k = 0; k < 120; ++k) {
    heading += (k / 20) % 2 ? 0.12 : -0.08;
    u += 0.25 * std::cos(heading), v += 0.25 * std::sin(heading);
    u = std::clamp(u, -11.0, 11.0), v = std::clamp(v, -7.0, -0.8);
    walk.push_back({u, v, heading});
  }
  const ObserverParams levels = hallParams(true);
  for (int window : {3, 8}) {
    RecedingParams rp;
    rp.window = window;
    ConstantTurnPredictor guess;
    RecedingStats st;
    const CameraPlan plan = planReceding(s, walk, levels, hallPrefs(), rp, guess, &st);
    ASSERT_TRUE(plan.found) << plan.message;
    ASSERT_EQ(plan.steps.size(), walk.size());
    expectSafeIn3d(plan, levels);
    for (const CameraStep& c : plan.steps) EXPECT_TRUE(s.bodyFree3d(c.u_m, c.v_m, c.h_m));
  }
}

TEST(RecedingHeights, OneLevelPlansAsBefore) {
  // h_min = h_max: one level, whatever the (unused) step and vertical speed say: the same
  // camera, step for step, at that height.
  const OccupancyGrid g = test::room(60, 60);
  std::vector<TargetState> walk;
  for (int k = 0; k < 40; ++k) walk.push_back({2.0 + 0.05 * k, 3.0, 0.02 * k});
  const ObserverParams a = smallParams();
  ObserverParams b = a;
  b.h_min_m = b.h_max_m = b.start_h_m = 2.3, b.h_step_m = 7, b.vz_max_mps = 0.01;
  const SightIndex sight(g, a.camera_radius_m);
  ConstantTurnPredictor pa, pb;
  const CameraPlan ra = planReceding(sight, walk, a, {}, RecedingParams{}, pa);
  const CameraPlan rb = planReceding(sight, walk, b, {}, RecedingParams{}, pb);
  ASSERT_TRUE(ra.found && rb.found);
  ASSERT_EQ(ra.steps.size(), rb.steps.size());
  EXPECT_EQ(ra.cost.total, rb.cost.total);
  for (std::size_t k = 0; k < ra.steps.size(); ++k) {
    EXPECT_EQ(ra.steps[k].u_m, rb.steps[k].u_m);
    EXPECT_EQ(ra.steps[k].v_m, rb.steps[k].v_m);
    EXPECT_EQ(rb.steps[k].h, 0);
    EXPECT_EQ(ra.steps[k].h_m, a.h_min_m);
    EXPECT_EQ(rb.steps[k].h_m, 2.3);
  }
}

TEST(RecedingHeights, LevelsAreRefusedWithoutColumnsOnAChangingWorldOrAStepItCannotClimb) {
  const HeightsHall hall;
  SightIndex plain(hall.sight, 0.2), with(hall.sight, 0.2), after(hall.sight, 0.2);
  with.setColumns(&hall.columns, 1.3, 1.7), after.setColumns(&hall.columns, 1.3, 1.7);
  const std::vector<TargetState> walk(hall.walk.begin(), hall.walk.begin() + 5);
  ObserverParams p = hallParams(true);
  auto run = [&](const std::vector<SightChange>& world, const ObserverParams& q) {
    ConstantTurnPredictor guess;
    return planReceding(world, walk, q, hallPrefs(), RecedingParams{}, guess);
  };
  CameraPlan c = run({{0, &plain}}, p);
  EXPECT_EQ(c.status, CameraStatus::BadRequest);
  EXPECT_NE(c.message.find("height columns"), std::string::npos) << c.message;
  c = run({{0, &with}, {3, &after}}, p);
  EXPECT_EQ(c.status, CameraStatus::BadRequest);
  EXPECT_NE(c.message.find("world that does not change"), std::string::npos) << c.message;
  EXPECT_TRUE(run({{0, &with}}, p).found);  // vz_max dt == h_step: taken
  p.vz_max_mps = 1.99;
  c = run({{0, &with}}, p);
  EXPECT_EQ(c.status, CameraStatus::BadRequest);
  EXPECT_NE(c.message.find("never change level"), std::string::npos) << c.message;
  // The camera stepped on its own (tourgen serve's loop) says the same.
  ConstantTurnPredictor guess;
  RecedingCamera cam({{0, &plain}}, hallParams(true), hallPrefs(), RecedingParams{}, guess);
  EXPECT_FALSE(cam.step(walk[0], 4));
  EXPECT_NE(cam.message().find("height columns"), std::string::npos) << cam.message();
}

}  // namespace
}  // namespace tourgen
