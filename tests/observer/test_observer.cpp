// The observer (issue 5): legality on hand-made layouts, best-first against optimal on
// 200 random instances with exact audits, determinism, and the effect of the weights.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tourgen/guide/guide.h"
#include "tourgen/layout/audit.h"
#include "tourgen/observer/distance_map.h"
#include "tourgen/observer/observer.h"

namespace tourgen {
namespace {

/// A grid of `w` x `h` cells of 0.1 m with a wall round the edge.
OccupancyGrid room(int w, int h) {
  OccupancyGrid g;
  g.cell_m = 0.1, g.width = w, g.height = h;
  g.blocked.assign(static_cast<std::size_t>(w) * h, 0);
  for (int i = 0; i < w; ++i) g.blocked[i] = g.blocked[static_cast<std::size_t>(h - 1) * w + i] = 1;
  for (int j = 0; j < h; ++j) g.blocked[static_cast<std::size_t>(j) * w] = g.blocked[static_cast<std::size_t>(j) * w + w - 1] = 1;
  return g;
}

void block(OccupancyGrid& g, int i0, int j0, int i1, int j1) {
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) g.blocked[static_cast<std::size_t>(j) * g.width + i] = 1;
}

ObserverParams smallParams() {
  ObserverParams p;
  p.l_min_m = 1.0, p.l_max_m = 4.0, p.l_step_m = 0.1;
  p.alpha_range_rad = 110 * M_PI / 180, p.alpha_step_rad = 10 * M_PI / 180;
  p.v_max_mps = 2.0, p.dt_s = 0.1, p.camera_radius_m = 0.2;
  p.start_l_m = 2.0, p.start_alpha_rad = 0;
  return p;
}

TEST(Observer, LegalAndIllegalConfigurations) {
  OccupancyGrid g = room(100, 100);  // 10 x 10 m
  block(g, 60, 20, 61, 80);          // a wall at u = 6.0 .. 6.2
  const std::vector<TargetState> target = {{5.0, 5.0, 0.0}};  // facing +u, towards the wall
  const ObserverParams p = smallParams();
  const CTSpace ct = makeCTSpace(1, p);
  const SightIndex S(g, p.camera_radius_m);
  Legality L(S, target, ct);
  // alpha index of 0 deg: behind the guide (-u side), free.
  const int behind = ct.alphaIndex(0.0);
  EXPECT_DOUBLE_EQ(ct.alphaOf(behind), 0.0);
  EXPECT_TRUE(L.legal(0, 0, behind));  // l_min, straight behind
  double u, v;
  L.observerAt(0, 0, behind, u, v);
  EXPECT_NEAR(u, 4.0, 1e-9);
  EXPECT_NEAR(v, 5.0, 1e-9);
  // The last alpha index is +110 deg (10 deg steps): heading + 180 + 110 deg.
  const int side = ct.n_alpha - 1;
  EXPECT_NEAR(ct.alphaOf(side), p.alpha_range_rad, 1e-12);
  L.observerAt(0, ct.n_l - 1, side, u, v);
  EXPECT_NEAR(std::atan2(v - 5.0, u - 5.0), (0.0 + M_PI + p.alpha_range_rad) - 2 * M_PI, 1e-9);
  // Outside the alpha range: no index reaches beyond +-110 deg (3 deg steps hold +-108),
  // and asking for 120 deg gives the last index, not a new one.
  {
    ObserverParams q = p;
    q.alpha_step_rad = 3 * M_PI / 180;
    const CTSpace c3 = makeCTSpace(1, q);
    EXPECT_NEAR(c3.alphaOf(c3.n_alpha - 1), 108 * M_PI / 180, 1e-12);
    EXPECT_NEAR(c3.alphaOf(0), -108 * M_PI / 180, 1e-12);
    EXPECT_EQ(c3.alphaIndex(120 * M_PI / 180), c3.n_alpha - 1);
  }
  // A camera beyond the wall: guide at (5.5, 5) facing -u (its back towards the wall), l = 1.5 -> (7.0, 5).
  const std::vector<TargetState> t2 = {{5.5, 5.0, M_PI}};
  Legality L2(S, t2, ct);
  EXPECT_FALSE(L2.legal(0, 5, behind));  // l = 1.5: behind the wall
  EXPECT_FALSE(S.lineOfSight(7.0, 5.0, 5.5, 5.0));
  EXPECT_TRUE(S.lineOfSight(5.9, 5.0, 5.5, 5.0));
  // The camera disk touching the wall: (5.85, 5) keeps 0.15 m < 0.2 m.
  EXPECT_FALSE(S.cameraFree(5.85, 5.0));
  EXPECT_TRUE(S.cameraFree(5.75, 5.0));
}

TEST(Observer, MovesAboveVmaxAreRejected) {
  OccupancyGrid g = room(200, 200);
  // The guide jumps 1 m between steps: the camera cannot follow at v_max 2 m/s (0.2 m a step).
  std::vector<TargetState> target;
  for (int k = 0; k < 10; ++k) target.push_back({5.0 + (k < 5 ? 0.0 : 1.0), 10.0, 0.0});
  ObserverParams p = smallParams();
  const CameraPlan bf = planBestFirst(g, target, p, {});
  const CameraPlan opt = planOptimal(g, target, p, {});
  EXPECT_FALSE(bf.found);
  EXPECT_FALSE(opt.found);
  EXPECT_EQ(opt.fail_step, 5);
  p.v_max_mps = 20.0;  // 2 m a step: now it can
  EXPECT_TRUE(planOptimal(g, target, p, {}).found);
}

/// A random instance: a 12 x 12 m room with boxes and a guide walk through it.
bool randomInstance(std::mt19937& rng, OccupancyGrid& g, std::vector<TargetState>& target) {
  g = room(120, 120);
  std::uniform_int_distribution<int> pos(5, 105), size(3, 20);
  const int boxes = std::uniform_int_distribution<int>(2, 9)(rng);
  for (int b = 0; b < boxes; ++b) {
    const int i = pos(rng), j = pos(rng);
    block(g, i, j, std::min(118, i + size(rng)), std::min(118, j + size(rng)));
  }
  const ClearanceMap cm(g);
  std::uniform_real_distribution<double> P(1.0, 11.0);
  std::vector<std::pair<double, double>> pts;
  for (int tries = 0; tries < 200 && pts.size() < 3; ++tries) {
    const double u = P(rng), v = P(rng);
    if (cm.exactClearance(u, v, 2) > 0.6) pts.push_back({u, v});
  }
  if (pts.size() < 3) return false;
  GuideParams gp;
  gp.turn_rate_radps = 0.5;
  const GuidePlan walk = planGuide(g, gp, pts[0].first, pts[0].second, 0.0,
                                   {{pts[1].first, pts[1].second, 0.5, std::nullopt, "a"},
                                    {pts[2].first, pts[2].second, 0.5, std::nullopt, "b"}});
  if (walk.status != GuideStatus::Ok) return false;
  target.clear();
  for (std::size_t k = 0; k < walk.samples.size() && k < 150; ++k)
    target.push_back({walk.samples[k].u_m, walk.samples[k].v_m, walk.samples[k].heading_rad});
  return true;
}

TEST(Observer, BestFirstAndOptimalAgreeOn200RandomInstances) {
  std::mt19937 rng(777);
  const ObserverParams p = smallParams();
  int instances = 0, solvable = 0;
  double cost_ratio_sum = 0;
  while (instances < 200) {
    OccupancyGrid g;
    std::vector<TargetState> target;
    if (!randomInstance(rng, g, target)) continue;
    ++instances;
    SCOPED_TRACE("instance " + std::to_string(instances));
    CameraPlan bf = planBestFirst(g, target, p, {});
    CameraPlan opt = planOptimal(g, target, p, {});
    ASSERT_EQ(bf.found, opt.found) << "best-first finds a path exactly when optimal says one exists";
    if (!opt.found) continue;
    ++solvable;
    EXPECT_LE(opt.cost.total, bf.cost.total + 1e-9);
    cost_ratio_sum += bf.cost.total / std::max(opt.cost.total, 1e-9);
    for (CameraPlan* plan : {&bf, &opt}) {
      ASSERT_EQ(plan->steps.size(), target.size());
      auditCameraPlan(g, target, p, *plan);
      EXPECT_EQ(plan->occluded_steps, 0);
      EXPECT_EQ(plan->vmax_violations, 0);
      for (std::size_t k = 1; k < plan->steps.size(); ++k) {
        EXPECT_LE(std::abs(plan->steps[k].i - plan->steps[k - 1].i), 1);
        EXPECT_LE(std::abs(plan->steps[k].j - plan->steps[k - 1].j), 1);
      }
    }
    // The reactive baseline is audited too: its own counts must match the audit.
    CameraPlan re = planReactive(g, target, p, {});
    const int occluded = re.occluded_steps, pops = re.vmax_violations;
    auditCameraPlan(g, target, p, re);
    EXPECT_EQ(re.occluded_steps, occluded);
    EXPECT_EQ(re.vmax_violations, pops);
  }
  EXPECT_GT(solvable, 100);
  std::printf("observer on %d random instances: %d solvable; best-first cost / optimal cost %.2f on average\n",
              instances, solvable, cost_ratio_sum / std::max(1, solvable));
}

TEST(Observer, PlanningIsDeterministic) {
  std::mt19937 rng(99);
  OccupancyGrid g;
  std::vector<TargetState> target;
  while (!randomInstance(rng, g, target)) {
  }
  const ObserverParams p = smallParams();
  for (int which = 0; which < 2; ++which) {
    auto run = [&] { return which == 0 ? planBestFirst(g, target, p, {}) : planOptimal(g, target, p, {}); };
    const CameraPlan a = run(), b = run();
    ASSERT_EQ(a.steps.size(), b.steps.size());
    for (std::size_t k = 0; k < a.steps.size(); ++k) {
      EXPECT_EQ(a.steps[k].i, b.steps[k].i);
      EXPECT_EQ(a.steps[k].j, b.steps[k].j);
    }
  }
}

TEST(Observer, WeightsAndWindowsShapeThePath) {
  // An open room and a guide walking a straight line then turning: with a high w2 the
  // optimal camera keeps l nearer l0; with a high w3 it keeps alpha nearer alpha0.
  OccupancyGrid g = room(300, 300);
  std::vector<TargetState> target;
  for (int k = 0; k < 200; ++k) {
    const double s = 0.1 * k;
    target.push_back({5 + s, 15 + 3 * std::sin(s / 3), std::atan2(std::cos(s / 3), 1.0)});
  }
  ObserverParams p = smallParams();
  p.start_l_m = 1.0, p.start_alpha_rad = 60 * M_PI / 180;  // start far from l0 = 3, alpha0 = 0
  auto meanDev = [&](const CameraPlan& plan, bool distance) {
    double sum = 0;
    for (const CameraStep& s : plan.steps) sum += distance ? std::fabs(s.l_m - 3.0) : std::fabs(s.alpha_rad);
    return sum / plan.steps.size();
  };
  ViewPreference prefer_l{0, 1e9, 3.0, 0.0, {1, 10, 0.1, 1}};
  ViewPreference prefer_a{0, 1e9, 3.0, 0.0, {1, 0.1, 10, 1}};
  for (int which = 0; which < 2; ++which) {  // optimal, then the paper's best-first
    SCOPED_TRACE(which ? "best-first" : "optimal");
    auto plan = [&](const ViewPreference& w) { return which ? planBestFirst(g, target, p, {w}) : planOptimal(g, target, p, {w}); };
    const CameraPlan pl = plan(prefer_l), pa = plan(prefer_a);
    ASSERT_TRUE(pl.found && pa.found);
    EXPECT_LT(meanDev(pl, true), meanDev(pa, true));
    EXPECT_LT(meanDev(pa, false), meanDev(pl, false));
  }
  // Windows: l0 = 1.5 until 10 s, then 3.5; the preference in force switches at the step.
  const std::vector<ViewPreference> windows = {{0, 10, 1.5, 0, {1, 1, 1, 1}}, {10, 1e9, 3.5, 0, {1, 1, 1, 1}}};
  EXPECT_DOUBLE_EQ(preferenceAt(windows, 9.95, p).l0_m, 1.5);
  EXPECT_DOUBLE_EQ(preferenceAt(windows, 10.0, p).l0_m, 3.5);
  const CameraPlan pw = planOptimal(g, target, p, windows);
  ASSERT_TRUE(pw.found);
  EXPECT_LT(std::fabs(pw.steps[95].l_m - 1.5), std::fabs(pw.steps[95].l_m - 3.5));
  EXPECT_LT(std::fabs(pw.steps[199].l_m - 3.5), std::fabs(pw.steps[199].l_m - 1.5));
}

TEST(Observer, ViewAngleFollowsTheGuideSmoothlyAndKeepsItInFrame) {
  // A guide walking with a step-to-step sway (+-0.15 m) and a slow weave (+-0.8 m), the
  // camera 3 m behind: the line of sight jitters; beta damps the jitter, never exceeds
  // its limit, and settles on the framing offset once the walk is straight.
  std::vector<TargetState> target;
  CameraPlan plan;
  for (int k = 0; k < 300; ++k) {
    const double s = 0.1 * k;
    const double sway = k < 200 ? 0.15 * (k % 2 ? 1 : -1) + 0.8 * std::sin(0.5 * s) : 0.0;
    target.push_back({5 + 0.5 * s, 5 + sway, 0});
    CameraStep c;
    c.u_m = 5 + 0.5 * s - 3, c.v_m = 5;
    plan.steps.push_back(c);
  }
  const double max_beta = 20 * M_PI / 180, framing = 8 * M_PI / 180;
  for (double f : {0.0, framing}) {
    smoothViewAngles(plan, target, max_beta, 0.35, f);
    double turn_look = 0, turn_guide = 0, prev_look = 0, prev_guide = 0;
    for (std::size_t k = 0; k < plan.steps.size(); ++k) {
      const CameraStep& c = plan.steps[k];
      EXPECT_LE(std::fabs(c.beta_rad), max_beta + 1e-12) << "the guide must stay in the frame";
      const double to_guide = std::atan2(target[k].v_m - c.v_m, target[k].u_m - c.u_m);
      const double look = to_guide + c.beta_rad;
      if (k > 0) turn_look += std::fabs(look - prev_look), turn_guide += std::fabs(to_guide - prev_guide);
      prev_look = look, prev_guide = to_guide;
    }
    EXPECT_LT(turn_look, 0.5 * turn_guide) << "the view turns less than the line of sight swings";
    EXPECT_NEAR(plan.steps.back().beta_rad, f, 1e-6) << "on the straight end, beta settles on the framing";
  }
}

class DistanceMapBuilds : public ::testing::TestWithParam<DistanceMap::Build> {};

TEST_P(DistanceMapBuilds, IsConservativeOnAMillionRandomQueries) {
  std::mt19937 rng(2024);
  OccupancyGrid g;
  std::vector<TargetState> unused;
  while (!randomInstance(rng, g, unused)) {
  }
  // No wall on one side: rays that leave the map must stop at its edge too.
  for (int j = 1; j < g.height - 1; ++j) g.blocked[static_cast<std::size_t>(j) * g.width + g.width - 1] = 0;
  const DistanceMap dm(g, 120, 6.0, GetParam());
  const SightIndex S(g, smallParams().camera_radius_m);
  std::uniform_real_distribution<double> pos(0.0, 12.0), ang(-M_PI, M_PI), frac(0.0, 1.0);
  const ObstacleAudit audit(g);  // CGAL's exact predicates on the obstacle outlines
  std::size_t queries = 0, positive = 0, wrong = 0, wrong_grid = 0;
  double dm_sum = 0;
  while (queries < 1000000) {
    const double u = pos(rng), v = pos(rng), a = ang(rng);
    const double d = dm.freeDistance(u, v, a);
    ++queries;
    if (d <= 0) continue;
    ++positive;
    dm_sum += d;
    const double len = d * frac(rng);
    const double u1 = u + len * std::cos(a), v1 = v + len * std::sin(a);
    if (!audit.segmentClear(u, v, u1, v1)) ++wrong;
    if (!S.lineOfSight(u, v, u1, v1)) ++wrong_grid;
  }
  EXPECT_EQ(wrong, 0u) << "DM-visible segments that the exact audit finds blocked";
  EXPECT_EQ(wrong_grid, 0u) << "... or the grid test";
  EXPECT_GT(positive, queries / 2);
  std::printf("distance map (%s): %zu queries, %zu with DM > 0 (mean %.2f m), %zu wrong; build %.3f s for %dx%d cells x %d bins\n",
              GetParam() == DistanceMap::Build::CObstacles ? "C-obstacles" : "sweep", queries, positive,
              dm_sum / positive, wrong, dm.buildSeconds(), g.width, g.height, dm.bins());
}

INSTANTIATE_TEST_SUITE_P(BothBuilds, DistanceMapBuilds,
                         ::testing::Values(DistanceMap::Build::Sweep, DistanceMap::Build::CObstacles),
                         [](const ::testing::TestParamInfo<DistanceMap::Build>& info) {
                           return std::string(info.param == DistanceMap::Build::CObstacles ? "CObstacles" : "Sweep");
                         });

TEST(DistanceMap, PlansAreTheSameWithAndWithoutItAndNeedFewerExactTests) {
  std::mt19937 rng(31);
  const ObserverParams p = smallParams();
  int compared = 0;
  std::size_t exact_with = 0, exact_without = 0;
  while (compared < 20) {
    OccupancyGrid g;
    std::vector<TargetState> target;
    if (!randomInstance(rng, g, target)) continue;
    const DistanceMap dm(g, 120, p.l_max_m);
    for (int which = 0; which < 2; ++which) {
      const CameraPlan a = which ? planOptimal(g, target, p, {}) : planBestFirst(g, target, p, {});
      const CameraPlan b = which ? planOptimal(g, target, p, {}, &dm) : planBestFirst(g, target, p, {}, &dm);
      ASSERT_EQ(a.found, b.found);
      ASSERT_EQ(a.steps.size(), b.steps.size());
      for (std::size_t k = 0; k < a.steps.size(); ++k) {
        EXPECT_EQ(a.steps[k].i, b.steps[k].i);
        EXPECT_EQ(a.steps[k].j, b.steps[k].j);
      }
      exact_without += a.exact_los_tests, exact_with += b.exact_los_tests;
    }
    ++compared;
  }
  EXPECT_LT(exact_with * 2, exact_without) << "the distance map should settle most segment tests";
  std::printf("distance map: exact segment tests %zu with it, %zu without\n", exact_with, exact_without);
}

}  // namespace
}  // namespace tourgen
