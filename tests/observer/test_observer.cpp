// The observer (issues 5, 12): legality on hand-made layouts, best-first against optimal on
// 200 random instances with exact audits, optimal against an exhaustive search on tiny
// CT'' grids, the paper's f4, determinism (threads included), the request's statuses, and
// the effect of the weights.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <thread>

#include "tourgen/guide/guide.h"
#include "tourgen/layout/audit.h"
#include "tourgen/observer/distance_map.h"
#include "tourgen/observer/observer.h"
#include "observer/small_instances.h"

namespace tourgen {
namespace {

using test::block;
using test::room;
using test::smallParams;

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

/// The camera at (l, α) from the guide state t, by the formula of observer.h.
void cameraAt(const TargetState& t, double l, double alpha, double& u, double& v) {
  u = t.u_m + l * std::cos(t.heading_rad + M_PI + alpha);
  v = t.v_m + l * std::sin(t.heading_rad + M_PI + alpha);
}

/// f4's distance for the move from (l_p, α_p) at step k − 1 to (l, α) at step k, from
/// positions (not from guideFrameDistance): Paper at the parent's pose for both, World
/// each at its own time.
double f4Of(F4Mode mode, const std::vector<TargetState>& target, int k, double lp, double ap, double l, double a) {
  double u0, v0, u1, v1;
  cameraAt(target[k - 1], lp, ap, u0, v0);
  cameraAt(target[mode == F4Mode::Paper ? k - 1 : k], l, a, u1, v1);
  return std::hypot(u1 - u0, v1 - v0);
}

/// A plan's summed step cost, recomputed from its steps.
double recomputedCost(const CameraPlan& plan, const std::vector<TargetState>& target, const ObserverParams& p,
                      const std::vector<ViewPreference>& prefs) {
  double total = 0;
  for (std::size_t k = 1; k < plan.steps.size(); ++k) {
    const CameraStep &a = plan.steps[k - 1], &b = plan.steps[k];
    const double f4 = f4Of(p.f4, target, static_cast<int>(k), a.l_m, a.alpha_rad, b.l_m, b.alpha_rad);
    total += stepCost(preferenceAt(prefs, k * p.dt_s, p), p, b.l_m, b.alpha_rad, f4);
  }
  return total;
}

TEST(Observer, F4PaperIsTheMoveInTheGuidesFrame) {
  // guideFrameDistance against positions at one guide pose, any heading.
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> L(0.5, 8), A(-2, 2), H(-M_PI, M_PI), P(-20, 20);
  for (int n = 0; n < 1000; ++n) {
    const TargetState t{P(rng), P(rng), H(rng)};
    const double lp = L(rng), ap = A(rng), l = L(rng), a = A(rng);
    double u0, v0, u1, v1;
    cameraAt(t, lp, ap, u0, v0);
    cameraAt(t, l, a, u1, v1);
    ASSERT_NEAR(guideFrameDistance(lp, ap, l, a), std::hypot(u1 - u0, v1 - v0), 1e-12);
  }
  // f4Range: Paper, the largest distance of any move of the grid (every l index, every
  // move, from positions); World, v_max dt.
  ObserverParams p = smallParams();
  const CTSpace ct = makeCTSpace(1, p);
  double largest = 0;
  const TargetState origin{0, 0, 0.3};
  for (int i = 0; i < ct.n_l; ++i)
    for (int qi = std::max(0, i - 1); qi <= std::min(ct.n_l - 1, i + 1); ++qi)
      for (int j = 1; j + 1 < ct.n_alpha; ++j)
        for (int qj = j - 1; qj <= j + 1; ++qj)
          largest = std::max(largest, f4Of(F4Mode::Paper, {origin, origin}, 1, ct.lOf(qi), ct.alphaOf(qj), ct.lOf(i), ct.alphaOf(j)));
  EXPECT_NEAR(f4Range(p), largest, 1e-12);
  EXPECT_GT(largest, 0.0);
  p.f4 = F4Mode::World;
  EXPECT_DOUBLE_EQ(f4Range(p), p.v_max_mps * p.dt_s);

  // The guide walks straight at 1.2 m/s, then turns on the spot at 1 rad/s; the camera
  // starts at the preferred (l0, α0). Staying there moves it in the world (0.12 m a step,
  // then 0.15 m swinging round) but not in the guide's frame: with the paper's f4 both
  // planners stay, at no cost at all; with the world's f4 the guide's motion costs.
  const OccupancyGrid g = room(300, 300);
  std::vector<TargetState> target;
  for (int k = 0; k < 60; ++k) target.push_back({5 + 0.12 * k, 15, 0});
  for (int k = 1; k <= 30; ++k) target.push_back({5 + 0.12 * 59, 15, 0.1 * k});
  p = smallParams();
  p.start_l_m = 1.5, p.start_alpha_rad = 0;
  const std::vector<ViewPreference> prefs = {{0, 1e9, 1.5, 0.0, {1, 1, 1, 1}}};
  for (int which = 0; which < 2; ++which) {
    SCOPED_TRACE(which ? "best-first" : "optimal");
    auto plan = [&](const ObserverParams& q) {
      return which ? planBestFirst(g, target, q, prefs) : planOptimal(g, target, q, prefs);
    };
    p.f4 = F4Mode::Paper;
    const CameraPlan paper = plan(p);
    ASSERT_TRUE(paper.found);
    EXPECT_EQ(paper.cost.f4, 0.0);
    EXPECT_EQ(paper.cost.total, 0.0);
    for (const CameraStep& s : paper.steps) {
      EXPECT_NEAR(s.l_m, 1.5, 1e-12);
      EXPECT_EQ(s.alpha_rad, 0.0);
    }
    p.f4 = F4Mode::World;
    const CameraPlan world = plan(p);
    ASSERT_TRUE(world.found);
    EXPECT_GT(world.cost.f4, 10.0) << "the guide's own motion costs in the world mode";
    EXPECT_NEAR(world.cost.total, recomputedCost(world, target, p, prefs), 1e-9);
  }
}

TEST(Observer, EveryPlannerSumsTheSameStepCost) {
  // CameraPlan::cost from every planner equals the step cost summed from the plan's steps,
  // f4 from positions, in both modes, with two preference windows.
  std::mt19937 rng(5);
  int compared = 0;
  while (compared < 6) {
    OccupancyGrid g;
    std::vector<TargetState> target;
    if (!randomInstance(rng, g, target)) continue;
    ObserverParams p = smallParams();
    p.f4 = compared % 2 ? F4Mode::World : F4Mode::Paper;
    const double split = 0.05 * target.size() * p.dt_s * (compared + 1);
    const std::vector<ViewPreference> prefs = {{0, split, 2.5, 0.2, {1, 2, 0.5, 3}}, {split, 1e9, 1.5, -0.3, {1, 0.5, 2, 1}}};
    for (const CameraPlan& plan :
         {planBestFirst(g, target, p, prefs), planOptimal(g, target, p, prefs), planReactive(g, target, p, prefs)}) {
      if (!plan.found) continue;
      EXPECT_NEAR(plan.cost.total, recomputedCost(plan, target, p, prefs), 1e-9);
      EXPECT_NEAR(plan.cost.total, plan.cost.f2 + plan.cost.f3 + plan.cost.f4, 1e-9);
    }
    ++compared;
  }
}

/// A tiny case for the exhaustive search: a 4 x 4 m room with a box, a guide walking
/// 4-6 steps, CT'' of 3-4 distances by 3-5 angles.
struct TinyCase {
  OccupancyGrid g;
  std::vector<TargetState> target;
  ObserverParams p;
  std::vector<ViewPreference> prefs;
};

TinyCase tinyCase(std::mt19937& rng, int n) {
  TinyCase c;
  c.g = room(40, 40);
  std::uniform_int_distribution<int> at(4, 30), size(1, 8);
  const int bi = at(rng), bj = at(rng);
  block(c.g, bi, bj, bi + size(rng), bj + size(rng));
  std::uniform_real_distribution<double> U(0, 1);
  const int T = std::uniform_int_distribution<int>(4, 6)(rng);
  TargetState t{1.4 + 1.2 * U(rng), 1.4 + 1.2 * U(rng), 2 * M_PI * U(rng)};
  for (int k = 0; k < T; ++k) {
    c.target.push_back(t);
    const double step = 0.03 + 0.1 * U(rng);
    t.u_m += step * std::cos(t.heading_rad), t.v_m += step * std::sin(t.heading_rad);
    t.heading_rad += 0.6 * (U(rng) - 0.5);
  }
  ObserverParams& p = c.p;
  const int n_l = std::uniform_int_distribution<int>(3, 4)(rng), n_half = std::uniform_int_distribution<int>(1, 2)(rng);
  p.l_min_m = 0.4 + 0.2 * U(rng), p.l_step_m = 0.2 + 0.15 * U(rng);
  p.l_max_m = p.l_min_m + (n_l - 1) * p.l_step_m;
  p.alpha_step_rad = (15 + 15 * U(rng)) * M_PI / 180, p.alpha_range_rad = n_half * p.alpha_step_rad + 1e-6;
  p.v_max_mps = 1.0 + 3.5 * U(rng), p.dt_s = 0.1, p.camera_radius_m = 0.1;
  p.start_l_m = p.l_min_m + (p.l_max_m - p.l_min_m) * U(rng), p.start_alpha_rad = p.alpha_range_rad * (2 * U(rng) - 1);
  p.f4 = n % 2 ? F4Mode::World : F4Mode::Paper;
  auto pref = [&](double from, double to) {
    ViewPreference w;
    w.from_s = from, w.to_s = to;
    w.l0_m = p.l_min_m + (p.l_max_m - p.l_min_m) * U(rng), w.alpha0_rad = p.alpha_range_rad * (2 * U(rng) - 1);
    for (double& x : w.w) x = 3 * U(rng);
    return w;
  };
  if (n % 3 == 0) {  // two windows, switching at a step
    const double at_s = std::uniform_int_distribution<int>(1, T - 1)(rng) * p.dt_s;
    c.prefs = {pref(0, at_s), pref(at_s, 1e9)};
  } else {
    c.prefs = {pref(0, 1e9)};
  }
  return c;
}

/// The least summed step cost over every path of CT'' from the start, by trying them all
/// (infinity when there is none); `near_limit` is set when a move's world displacement
/// lies within 1e-6 m of v_max dt (where rounding could decide legality).
double exhaustiveMinimum(const TinyCase& c, bool& near_limit) {
  const CTSpace ct = makeCTSpace(static_cast<int>(c.target.size()), c.p);
  const SightIndex S(c.g, c.p.camera_radius_m);
  const Legality L(S, c.target, ct);
  // The start: the legal slice-0 cell nearest (Chebyshev, in index steps) to the asked
  // one; ties go to the smaller l index, then the smaller α index.
  const int i0 = std::clamp(static_cast<int>(std::lround((c.p.start_l_m - c.p.l_min_m) / c.p.l_step_m)), 0, ct.n_l - 1);
  const int j0 = ct.alphaIndex(c.p.start_alpha_rad);
  int si = -1, sj = -1, sd = 1 << 30;
  for (int i = 0; i < ct.n_l; ++i)
    for (int j = 0; j < ct.n_alpha; ++j) {
      const int d = std::max(std::abs(i - i0), std::abs(j - j0));
      if (d < sd && L.legal(0, i, j)) si = i, sj = j, sd = d;
    }
  const double inf = std::numeric_limits<double>::infinity();
  if (si < 0) return inf;
  const int T = ct.steps;
  const double limit = c.p.v_max_mps * c.p.dt_s;
  double best = inf;
  std::function<void(int, int, int, double)> walk = [&](int k, int i, int j, double cost) {
    if (k == T - 1) {
      best = std::min(best, cost);
      return;
    }
    double u0, v0;
    cameraAt(c.target[k], ct.lOf(i), ct.alphaOf(j), u0, v0);
    for (int ni = i - 1; ni <= i + 1; ++ni)
      for (int nj = j - 1; nj <= j + 1; ++nj) {
        if (ni < 0 || nj < 0 || ni >= ct.n_l || nj >= ct.n_alpha) continue;
        double u1, v1;
        cameraAt(c.target[k + 1], ct.lOf(ni), ct.alphaOf(nj), u1, v1);
        const double moved = std::hypot(u1 - u0, v1 - v0);
        if (std::fabs(moved - limit) < 1e-6) near_limit = true;
        if (moved > limit || !L.legal(k + 1, ni, nj)) continue;
        const double f4 = f4Of(c.p.f4, c.target, k + 1, ct.lOf(i), ct.alphaOf(j), ct.lOf(ni), ct.alphaOf(nj));
        walk(k + 1, ni, nj,
             cost + stepCost(preferenceAt(c.prefs, (k + 1) * c.p.dt_s, c.p), c.p, ct.lOf(ni), ct.alphaOf(nj), f4));
      }
  };
  walk(0, si, sj, 0.0);
  return best;
}

TEST(Observer, OptimalMatchesAnExhaustiveSearchOnTinyGrids) {
  std::mt19937 rng(4242);
  int cases = 0, solvable = 0, unsolvable = 0, best_first_worse = 0, skipped = 0;
  for (int n = 0; cases < 300; ++n) {
    const TinyCase c = tinyCase(rng, n);
    bool near_limit = false;
    const double best = exhaustiveMinimum(c, near_limit);
    if (near_limit) {
      ++skipped;
      continue;
    }
    ++cases;
    SCOPED_TRACE("case " + std::to_string(n));
    const CameraPlan opt = planOptimal(c.g, c.target, c.p, c.prefs);
    const CameraPlan bf = planBestFirst(c.g, c.target, c.p, c.prefs);
    ASSERT_EQ(opt.found, std::isfinite(best)) << "optimal finds a path exactly when one exists";
    ASSERT_EQ(bf.found, std::isfinite(best)) << "so does best-first (its search is complete)";
    if (!opt.found) {
      EXPECT_EQ(opt.status, CameraStatus::NoPath);
      EXPECT_GE(opt.fail_step, 0);
      ++unsolvable;
      continue;
    }
    ++solvable;
    EXPECT_NEAR(opt.cost.total, best, 1e-9) << "optimal's cost is the exhaustive minimum";
    EXPECT_NEAR(recomputedCost(opt, c.target, c.p, c.prefs), best, 1e-9) << "and so is its path's";
    EXPECT_GE(bf.cost.total, best - 1e-9);
    // The check tells a worse path from the best: best-first's is worse on some cases.
    if (bf.cost.total > best + 1e-9) ++best_first_worse;
  }
  EXPECT_GT(solvable, 40);
  EXPECT_GT(unsolvable, 5);
  EXPECT_GT(best_first_worse, 5) << "cases where a non-optimal path would fail the check";
  std::printf("exhaustive search: %d tiny cases (%d skipped near v_max), %d with a path, %d without; best-first costs "
              "more than the minimum on %d\n",
              cases, skipped, solvable, unsolvable, best_first_worse);
}

TEST(Observer, ThreadedOptimalPlansTheSamePathAsOneThread) {
  // Slices of 31 x 45 = 1,395 cells (> 1,024: the automatic team has more than one member
  // when the machine has more than one hardware thread). The code promises the same path,
  // cost, status and counts of cells for any team; with a distance map the count of exact
  // rays may differ (members can cast the same ray at once), without one it may not.
  std::mt19937 rng(1212);
  ObserverParams p = smallParams();
  p.alpha_step_rad = 5 * M_PI / 180;
  const CTSpace ct = makeCTSpace(1, p);
  ASSERT_GE(ct.n_l * ct.n_alpha, 1024);
  const unsigned hw = std::thread::hardware_concurrency();
  int compared = 0, with_path = 0;
  while (compared < 8) {
    OccupancyGrid g;
    std::vector<TargetState> target;
    if (!randomInstance(rng, g, target) || target.size() < 80) continue;
    if (compared == 7) target.insert(target.begin() + 60, {target[59].u_m + 1.0, target[59].v_m, target[59].heading_rad});  // a jump: no path
    const DistanceMap dm(g, 72, p.l_max_m);
    const bool use_dm = compared % 2 == 1;
    const SightIndex S(g, p.camera_radius_m, use_dm ? &dm : nullptr);
    p.f4 = compared % 3 == 2 ? F4Mode::World : F4Mode::Paper;
    CameraRequest r;
    r.kind = PlannerKind::Optimal, r.sight = &S, r.target = &target, r.params = p;
    r.prefs = {{0, 5, 2.0, 0.3, {1, 2, 1, 1}}, {5, 1e9, 3.0, -0.2, {1, 1, 3, 2}}};
    r.threads = 1;
    const CameraPlan one = planCamera(r);
    EXPECT_EQ(one.threads, 1);
    for (int threads : {2, 3, 0}) {
      SCOPED_TRACE("instance " + std::to_string(compared) + ", threads " + std::to_string(threads));
      r.threads = threads;
      const CameraPlan many = planCamera(r);
      EXPECT_EQ(many.threads, threads ? threads : static_cast<int>(std::max(1u, std::min(4u, hw))));
      ASSERT_EQ(many.status, one.status);
      EXPECT_EQ(many.fail_step, one.fail_step);
      ASSERT_EQ(many.steps.size(), one.steps.size());
      for (std::size_t k = 0; k < one.steps.size(); ++k) {
        EXPECT_EQ(many.steps[k].i, one.steps[k].i);
        EXPECT_EQ(many.steps[k].j, one.steps[k].j);
      }
      EXPECT_EQ(many.cost.total, one.cost.total);
      EXPECT_EQ(many.cells_visited, one.cells_visited);
      EXPECT_EQ(many.legality_checks, one.legality_checks);
      if (!use_dm) {
        EXPECT_EQ(many.exact_los_tests, one.exact_los_tests);
      }
    }
    with_path += one.found;
    ++compared;
  }
  EXPECT_GE(with_path, 5);
  EXPECT_LT(with_path, compared);
}

TEST(Observer, PlanCameraReportsEachStatus) {
  OccupancyGrid g = room(200, 200);
  std::vector<TargetState> target;
  for (int k = 0; k < 150; ++k) target.push_back({3.0 + 0.08 * k, 10.0 + 2 * std::sin(0.03 * k), std::atan(0.75 * std::cos(0.03 * k))});
  const ObserverParams p = smallParams();
  const SightIndex S(g, p.camera_radius_m);
  auto request = [&](PlannerKind kind) {
    CameraRequest r;
    r.kind = kind, r.sight = &S, r.target = &target, r.params = p;
    r.prefs = {{0, 1e9, 3.0, 0.0, {1, 1, 10, 1}}};
    return r;
  };
  const PlannerKind kinds[] = {PlannerKind::BestFirst, PlannerKind::Optimal, PlannerKind::Reactive};
  // Found, by every planner, the same as the old entry points.
  for (PlannerKind kind : kinds) {
    const CameraPlan plan = planCamera(request(kind));
    EXPECT_EQ(plan.status, CameraStatus::Found);
    EXPECT_TRUE(plan.found);
    EXPECT_EQ(plan.kind, kind);
    ASSERT_EQ(plan.steps.size(), target.size());
    const CameraPlan old = kind == PlannerKind::BestFirst ? planBestFirst(S, target, p, request(kind).prefs)
                           : kind == PlannerKind::Optimal ? planOptimal(S, target, p, request(kind).prefs)
                                                          : planReactive(g, target, p, request(kind).prefs);
    EXPECT_EQ(old.cost.total, plan.cost.total);
  }
  // A single distance and a single angle (camera.distance min = max is a valid tour): f2
  // and f3 are 0, not 0 / 0, and so is the paper's f4 (no move); the world's f4 still counts.
  for (PlannerKind kind : {PlannerKind::BestFirst, PlannerKind::Optimal}) {
    CameraRequest r = request(kind);
    r.params.l_min_m = r.params.l_max_m = r.params.start_l_m = 2.0;
    r.params.alpha_range_rad = 0;
    CameraPlan plan = planCamera(r);
    ASSERT_EQ(plan.status, CameraStatus::Found);
    EXPECT_EQ(plan.cost.total, 0.0);
    r.params.f4 = F4Mode::World;
    plan = planCamera(r);
    ASSERT_EQ(plan.status, CameraStatus::Found);
    EXPECT_GT(plan.cost.total, 0.0);
    EXPECT_TRUE(std::isfinite(plan.cost.total));
    EXPECT_EQ(plan.cost.f2 + plan.cost.f3, 0.0);
  }
  // NoPath: the guide jumps 2 m (no legal move at 2 m/s) at step 50; and no legal start.
  {
    std::vector<TargetState> jump = target;
    for (std::size_t k = 50; k < jump.size(); ++k) jump[k].u_m += 2.0;
    for (PlannerKind kind : {PlannerKind::BestFirst, PlannerKind::Optimal}) {
      CameraRequest r = request(kind);
      r.target = &jump;
      const CameraPlan plan = planCamera(r);
      EXPECT_EQ(plan.status, CameraStatus::NoPath);
      EXPECT_FALSE(plan.found);
      EXPECT_EQ(plan.fail_step, 50);
      EXPECT_TRUE(plan.steps.empty());
    }
    OccupancyGrid walled = g;
    block(walled, 0, 0, 199, 99);  // everything below v = 10 m
    block(walled, 0, 101, 199, 199);  // and above v = 10.1 m: the guide sees nothing
    const SightIndex W(walled, p.camera_radius_m);
    for (PlannerKind kind : {PlannerKind::BestFirst, PlannerKind::Optimal}) {
      CameraRequest r = request(kind);
      r.sight = &W;
      const CameraPlan plan = planCamera(r);
      EXPECT_EQ(plan.status, CameraStatus::NoPath);
      EXPECT_EQ(plan.fail_step, 0);
    }
  }
  // BudgetExhausted: expansions (best-first), evaluated cells (optimal), the clock.
  {
    const CameraPlan full = planCamera(request(PlannerKind::BestFirst));
    CameraRequest r = request(PlannerKind::BestFirst);
    r.max_nodes = full.cells_visited;  // exactly enough
    EXPECT_EQ(planCamera(r).status, CameraStatus::Found);
    r.max_nodes = full.cells_visited - 1;
    CameraPlan cut = planCamera(r);
    EXPECT_EQ(cut.status, CameraStatus::BudgetExhausted);
    EXPECT_FALSE(cut.found);
    EXPECT_EQ(cut.cells_visited, r.max_nodes);
    EXPECT_EQ(cut.fail_step, static_cast<int>(target.size()) - 1) << "the last slice was never reached";
    r.max_nodes = full.cells_visited / 2;
    cut = planCamera(r);
    EXPECT_EQ(cut.status, CameraStatus::BudgetExhausted);
    EXPECT_EQ(cut.cells_visited, r.max_nodes);
    EXPECT_GT(cut.fail_step, 0);
    EXPECT_LE(cut.fail_step, static_cast<int>(target.size()) - 1);
    EXPECT_TRUE(cut.steps.empty());

    const CameraPlan opt = planCamera(request(PlannerKind::Optimal));
    ASSERT_TRUE(opt.found);
    CameraRequest o = request(PlannerKind::Optimal);
    o.max_nodes = opt.legality_checks / 3;
    cut = planCamera(o);
    EXPECT_EQ(cut.status, CameraStatus::BudgetExhausted);
    EXPECT_LE(cut.legality_checks, o.max_nodes);
    EXPECT_GT(cut.legality_checks, o.max_nodes / 2);
    EXPECT_GT(cut.fail_step, 0);
    EXPECT_LT(cut.fail_step, static_cast<int>(target.size()));

    for (PlannerKind kind : {PlannerKind::BestFirst, PlannerKind::Optimal}) {
      CameraRequest t = request(kind);
      t.time_budget_s = 1e-9;  // spent before the first check
      cut = planCamera(t);
      EXPECT_EQ(cut.status, CameraStatus::BudgetExhausted);
      EXPECT_EQ(cut.fail_step, 1);
      t.time_budget_s = 1e6;
      EXPECT_EQ(planCamera(t).status, CameraStatus::Found);
    }
  }
  // TooLarge: 5,000 steps x 1,000 distances x 1,001 angles > 2^32 cells; an axis too long.
  {
    std::vector<TargetState> many(5000, target[0]);
    CameraRequest r = request(PlannerKind::Optimal);
    r.target = &many;
    r.params.l_min_m = 0.1, r.params.l_max_m = 100.0, r.params.l_step_m = 0.1;
    r.params.alpha_range_rad = M_PI, r.params.alpha_step_rad = M_PI / 500;
    for (PlannerKind kind : {PlannerKind::BestFirst, PlannerKind::Optimal}) {
      r.kind = kind;
      const CameraPlan plan = planCamera(r);
      EXPECT_EQ(plan.status, CameraStatus::TooLarge);
      EXPECT_FALSE(plan.found);
      EXPECT_EQ(plan.fail_step, -1);
      EXPECT_NE(plan.message.find("cells"), std::string::npos) << plan.message;
    }
    r.target = &target;
    r.params = p;
    r.params.alpha_step_rad = 1e-6;
    EXPECT_EQ(planCamera(r).status, CameraStatus::TooLarge);
  }
  // BadRequest: each on its own.
  {
    const std::vector<TargetState> none;
    std::vector<TargetState> nan_target = target;
    nan_target[7].v_m = std::nan("");
    const SightIndex other(g, 0.3);
    const std::vector<std::pair<std::string, std::function<void(CameraRequest&)>>> bad = {
        {"sight", [](CameraRequest& r) { r.sight = nullptr; }},
        {"trajectory", [](CameraRequest& r) { r.target = nullptr; }},
        {"no time step", [&](CameraRequest& r) { r.target = &none; }},
        {"guide state 7", [&](CameraRequest& r) { r.target = &nan_target; }},
        {"l_step_m", [](CameraRequest& r) { r.params.l_step_m = 0; }},
        {"l_max_m", [](CameraRequest& r) { r.params.l_max_m = 0.5; }},
        {"alpha_range_rad", [](CameraRequest& r) { r.params.alpha_range_rad = 4; }},
        {"v_max_mps", [](CameraRequest& r) { r.params.v_max_mps = -1; }},
        {"dt_s", [](CameraRequest& r) { r.params.dt_s = 0; }},
        {"threads", [](CameraRequest& r) { r.threads = -1; }},
        {"time_budget_s", [](CameraRequest& r) { r.time_budget_s = -1; }},
        {"w3", [](CameraRequest& r) { r.prefs[0].w[2] = -0.5; }},
        {"camera radius", [&](CameraRequest& r) { r.sight = &other; }},
    };
    for (PlannerKind kind : kinds)
      for (const auto& [what, spoil] : bad) {
        SCOPED_TRACE(what);
        CameraRequest r = request(kind);
        spoil(r);
        const CameraPlan plan = planCamera(r);
        EXPECT_EQ(plan.status, CameraStatus::BadRequest);
        EXPECT_FALSE(plan.found);
        EXPECT_EQ(plan.fail_step, -1);
        EXPECT_NE(plan.message.find(what), std::string::npos) << plan.message;
        EXPECT_TRUE(plan.steps.empty());
      }
  }
  EXPECT_STREQ(toString(CameraStatus::BudgetExhausted), "budget exhausted");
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

TEST(ExactRays, PlansAreTheSameAsWithSegmentTestsAndNeedFewerOfThem) {
  // Without a distance map (a plant too large for one), one exact ray from the guide per
  // (step, alpha) decides every distance on it; the plans must not change.
  std::mt19937 rng(77);
  const ObserverParams p = smallParams();
  int compared = 0;
  std::size_t rays = 0, segments = 0;
  while (compared < 20) {
    OccupancyGrid g;
    std::vector<TargetState> target;
    if (!randomInstance(rng, g, target)) continue;
    SightIndex by_segments(g, p.camera_radius_m), by_rays(g, p.camera_radius_m);
    by_rays.setExactRays(true);
    ASSERT_FALSE(by_segments.exactRays());
    ASSERT_TRUE(by_rays.exactRays());
    for (PlannerKind kind : {PlannerKind::BestFirst, PlannerKind::Optimal}) {
      CameraRequest req;
      req.kind = kind, req.target = &target, req.params = p;
      req.sight = &by_segments;
      const CameraPlan a = planCamera(req);
      req.sight = &by_rays;
      const CameraPlan b = planCamera(req);
      ASSERT_EQ(a.found, b.found);
      ASSERT_EQ(a.steps.size(), b.steps.size());
      for (std::size_t k = 0; k < a.steps.size(); ++k) {
        EXPECT_EQ(a.steps[k].i, b.steps[k].i) << "step " << k;
        EXPECT_EQ(a.steps[k].j, b.steps[k].j) << "step " << k;
      }
      EXPECT_EQ(a.cells_visited, b.cells_visited);
      segments += a.exact_los_tests, rays += b.exact_los_tests;
    }
    ++compared;
  }
  EXPECT_LT(rays * 2, segments) << "rays should serve most distances";
  std::printf("exact rays: %zu rays against %zu segment tests\n", rays, segments);
}

}  // namespace
}  // namespace tourgen
