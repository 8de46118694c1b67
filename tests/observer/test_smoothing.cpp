// The smoothing stage (issue 14): on 200 random instances the smoothed path passes the exact
// audit and the test's own checks of every step, move and position between steps; a path
// with nothing to smooth comes back as it was (the solver's exactness); a zigzag is damped;
// a door the camera must thread degrades to the plan there and stays legal; the motion
// figures on paths whose figures are known; the look direction stays in the frame; a plan
// with height levels over a hall is smoothed in 3D and stays legal in the height columns.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "layout/synthetic.h"
#include "tourgen/layout/audit.h"
#include "tourgen/layout/height_columns.h"
#include "tourgen/observer/observer.h"
#include "tourgen/observer/smoothing.h"
#include "tourgen/observer/speed_limit.h"
#include "observer/random_instances.h"
#include "observer/height_hall.h"
#include "observer/small_instances.h"

namespace tourgen {
namespace {

using test::block;
using test::cameraAt;
using test::randomInstance;
using test::room;
using test::smallParams;

/// The camera inside move k - 1 -> k at fraction f as the frames interpolate it (l, alpha
/// linearly in the guide's frame, the guide linearly between its states), written here.
void between(const std::vector<TargetState>& target, const std::vector<CameraStep>& c, int k, double f, double& u,
             double& v, double& gu, double& gv) {
  const TargetState &g0 = target[k - 1], &g1 = target[k];
  gu = g0.u_m + (g1.u_m - g0.u_m) * f, gv = g0.v_m + (g1.v_m - g0.v_m) * f;
  const double h = g0.heading_rad + std::remainder(g1.heading_rad - g0.heading_rad, 2 * M_PI) * f;
  const double l = c[k - 1].l_m + (c[k].l_m - c[k - 1].l_m) * f;
  const double a = c[k - 1].alpha_rad + (c[k].alpha_rad - c[k - 1].alpha_rad) * f;
  u = gu + l * std::cos(h + M_PI + a), v = gv + l * std::sin(h + M_PI + a);
}

/// The test's own check of a smoothed path against the plan it came from, with the sight
/// index's tests (not the smoother's code): ranges, camera disk, line of sight, v_max, and
/// `samples` positions inside each move, interpolated as the frames do (l, alpha linearly
/// in the guide's frame), and with fps > 0 every frame's own time (frame n at n / fps s, its
/// fraction in the move from its time, computed here). A move between two steps that are the
/// plan's own may fail inside only where the plan's own move does too. Returns the number of
/// failures (0: legal).
int checkPath(const SightIndex& S, const std::vector<TargetState>& target, const ObserverParams& p,
              const CameraPlan& raw, const CameraPlan& smooth, int samples, std::string* first = nullptr,
              double fps = 0) {
  int failures = 0;
  auto fail = [&](const std::string& why) {
    if (failures++ == 0 && first) *first = why;
  };
  auto clear = [&](double u, double v, double gu, double gv) { return S.cameraFree(u, v) && S.lineOfSight(u, v, gu, gv); };
  auto inside = [&](const std::vector<CameraStep>& c, int k, double f, double& u, double& v, double& gu, double& gv) {
    between(target, c, k, f, u, v, gu, gv);
  };
  const std::vector<CameraStep>& c = smooth.steps;
  if (c.size() != target.size()) {
    fail("steps");
    return failures;
  }
  for (std::size_t k = 0; k < c.size(); ++k) {
    const CameraStep& s = c[k];
    double u, v;
    cameraAt(target[k], s.l_m, s.alpha_rad, u, v);
    if (std::hypot(u - s.u_m, v - s.v_m) > 1e-9) fail("step " + std::to_string(k) + ": u, v not from l, alpha");
    if (s.l_m < p.l_min_m - 1e-9 || s.l_m > p.l_max_m + 1e-9 || std::fabs(s.alpha_rad) > p.alpha_range_rad + 1e-9)
      fail("step " + std::to_string(k) + ": out of CT''s ranges");
    if (!clear(s.u_m, s.v_m, target[k].u_m, target[k].v_m)) fail("step " + std::to_string(k) + ": not legal");
    if (k == 0) continue;
    if (!moveWithinLimit(s.u_m - c[k - 1].u_m, s.v_m - c[k - 1].v_m, stepLimit_m(p.v_max_mps, p.dt_s)))
      fail("move " + std::to_string(k) + ": faster than v_max");
    auto same = [&](std::size_t q) { return c[q].l_m == raw.steps[q].l_m && c[q].alpha_rad == raw.steps[q].alpha_rad; };
    // The fractions checked inside the move: the samples, and the frames that fall in it.
    std::vector<double> at;
    for (int q = 1; q <= samples; ++q) at.push_back(double(q) / (samples + 1));
    for (int n = 0; fps > 0 && n / fps < k * p.dt_s; ++n) {
      const double f = n / fps / p.dt_s - (k - 1.0);
      if (f > 1e-12 && f < 1 - 1e-12) at.push_back(f);
    }
    bool raw_clear = true;
    for (std::size_t q = 0; q < at.size() && same(k) && same(k - 1); ++q) {
      double gu, gv;
      inside(raw.steps, static_cast<int>(k), at[q], u, v, gu, gv);
      raw_clear = raw_clear && clear(u, v, gu, gv);
    }
    for (const double f : at) {
      double gu, gv;
      inside(c, static_cast<int>(k), f, u, v, gu, gv);
      if (!clear(u, v, gu, gv) && !(same(k) && same(k - 1) && !raw_clear))
        fail("move " + std::to_string(k) + ": not legal between its steps at fraction " + std::to_string(f));
    }
  }
  return failures;
}

TEST(Smoothing, TwoHundredRandomInstancesPassTheExactAuditAndEveryCheckBetweenSteps) {
  std::mt19937 rng(1414);
  int instances = 0, over_cost = 0, pinned_total = 0;
  double raw_rms = 0, smooth_rms = 0, worst_cost = 0;
  std::vector<double> ratios;
  while (instances < 200) {
    OccupancyGrid g;
    std::vector<TargetState> target;
    if (!randomInstance(rng, 120, 150, g, target)) continue;
    ObserverParams p = smallParams();
    p.alpha_step_rad = 4 * M_PI / 180;
    p.f4 = instances % 2 ? F4Mode::World : F4Mode::Paper;
    const SightIndex S(g, p.camera_radius_m);
    ViewPreference pref;
    pref.l0_m = 2.0, pref.alpha0_rad = 0;
    const std::vector<ViewPreference> prefs{pref};
    const bool optimal = instances % 3 == 0;
    const CameraPlan raw = optimal ? planOptimal(S, target, p, prefs) : planBestFirst(S, target, p, prefs);
    if (!raw.found) continue;
    ++instances;
    SCOPED_TRACE("instance " + std::to_string(instances));
    CameraPlan smooth = raw;
    const ObstacleAudit exact(g);
    SmoothingParams sp;
    const SmoothingReport rep = smoothCameraPath(smooth, S, target, p, prefs, sp, &exact);
    ASSERT_TRUE(rep.smoothed) << rep.message;
    EXPECT_EQ(smooth.steps[0].u_m, raw.steps[0].u_m);  // the start stays
    EXPECT_EQ(smooth.steps[0].v_m, raw.steps[0].v_m);
    auditCameraPlan(g, target, p, smooth);
    EXPECT_EQ(smooth.occluded_steps, 0);
    EXPECT_EQ(smooth.vmax_violations, 0);
    std::string why;
    EXPECT_EQ(checkPath(S, target, p, raw, smooth, sp.samples_per_step, &why), 0) << why;
    raw_rms += cameraMotion(raw.steps, target, p.dt_s).accel_rms_mps2;
    smooth_rms += cameraMotion(smooth.steps, target, p.dt_s).accel_rms_mps2;
    const double ratio = raw.cost.total > 0 ? smooth.cost.total / raw.cost.total : 1;
    ratios.push_back(ratio);
    over_cost += ratio > 1.10;
    worst_cost = std::max(worst_cost, ratio);
    pinned_total += rep.pinned_steps;
    if (::testing::Test::HasFatalFailure()) return;
  }
  std::sort(ratios.begin(), ratios.end());
  std::printf("smoothing on %d random instances: mean acceleration RMS %.2f -> %.2f m/s^2; cost ratio median %.3f, "
              "90th percentile %.3f, worst %.3f, %d above 1.10; %d steps pinned in all\n",
              instances, raw_rms / instances, smooth_rms / instances, ratios[ratios.size() / 2],
              ratios[ratios.size() * 9 / 10], worst_cost, over_cost, pinned_total);
  EXPECT_LT(smooth_rms, 0.5 * raw_rms);  // smoothing is not a no-op
}

TEST(Smoothing, AtTwentyFiveFramesASecondEveryFramesOwnTimeIsChecked) {
  // At 25 fps and dt 0.1 s a step holds 2.5 frames: the frames fall at fractions 0.2, 0.4,
  // 0.6, 0.8 of the moves, which no evenly spaced samples (samplesBetweenSteps: 5, at sixths)
  // hold. The test's own check at every frame's time: legal wherever the plan's own move is.
  std::mt19937 rng(2525);
  const double fps = 25;
  int instances = 0, pinned = 0;
  while (instances < 200) {
    OccupancyGrid g;
    std::vector<TargetState> target;
    if (!randomInstance(rng, 120, 150, g, target)) continue;
    ObserverParams p = smallParams();
    p.alpha_step_rad = 4 * M_PI / 180;
    p.f4 = instances % 2 ? F4Mode::World : F4Mode::Paper;
    const SightIndex S(g, p.camera_radius_m);
    const CameraPlan raw = instances % 3 == 0 ? planOptimal(S, target, p, {}) : planBestFirst(S, target, p, {});
    if (!raw.found) continue;
    ++instances;
    SCOPED_TRACE("instance " + std::to_string(instances));
    CameraPlan smooth = raw;
    SmoothingParams sp;
    sp.samples_per_step = samplesBetweenSteps(fps, p.dt_s);
    sp.frame_rate_fps = fps;
    const SmoothingReport rep = smoothCameraPath(smooth, S, target, p, {}, sp);
    ASSERT_TRUE(rep.smoothed) << rep.message;
    pinned += rep.pinned_steps;
    std::string why;
    EXPECT_EQ(checkPath(S, target, p, raw, smooth, sp.samples_per_step, &why, fps), 0) << why;
    if (::testing::Test::HasFatalFailure()) return;
  }
  std::printf("smoothing at %.0f fps on %d random instances: every frame legal where the plan's is; %d steps pinned\n", fps,
              instances, pinned);
}

/// A hand-made plan: every step at CT'' cell (i, j).
CameraPlan planAt(const std::vector<TargetState>& target, const ObserverParams& p, const std::vector<int>& i,
                  const std::vector<int>& j) {
  const CTSpace ct = makeCTSpace(static_cast<int>(target.size()), p);
  CameraPlan plan;
  plan.status = CameraStatus::Found, plan.found = true, plan.kind = PlannerKind::BestFirst;
  for (std::size_t k = 0; k < target.size(); ++k) {
    CameraStep s;
    s.i = i[k], s.j = j[k], s.l_m = ct.lOf(s.i), s.alpha_rad = ct.alphaOf(s.j);
    cameraAt(target[k], s.l_m, s.alpha_rad, s.u_m, s.v_m);
    plan.steps.push_back(s);
  }
  return plan;
}

/// A guide walking straight along +u at `speed` from (u0, v0).
std::vector<TargetState> straightWalk(int steps, double u0, double v0, double speed, double dt) {
  std::vector<TargetState> t;
  for (int k = 0; k < steps; ++k) t.push_back({u0 + speed * dt * k, v0, 0.0});
  return t;
}

TEST(Smoothing, APathWithNothingToSmoothComesBackAsItWas) {
  // Constant speed on a line, the camera at a fixed (l, alpha): no acceleration, no jerk, no
  // motion in the guide's frame, on the plan: the least-squares optimum is the plan itself.
  const OccupancyGrid g = room(200, 80);
  const ObserverParams p = smallParams();
  const std::vector<TargetState> target = straightWalk(80, 6.0, 4.0, 1.0, p.dt_s);
  const CameraPlan raw = planAt(target, p, std::vector<int>(80, 10), std::vector<int>(80, 11));
  const SightIndex S(g, p.camera_radius_m);
  CameraPlan smooth = raw;
  const SmoothingReport rep = smoothCameraPath(smooth, S, target, p, {}, SmoothingParams{});
  ASSERT_TRUE(rep.smoothed) << rep.message;
  EXPECT_EQ(rep.rounds, 1);
  for (std::size_t k = 0; k < raw.steps.size(); ++k) {
    EXPECT_NEAR(smooth.steps[k].u_m, raw.steps[k].u_m, 1e-7) << k;
    EXPECT_NEAR(smooth.steps[k].v_m, raw.steps[k].v_m, 1e-7) << k;
  }
}

TEST(Smoothing, AZigzagIsDampedAndStaysLegal) {
  // In an open room the plan swings alpha by one grid step every step: the shake of issue 14.
  const OccupancyGrid g = room(200, 100);
  ObserverParams p = smallParams();
  p.alpha_step_rad = 4 * M_PI / 180;
  const std::vector<TargetState> target = straightWalk(100, 6.0, 5.0, 1.0, p.dt_s);
  const CTSpace ct = makeCTSpace(100, p);
  std::vector<int> i(100, 10), j(100);
  for (int k = 0; k < 100; ++k) j[k] = ct.n_half + (k % 2);
  const CameraPlan raw = planAt(target, p, i, j);
  const SightIndex S(g, p.camera_radius_m);
  CameraPlan smooth = raw;
  const SmoothingReport rep = smoothCameraPath(smooth, S, target, p, {}, SmoothingParams{});
  ASSERT_TRUE(rep.smoothed) << rep.message;
  const CameraMotion before = cameraMotion(raw.steps, target, p.dt_s), after = cameraMotion(smooth.steps, target, p.dt_s);
  EXPECT_GT(before.accel_rms_mps2, 10.0);  // the zigzag: 0.14 m sideways each step
  EXPECT_LT(after.accel_rms_mps2, 0.1 * before.accel_rms_mps2);
  EXPECT_LE(after.accel_max_mps2, 3.0);
  EXPECT_GT(before.reversals, 40);
  EXPECT_EQ(after.reversals, 0);
  EXPECT_EQ(checkPath(S, target, p, raw, smooth, 4), 0);
}

TEST(Smoothing, AFrameBetweenTheSamplesIsCheckedAtItsOwnTime) {
  // At 25 fps and dt 0.1 s the frames fall at 0.2, 0.4, 0.6, 0.8 of the moves, the samples
  // (samplesBetweenSteps: 5) at sixths. A zigzag plan behind a guide walking diagonally is
  // smoothed in an open room; then a pillar's corner is put where the smoothed camera's disk
  // touches it only at the frame at 0.4 of one move (not at its steps or samples, nor
  // anywhere on the plan). The smoother must see that frame and keep it legal.
  const double fps = 25, heading = M_PI / 4;
  OccupancyGrid g = room(300, 300);
  ObserverParams p = smallParams();
  p.alpha_step_rad = 2 * M_PI / 180, p.v_max_mps = 4.0, p.camera_radius_m = 0.05;
  std::vector<TargetState> target;
  for (int k = 0; k < 100; ++k) target.push_back({5 + 0.18 * k * std::cos(heading), 5 + 0.18 * k * std::sin(heading), heading});
  const CTSpace ct = makeCTSpace(100, p);
  std::vector<int> i(100, 10), j(100);
  for (int k = 0; k < 100; ++k) j[k] = ct.n_half + (k % 2);
  const CameraPlan raw = planAt(target, p, i, j);
  SmoothingParams sp;
  sp.samples_per_step = samplesBetweenSteps(fps, p.dt_s);
  sp.frame_rate_fps = fps;
  ASSERT_EQ(sp.samples_per_step, 5);
  CameraPlan open = raw;
  ASSERT_TRUE(smoothCameraPath(open, SightIndex(g, p.camera_radius_m), target, p, {}, sp).smoothed);
  // The frame at t = 5.04 s: 0.4 of the move 50 -> 51 (alpha 0 -> 2 deg: the plan is nearer
  // the guide's line there than the smoothed path, which the pillar stands outside of).
  const int k = 51;
  const double f = (126 / fps) / p.dt_s - (k - 1);
  ASSERT_NEAR(f, 0.4, 1e-9);
  double pu, pv, gu, gv;
  between(target, open.steps, k, f, pu, pv, gu, gv);
  // The pillar: a cell whose top-left corner lies 0.05 m - 0.3 mm from the frame's camera on
  // its outer side (-n, n the left normal of the walk), the grid shifted to put it there.
  const double nu = -std::sin(heading), nv = std::cos(heading), d = p.camera_radius_m - 3e-4;
  const double cu = pu - d * nu, cv = pv - d * nv;
  const int ic = static_cast<int>(std::floor(cu / g.cell_m)), jc = static_cast<int>(std::floor(cv / g.cell_m));
  g.origin_u_m = cu - ic * g.cell_m, g.origin_v_m = cv - jc * g.cell_m;
  block(g, ic, jc - 1, ic, jc - 1);
  const SightIndex S(g, p.camera_radius_m);
  // What the construction promises: the frame's camera is illegal, the smoothed steps and
  // samples of every move are legal, and so is the plan at every sample and frame.
  auto clear = [&](double u, double v, double tu, double tv) { return S.cameraFree(u, v) && S.lineOfSight(u, v, tu, tv); };
  ASSERT_FALSE(S.cameraFree(pu, pv));
  for (int m = 1; m < 100; ++m) {
    ASSERT_TRUE(clear(open.steps[m].u_m, open.steps[m].v_m, target[m].u_m, target[m].v_m)) << m;
    for (int q = 1; q <= 5; ++q) {
      double u, v;
      between(target, open.steps, m, q / 6.0, u, v, gu, gv);
      ASSERT_TRUE(clear(u, v, gu, gv)) << m << " " << q;
    }
  }
  std::string raw_why;
  ASSERT_EQ(checkPath(S, target, p, raw, raw, 5, &raw_why, fps), 0) << "the plan is legal at every frame: " << raw_why;
  CameraPlan smooth = raw;
  const SmoothingReport rep = smoothCameraPath(smooth, S, target, p, {}, sp);
  ASSERT_TRUE(rep.smoothed) << rep.message;
  std::string why;
  EXPECT_EQ(checkPath(S, target, p, raw, smooth, 5, &why, fps), 0) << why;
  EXPECT_GT(rep.pulled_steps + rep.pinned_steps, 1) << "pulled back at the frame";
}

TEST(Smoothing, ADoorTheCameraMustThreadDegradesToThePlanThereAndStaysLegal) {
  // A wall across the room with a door 0.8 m wide (the camera's disk is 0.6 m): the guide
  // walks through; behind it, the camera must pass the door too, where no smoothed line
  // through the doorway stays clear, so the path is pulled towards (or pinned at) the plan's
  // steps there, and stays legal.
  OccupancyGrid g = room(160, 60);
  block(g, 80, 1, 81, 25);
  block(g, 80, 34, 81, 58);  // the door: rows 26..33
  ObserverParams p = smallParams();
  p.l_min_m = 0.6, p.alpha_step_rad = 4 * M_PI / 180, p.start_l_m = 1.2, p.camera_radius_m = 0.3;
  // Through the door, then at once round to the side: the camera, still behind, must come
  // through the door while the guide turns away from it.
  const std::vector<TargetState> target = test::walk(g, {3.0, 3.0}, {{9.0, 3.0}, {9.0, 5.5}}, 400, 1.0);
  ASSERT_GT(target.size(), 50u);
  const SightIndex S(g, p.camera_radius_m);
  ViewPreference pref;
  pref.l0_m = 1.2, pref.alpha0_rad = 0;
  const std::vector<ViewPreference> prefs{pref};
  const CameraPlan raw = planBestFirst(S, target, p, prefs);
  ASSERT_TRUE(raw.found);
  CameraPlan smooth = raw;
  const ObstacleAudit exact(g);
  const SmoothingReport rep = smoothCameraPath(smooth, S, target, p, prefs, SmoothingParams{}, &exact);
  ASSERT_TRUE(rep.smoothed) << rep.message;
  auditCameraPlan(g, target, p, smooth);
  EXPECT_EQ(smooth.occluded_steps, 0);
  EXPECT_EQ(smooth.vmax_violations, 0);
  std::string why;
  EXPECT_EQ(checkPath(S, target, p, raw, smooth, 4, &why), 0) << why;
  // The checks had to pull the path back (the smoothed line cut the door's jamb), and the
  // path is still smoothed away from the door.
  double elsewhere = 0;
  for (std::size_t k = 0; k < raw.steps.size(); ++k)
    if (std::fabs(raw.steps[k].u_m - 8.1) > 1.0)
      elsewhere = std::max(elsewhere, std::hypot(smooth.steps[k].u_m - raw.steps[k].u_m, smooth.steps[k].v_m - raw.steps[k].v_m));
  EXPECT_GT(rep.pulled_steps + rep.pinned_steps, 1);
  EXPECT_GT(elsewhere, 0.01) << "nothing was smoothed";
}

TEST(Smoothing, AnObstacleTipBehindAPivotingGuideIsPassedSmoothlyNotAlongThePlansV) {
  // Issue 31 (item 12), as in the paper scenario at t = 19.7 s: the guide pivots in place, 3
  // degrees a step, and a thin obstacle stands 1.63-2.53 m behind it where l0 = 2 m (w2 = 10)
  // holds the camera. The plan dips l 2.0 -> 1.5 -> 2.0 one cell a step round the obstacle's
  // tip (a V, 19.6 m/s^2 at its bottom). The smoothed path rounds the V and so cuts the tip;
  // pulled back only towards the plan, it came back to the V's cells (16.0 m/s^2 here). A
  // legal path that passes the tip nearer the guide is smooth: the smoother must find it.
  OccupancyGrid g = room(240, 240);
  g.cell_m = 0.05, g.origin_u_m = -0.025, g.origin_v_m = -0.03;
  block(g, 120, 70, 120, 87);  // u 5.975-6.025 m, v 3.47-4.37 m: behind the guide when it faces +v
  ObserverParams p = smallParams();
  p.alpha_step_rad = 3 * M_PI / 180, p.camera_radius_m = 0.05;
  const int T = 100;
  std::vector<TargetState> target;
  for (int k = 0; k < T; ++k) target.push_back({6.0, 6.0, std::clamp(k - 19, 0, 60) * 3 * M_PI / 180});
  const SightIndex S(g, p.camera_radius_m);
  const CTSpace ct = makeCTSpace(T, p);
  // The plan: at each step the longest l up to 2 m straight behind (alpha 0) with every
  // shorter one legal too, then at most one cell more a step away from a shorter one (the
  // planners' V).
  std::vector<int> need(T, -1), i(T), j(T, ct.n_half);
  for (int k = 0; k < T; ++k)
    for (int q = 0; q <= 10; ++q) {
      double u, v;
      cameraAt(target[k], ct.lOf(q), 0.0, u, v);
      if (!S.cameraFree(u, v) || !S.lineOfSight(u, v, target[k].u_m, target[k].v_m)) break;
      need[k] = q;  // every l from l_min up to this one is legal
    }
  for (int k = 0; k < T; ++k) {
    i[k] = 10;
    for (int m = 0; m < T; ++m) i[k] = std::min(i[k], need[m] + std::abs(k - m));
  }
  ASSERT_EQ(*std::min_element(i.begin(), i.end()), 5) << "the V reaches l = 1.5 m";
  ASSERT_EQ(std::count(i.begin(), i.end(), 5), 1) << "at one step";
  const CameraPlan raw = planAt(target, p, i, j);
  std::string raw_why;
  ASSERT_EQ(checkPath(S, target, p, raw, raw, 4, &raw_why), 0) << "the plan is legal: " << raw_why;
  for (int k = 1; k < T; ++k)  // and clear between its steps too (checkPath excuses the plan's own moves)
    for (int q = 1; q <= 4; ++q) {
      double u, v, gu, gv;
      between(target, raw.steps, k, q / 5.0, u, v, gu, gv);
      ASSERT_TRUE(S.cameraFree(u, v) && S.lineOfSight(u, v, gu, gv)) << "the plan's move " << k << " at " << q / 5.0;
    }
  ViewPreference pref;
  pref.l0_m = 2.0, pref.alpha0_rad = 0, pref.w[1] = 10;
  const std::vector<ViewPreference> prefs{pref};
  CameraPlan smooth = raw;
  const ObstacleAudit exact(g);
  const SmoothingParams sp;
  const SmoothingReport rep = smoothCameraPath(smooth, S, target, p, prefs, sp, &exact);
  ASSERT_TRUE(rep.smoothed) << rep.message;
  std::string why;
  EXPECT_EQ(checkPath(S, target, p, raw, smooth, 4, &why), 0) << why;
  auditCameraPlan(g, target, p, smooth);
  EXPECT_EQ(smooth.occluded_steps, 0);
  EXPECT_EQ(smooth.vmax_violations, 0);
  const CameraMotion before = cameraMotion(raw.steps, target, p.dt_s), after = cameraMotion(smooth.steps, target, p.dt_s);
  EXPECT_GT(before.accel_max_mps2, 15.0);
  EXPECT_LE(after.accel_max_mps2, sp.max_accel_mps2);
  EXPECT_EQ(after.reversals, 0);
  EXPECT_GT(rep.pushed_steps, 0) << "the path was pushed away from the tip, not only pulled to the plan";
}

TEST(Smoothing, MotionFiguresOfPathsWhoseFiguresAreKnown) {
  const double dt = 0.1;
  std::vector<TargetState> target;
  std::vector<CameraStep> s;
  for (int k = 0; k < 50; ++k) {  // constant acceleration 2 m/s^2 along u, the guide 1 m ahead
    CameraStep c;
    const double t = k * dt;
    c.u_m = t * t, c.v_m = 0;
    s.push_back(c);
    target.push_back({c.u_m + 1, 0, 0});
  }
  CameraMotion m = cameraMotion(s, target, dt);
  EXPECT_NEAR(m.accel_rms_mps2, 2.0, 1e-9);
  EXPECT_NEAR(m.accel_max_mps2, 2.0, 1e-9);
  EXPECT_NEAR(m.jerk_max_mps3, 0.0, 1e-6);
  EXPECT_NEAR(m.speed_max_mps, 2 * 4.9 - 0.1, 1e-9);  // (u(4.9) - u(4.8)) / dt
  EXPECT_EQ(m.reversals, 0);
  EXPECT_NEAR(m.yaw_rate_max_dps, 0.0, 1e-9);
  // Back and forth by 0.05 m a step (0.5 m/s): every step reverses; just above
  // kReversalSpeedMps every step counts, just below none.
  for (double amp : {0.05, 1.02 * kReversalSpeedMps * dt, 0.98 * kReversalSpeedMps * dt}) {
    for (int k = 0; k < 50; ++k) s[k].u_m = (k % 2) * amp, target[k] = {s[k].u_m, 2.0, 0};
    m = cameraMotion(s, target, dt);
    EXPECT_EQ(m.reversals, amp > kReversalSpeedMps * dt ? 48 : 0) << amp;
  }
}

TEST(Smoothing, TheLookDirectionStaysInTheFrameAndEndsOnTheFraming) {
  // The guide passes close by a standing camera: the direction to it swings fast.
  std::vector<TargetState> target;
  CameraPlan plan;
  plan.found = true, plan.status = CameraStatus::Found;
  for (int k = 0; k < 120; ++k) {
    target.push_back({-3.0 + 0.05 * std::min(k, 100), 1.0, 0});
    CameraStep c;
    c.u_m = 0, c.v_m = 0;
    plan.steps.push_back(c);
  }
  const double max_beta = 0.3, framing = 0.1;
  dampViewAngles(plan, target, 0.1, max_beta, 0.8, framing, 90 * M_PI / 180);
  for (const CameraStep& c : plan.steps) EXPECT_LE(std::fabs(c.beta_rad), max_beta + 1e-12);
  EXPECT_NEAR(plan.steps.front().beta_rad, framing, 1e-6);
  EXPECT_NEAR(plan.steps.back().beta_rad, framing, 1e-6);
  const CameraMotion m = cameraMotion(plan.steps, target, 0.1);
  CameraPlan fixed = plan;
  for (CameraStep& c : fixed.steps) c.beta_rad = framing;  // looking straight at the guide
  EXPECT_LT(m.yaw_accel_max_dps2, cameraMotion(fixed.steps, target, 0.1).yaw_accel_max_dps2);
}

TEST(Smoothing, TheSamplesBetweenStepsHoldEveryFrameTime) {
  for (const double fps : {10.0, 20.0, 30.0, 60.0}) {
    const int n = samplesBetweenSteps(fps, 0.1);
    EXPECT_GE(n, 4) << fps;
    const int frames = static_cast<int>(std::lround(fps * 0.1));
    for (int f = 1; f < frames; ++f) {  // frame f inside a step sits at f / frames, sample q at q / (n + 1)
      const double q = static_cast<double>(f) / frames * (n + 1);
      EXPECT_NEAR(q, std::round(q), 1e-9) << fps << " fps, frame " << f;
    }
  }
  EXPECT_EQ(samplesBetweenSteps(30, 0.1), 5);
  EXPECT_EQ(samplesBetweenSteps(1e9, 0.1), 64);
  EXPECT_EQ(samplesBetweenSteps(0, 0.1), 4);
}

TEST(Smoothing, PlansItCannotSmoothAreLeftAsTheyAre) {
  const OccupancyGrid g = room(60, 60);
  const SightIndex S(g, 0.2);
  const ObserverParams p = smallParams();
  const std::vector<TargetState> target = straightWalk(10, 2.0, 3.0, 0.5, p.dt_s);
  CameraPlan none;
  SmoothingReport r = smoothCameraPath(none, S, target, p, {}, SmoothingParams{});
  EXPECT_FALSE(r.smoothed);
  EXPECT_NE(r.message.find("not found"), std::string::npos);
  CameraPlan plan = planAt(target, p, std::vector<int>(10, 5), std::vector<int>(10, 11));
  const CameraPlan before = plan;
  plan.kind = PlannerKind::Reactive;
  r = smoothCameraPath(plan, S, target, p, {}, SmoothingParams{});
  EXPECT_FALSE(r.smoothed);
  plan.kind = PlannerKind::BestFirst;
  SmoothingParams bad;
  bad.time_scale_s = 0;
  r = smoothCameraPath(plan, S, target, p, {}, bad);
  EXPECT_FALSE(r.smoothed);
  EXPECT_NE(r.message.find("limits"), std::string::npos);
  for (std::size_t k = 0; k < plan.steps.size(); ++k) EXPECT_EQ(plan.steps[k].u_m, before.steps[k].u_m);
}

/// A 24 x 16 m hall (as test_heights.cpp's): a low wall 1.8 m high along x at z = 0, an
/// overhead beam (y 2.8..3.2) over z −3..−2 on the wall's far side. The guide walks along
/// v = −2 at 1 m/s from u = −5 to 11; the preferred camera (α0 = −90°, l0 = 4.5 m, h0 1.7)
/// stands behind the wall, under the beam: the plan starts over the beam and comes down to
/// h0 past the beam's end (u 7), one level a step.
struct Hall : test::HeightHall {
  Hall() : HeightHall(-5.0, 81) {}
};

ObserverParams hallParams(bool levels) { return test::heightHallParams(levels); }

std::vector<ViewPreference> hallPrefs() {
  ViewPreference w;
  w.l0_m = 4.5, w.alpha0_rad = -90 * M_PI / 180, w.h0_m = 1.7, w.w5 = 1.0;
  return {w};
}

CameraPlan planHall(const SightIndex& s, const std::vector<TargetState>& t, const ObserverParams& p) {
  CameraRequest r;
  r.kind = PlannerKind::Optimal, r.sight = &s, r.target = &t, r.params = p, r.prefs = hallPrefs();
  return planCamera(r);
}

/// The test's own check of a smoothed path with heights, in the height columns: every step's
/// height inside CT''s range with h its nearest level, its body and lines of sight legal at
/// its height; every move within vz_max, its straight 3D sweep free (both ends' bodies with
/// the radius sqrt(r² + (d/2)²) over the move's heights), and `samples` positions inside it
/// as the frames interpolate them (h linearly) legal, unless both steps are the plan's own and
/// so is the failure. Returns the failures (0: legal); first: the first one.
int checkPath3d(const SightIndex& s, const std::vector<TargetState>& target, const ObserverParams& p,
                const CameraPlan& raw, const CameraPlan& smooth, int samples, std::string* first = nullptr) {
  int failures = 0;
  auto fail = [&](const std::string& why) {
    if (failures++ == 0 && first) *first = why;
  };
  const HeightColumns& cols = *s.columns();
  const CTSpace ct = makeCTSpace(1, p);
  const double climb = stepLimit_m(p.vz_max_mps, p.dt_s), r = p.camera_radius_m;
  auto legal = [&](double u, double v, double h, double gu, double gv) {
    return s.bodyFree3d(u, v, h) && s.sight3d(u, v, h, gu, gv);
  };
  const std::vector<CameraStep>& c = smooth.steps;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const std::string at = "step " + std::to_string(k);
    // CT''s heights: its range, or its levels (the top one h_min + (n - 1) h_step may round past h_max).
    if (!(c[k].h_m >= std::min(p.h_min_m, ct.hOf(0)) && c[k].h_m <= std::max(p.h_max_m, ct.hOf(ct.n_h - 1))))
      fail(at + ": height out of range");
    if (std::fabs(c[k].h_m - ct.hOf(c[k].h)) > 0.5 * p.h_step_m + 1e-12) fail(at + ": h not the nearest level");
    if (!legal(c[k].u_m, c[k].v_m, c[k].h_m, target[k].u_m, target[k].v_m)) fail(at + ": not legal in 3D");
    if (k == 0) continue;
    const CameraStep& b = c[k - 1];
    if (!climbWithinLimit(c[k].h_m - b.h_m, climb)) fail(at + ": faster than vz_max");
    const double d = std::hypot(c[k].u_m - b.u_m, c[k].v_m - b.v_m), R = std::sqrt(r * r + d * d / 4);
    const double lo = cols.floor_y_m + std::min(b.h_m, c[k].h_m) - r, hi = cols.floor_y_m + std::max(b.h_m, c[k].h_m) + r;
    if (!bodyFree(cols, b.u_m, -b.v_m, R, lo, hi) || !bodyFree(cols, c[k].u_m, -c[k].v_m, R, lo, hi))
      fail(at + ": the move's sweep meets the columns");
    const bool own = c[k].u_m == raw.steps[k].u_m && b.u_m == raw.steps[k - 1].u_m && c[k].h_m == raw.steps[k].h_m &&
                     b.h_m == raw.steps[k - 1].h_m;
    for (int q = 1; q <= samples; ++q) {
      const double f = double(q) / (samples + 1);
      double u, v, gu, gv, ru, rv, rgu, rgv;
      between(target, c, static_cast<int>(k), f, u, v, gu, gv);
      between(target, raw.steps, static_cast<int>(k), f, ru, rv, rgu, rgv);
      const double h = b.h_m + (c[k].h_m - b.h_m) * f;
      const double rh = raw.steps[k - 1].h_m + (raw.steps[k].h_m - raw.steps[k - 1].h_m) * f;
      if (!legal(u, v, h, gu, gv) && !(own && !legal(ru, rv, rh, rgu, rgv)))
        fail(at + ": not legal between steps at fraction " + std::to_string(f));
    }
  }
  return failures;
}

TEST(Smoothing, APlanWithHeightLevelsIsSmoothedAndStaysLegalIn3d) {
  const Hall hall;
  const ObserverParams p = hallParams(true);
  SightIndex s(hall.sight, p.camera_radius_m);
  s.setColumns(&hall.columns, 1.3, 1.7);
  const CameraPlan raw = planHall(s, hall.target, p);
  ASSERT_TRUE(raw.found) << raw.message;
  CameraPlan smooth = raw;
  SmoothingParams sp;
  const SmoothingReport rep = smoothCameraPath(smooth, s, hall.target, p, hallPrefs(), sp);
  ASSERT_TRUE(rep.smoothed) << rep.message;
  // The audit the pipeline runs: every step's body and lines of sight in the columns at its
  // own height, every move within v_max and vz_max.
  CameraPlan audited = smooth;
  auditCameraPlanInColumns(s, hall.target, p, audited);
  EXPECT_EQ(audited.occluded_steps, 0);
  EXPECT_EQ(audited.vmax_violations, 0);
  std::string why;
  EXPECT_EQ(checkPath3d(s, hall.target, p, raw, smooth, sp.samples_per_step, &why), 0) << why;
  const double dt = p.dt_s;
  const CTSpace ct = makeCTSpace(1, p);
  bool between_level = false;
  double raw_vaccel = 0;
  for (std::size_t k = 0; k < smooth.steps.size(); ++k) {
    between_level |= std::fabs(smooth.steps[k].h_m - ct.hOf(smooth.steps[k].h)) > 0.01;
    if (k > 0 && k + 1 < raw.steps.size())
      raw_vaccel = std::max(raw_vaccel, std::fabs(raw.steps[k + 1].h_m - 2 * raw.steps[k].h_m + raw.steps[k - 1].h_m) / (dt * dt));
  }
  // Heights between levels (continuous), and the vertical limits held: speed within vz_max
  // and acceleration within max_accel, exactly at the limit allowed.
  EXPECT_TRUE(between_level);
  const CameraMotion m = cameraMotion(smooth.steps, hall.target, dt), m_raw = cameraMotion(raw.steps, hall.target, dt);
  EXPECT_GT(m_raw.vertical_accel_max_mps2, sp.max_accel_mps2);  // the plan's level changes: a level a step
  EXPECT_EQ(m_raw.vertical_accel_max_mps2, raw_vaccel);
  EXPECT_LE(m.vertical_speed_max_mps, stepLimit_m(p.vz_max_mps, dt) / dt);
  EXPECT_LE(m.vertical_accel_max_mps2, sp.max_accel_mps2);
  EXPECT_EQ(rep.vertical_over_steps, 0);
  EXPECT_EQ(rep.vertical_accel_max_mps2, m.vertical_accel_max_mps2);
  EXPECT_EQ(rep.vertical_speed_max_mps, m.vertical_speed_max_mps);
  EXPECT_LT(m.accel_max_mps2, m_raw.accel_max_mps2);
  // The cost is summed again over the smoothed steps, the height term included.
  CameraPlan resummed = smooth;
  sumCameraCost(resummed, hallPrefs(), p);
  EXPECT_EQ(resummed.cost.total, smooth.cost.total);
  EXPECT_GT(smooth.cost.f5, 0.0);
  std::printf("[ hall with levels ] cost %.3f -> %.3f (f5 %.3f -> %.3f); vertical accel max %.2f -> %.2f m/s2, speed max "
              "%.2f -> %.2f m/s; horizontal accel max %.2f -> %.2f m/s2; %d pinned, %d rounds\n",
              raw.cost.total, smooth.cost.total, raw.cost.f5, smooth.cost.f5, m_raw.vertical_accel_max_mps2,
              m.vertical_accel_max_mps2, m_raw.vertical_speed_max_mps, m.vertical_speed_max_mps, m_raw.accel_max_mps2,
              m.accel_max_mps2, rep.pinned_steps, rep.rounds);
}

TEST(Smoothing, RandomHallsWithLevelsStayLegalIn3d) {
  // The hall's wall and beam and three random boxes (on the floor or overhead), a guide
  // walking a gentle curve, random preferences and start: every smoothed plan passes the
  // columns' audit and the test's own 3D checks between its steps.
  std::mt19937 rng(34);
  std::uniform_real_distribution<double> U(0, 1);
  auto in = [&](double a, double b) { return a + (b - a) * U(rng); };
  int smoothed = 0, pinned = 0, over = 0;
  double worst_vaccel = 0;
  constexpr int kInstances = 24;
  for (int n = 0; n < kInstances; ++n) {
    Hall hall;
    for (int b = 0; b < 3; ++b) {
      const double u = in(-9, 9), v = in(-6, 6), su = in(0.4, 2.0), sv = in(0.4, 2.0);
      const bool overhead = U(rng) < 0.5;
      const double y0 = overhead ? in(2.2, 3.2) : 0.0, y1 = overhead ? y0 + in(0.3, 0.6) : in(0.8, 2.6);
      test::addBox(hall.scene, "Box", {float(u - su / 2), float(y0), float(-v - sv / 2)},
                   {float(u + su / 2), float(y1), float(-v + sv / 2)});
    }
    Diagnostics diag;
    auto cols = buildHeightColumns(hall.scene, hall.sight, 0.0, HeightColumnsOptions{}, diag);
    ASSERT_TRUE(cols);
    hall.columns = std::move(*cols);
    hall.target.clear();
    double gu = in(-8, 8), gv = in(-5, 5), heading = in(-M_PI, M_PI);
    const double turn = in(-0.05, 0.05);
    for (int k = 0; k < 40; ++k, heading += turn) {
      hall.target.push_back({gu, gv, heading});
      gu = std::clamp(gu + 0.2 * std::cos(heading), -10.0, 10.0), gv = std::clamp(gv + 0.2 * std::sin(heading), -6.0, 6.0);
    }
    ObserverParams p = hallParams(true);
    p.start_l_m = in(2, 5), p.start_alpha_rad = in(-M_PI / 2, M_PI / 2), p.start_h_m = in(1.3, 4.1);
    ViewPreference w;
    w.l0_m = in(2.5, 5), w.alpha0_rad = in(-M_PI / 2, M_PI / 2), w.h0_m = in(1.5, 3.5), w.w5 = in(0.3, 1);
    SightIndex s(hall.sight, p.camera_radius_m);
    s.setColumns(&hall.columns, 1.3, 1.7);
    CameraRequest r;
    r.kind = PlannerKind::Optimal, r.sight = &s, r.target = &hall.target, r.params = p, r.prefs = {w};
    const CameraPlan raw = planCamera(r);
    if (!raw.found) continue;
    CameraPlan smooth = raw;
    const SmoothingReport rep = smoothCameraPath(smooth, s, hall.target, p, {w}, SmoothingParams{});
    ASSERT_TRUE(rep.smoothed) << n << ": " << rep.message;
    CameraPlan audited = smooth;
    auditCameraPlanInColumns(s, hall.target, p, audited);
    EXPECT_EQ(audited.occluded_steps, 0) << n;
    EXPECT_EQ(audited.vmax_violations, 0) << n;
    std::string why;
    EXPECT_EQ(checkPath3d(s, hall.target, p, raw, smooth, SmoothingParams{}.samples_per_step, &why), 0) << n << ": " << why;
    ++smoothed, pinned += rep.pinned_steps, over += rep.vertical_over_steps;
    worst_vaccel = std::max(worst_vaccel, rep.vertical_accel_max_mps2);
  }
  EXPECT_GE(smoothed, kInstances / 3);  // the others have no path (a guide inside a box, or no legal start)
  std::printf("[ random halls ] %d of %d planned and smoothed; %d steps pinned, %d over the vertical aim, vertical "
              "accel max %.2f m/s2\n", smoothed, kInstances, pinned, over, worst_vaccel);
}

TEST(Smoothing, APlanAtOneHeightIsSmoothedAsWithoutColumns) {
  // One level: the smoother keeps the height and checks in the 2D sight layout, whether or
  // not the index has height columns (they are for levels only).
  const Hall hall;
  ObserverParams p = hallParams(false);
  p.start_alpha_rad = M_PI / 2;  // on the guide's near side of the wall: at 1.7 m it cannot start behind it
  SightIndex flat(hall.sight, p.camera_radius_m), with(hall.sight, p.camera_radius_m);
  with.setColumns(&hall.columns, 1.3, 1.7);
  const CameraPlan raw = planHall(flat, hall.target, p);
  ASSERT_TRUE(raw.found) << raw.message;
  CameraPlan a = raw, b = raw;
  const SmoothingReport ra = smoothCameraPath(a, flat, hall.target, p, hallPrefs(), SmoothingParams{});
  const SmoothingReport rb = smoothCameraPath(b, with, hall.target, p, hallPrefs(), SmoothingParams{});
  ASSERT_TRUE(ra.smoothed && rb.smoothed) << ra.message << rb.message;
  EXPECT_EQ(ra.rounds, rb.rounds);
  EXPECT_EQ(ra.vertical_accel_max_mps2, 0.0);
  EXPECT_EQ(a.cost.total, b.cost.total);
  for (std::size_t k = 0; k < a.steps.size(); ++k) {
    EXPECT_EQ(a.steps[k].u_m, b.steps[k].u_m) << k;
    EXPECT_EQ(a.steps[k].v_m, b.steps[k].v_m) << k;
    EXPECT_EQ(a.steps[k].h_m, 1.7) << k;
    EXPECT_EQ(b.steps[k].h_m, 1.7) << k;
    EXPECT_EQ(a.steps[k].h, 0) << k;
  }
  std::string why;
  EXPECT_EQ(checkPath(flat, hall.target, p, raw, a, 4, &why), 0) << why;
}

TEST(Smoothing, LevelsWithoutHeightColumnsAreLeftAsTheyAre) {
  const Hall hall;
  const ObserverParams p = hallParams(true);
  SightIndex with(hall.sight, p.camera_radius_m), flat(hall.sight, p.camera_radius_m);
  with.setColumns(&hall.columns, 1.3, 1.7);
  CameraPlan plan = planHall(with, hall.target, p);
  ASSERT_TRUE(plan.found);
  const CameraPlan before = plan;
  const SmoothingReport r = smoothCameraPath(plan, flat, hall.target, p, hallPrefs(), SmoothingParams{});
  EXPECT_FALSE(r.smoothed);
  EXPECT_NE(r.message.find("height columns"), std::string::npos) << r.message;
  for (std::size_t k = 0; k < plan.steps.size(); ++k) EXPECT_EQ(plan.steps[k].h_m, before.steps[k].h_m);
}

}  // namespace
}  // namespace tourgen
