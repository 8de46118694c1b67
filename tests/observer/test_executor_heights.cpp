// The on-line executor with camera height levels, CT''(t, l, α, h): commands that push the
// height (dh) on a plan through a small hall with a low wall and an overhead beam. A safe
// level push is accepted in both modes, one into the beam is a Collision, one of two levels
// a step (beyond vz_max) is Speed, one level of exactly vz_max · dt is accepted; random runs
// stay legal in the height columns, every move within v_max, vz_max and one index step, and
// Viability accepts exactly what the test's own search over the 27 moves calls safe.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "layout/synthetic.h"
#include "observer/height_hall.h"
#include "observer/small_instances.h"
#include "tourgen/layout/height_columns.h"
#include "tourgen/observer/executor.h"
#include "tourgen/observer/observer.h"
#include "tourgen/observer/speed_limit.h"

namespace tourgen {
namespace {

constexpr double kDeg = M_PI / 180;

/// Where the hall's beam is and where the guide walks.
struct HallShape {
  float beam_x1, beam_y0, beam_y1;  // the beam spans x −7..beam_x1, y beam_y0..beam_y1 [m]
  double u0_m;                      // the guide's start on v = −2 [m]
  int steps;
};
/// test_heights.cpp's hall, walked past the beam's end: the camera starts above the beam
/// (it sees over the wall from there) and comes down to h0 once past it.
constexpr HallShape kPastTheBeam{7, 2.8f, 3.2f, -5.0, 81};
/// A low beam (y 2.25..2.65) beyond the wall's end, the guide under it: the camera at 1.7 m
/// sees the guide, and its body one level up (2.1 m, top 2.3 m) reaches the beam's face.
constexpr HallShape kUnderALowBeam{11, 2.25f, 2.65f, 6.6, 21};

/// A 24 x 16 m hall (x −12..12, z −8..8): a low wall 1.8 m high along x at z = 0 (x −6..6), and
/// an overhead beam over z −3..−2 (v 2..3) on the wall's far side (HallShape). The guide walks
/// along v = −2 at 1 m/s; the preferred camera (α0 = −90°, l0 = 4.5 m) stands at v = 2.5,
/// behind the wall and under the beam (test_heights.cpp's hall).
struct Hall : test::HeightHall {
  explicit Hall(const HallShape& shape) : HeightHall(shape.u0_m, shape.steps, shape.beam_y0, shape.beam_y1, shape.beam_x1) {}
};

/// Eight levels 1.3 .. 4.1 m, 0.4 m apart; vz_max · dt = 2 m/s · 0.2 s = one level exactly.
ObserverParams hallParams() { return test::heightHallParams(true); }

std::vector<ViewPreference> hallPrefs() {
  ViewPreference w;
  w.l0_m = 4.5, w.alpha0_rad = -90 * kDeg, w.h0_m = 1.7, w.w5 = 1;  // h0 weighed enough to come down past the beam
  return {w};
}

/// The test's own answer to "is there a legal path from (k, i, j, h) to the last slice?": a
/// memoised search over the 27 moves on Legality, the v_max predicate, and a level change's
/// bodies free at both levels (Legality::bodyAt).
class Oracle3 {
 public:
  Oracle3(const SightIndex& s, const std::vector<TargetState>& target, const ObserverParams& p)
      : p_(p), ct_(makeCTSpace(static_cast<int>(target.size()), p)), L_(s, target, ct_), legal_(ct_.size(), -1),
        safe_(ct_.size(), -1) {}
  const CTSpace& ct() const { return ct_; }
  const Legality& legality() const { return L_; }
  bool legal(int k, int i, int j, int h) {
    int8_t& m = legal_[ct_.index(k, h * ct_.n_l + i, j)];
    if (m < 0) m = L_.legal(k, i, j, h) ? 1 : 0;
    return m == 1;
  }
  /// The move from (k, i, j, h) to (k + 1, ni, nj, nh) is within v_max, vz_max and one index
  /// step, and a level change's bodies are free.
  bool moveOk(int k, int i, int j, int h, int ni, int nj, int nh) const {
    if (std::abs(ni - i) > 1 || std::abs(nj - j) > 1 || std::abs(nh - h) > 1) return false;
    double u0, v0, u1, v1;
    L_.observerAt(k, i, j, u0, v0);
    L_.observerAt(k + 1, ni, nj, u1, v1);
    if (!moveWithinLimit(u1 - u0, v1 - v0, stepLimit_m(p_.v_max_mps, p_.dt_s))) return false;
    if (!climbWithinLimit(ct_.hOf(nh) - ct_.hOf(h), stepLimit_m(p_.vz_max_mps, p_.dt_s))) return false;
    return nh == h || (L_.bodyAt(k, i, j, nh) && L_.bodyAt(k + 1, ni, nj, h));
  }
  bool reachesEnd(int k, int i, int j, int h) {
    if (i < 0 || j < 0 || h < 0 || i >= ct_.n_l || j >= ct_.n_alpha || h >= ct_.n_h) return false;
    int8_t& s = safe_[ct_.index(k, h * ct_.n_l + i, j)];
    if (s >= 0) return s == 1;
    bool ok = legal(k, i, j, h);
    if (ok && k + 1 < ct_.steps) {
      ok = false;
      for (int dh = -1; dh <= 1 && !ok; ++dh)
        for (int di = -1; di <= 1 && !ok; ++di)
          for (int dj = -1; dj <= 1 && !ok; ++dj) {
            const int ni = i + di, nj = j + dj, nh = h + dh;
            if (ni < 0 || nj < 0 || nh < 0 || ni >= ct_.n_l || nj >= ct_.n_alpha || nh >= ct_.n_h) continue;
            ok = moveOk(k, i, j, h, ni, nj, nh) && reachesEnd(k + 1, ni, nj, nh);
          }
    }
    safe_[ct_.index(k, h * ct_.n_l + i, j)] = ok ? 1 : 0;
    return ok;
  }

 private:
  ObserverParams p_;
  CTSpace ct_;
  Legality L_;
  std::vector<int8_t> legal_, safe_;
};

/// The hall, its sight index with columns, and the optimal plan over levels.
struct HallPlan {
  Hall hall;
  ObserverParams p = hallParams();
  SightIndex sight{hall.sight, p.camera_radius_m};
  CameraPlan plan;
  explicit HallPlan(const HallShape& shape) : hall(shape) {
    sight.setColumns(&hall.columns, 1.3, 1.7);
    CameraRequest r;
    r.kind = PlannerKind::Optimal, r.sight = &sight, r.target = &hall.target, r.params = p, r.prefs = hallPrefs();
    plan = planCamera(r);
  }
  OnlineExecutor executor(OnlineMode mode, bool compare = false, int threads = 1) const {
    return OnlineExecutor(plan, sight, hall.target, p, hallPrefs(), mode, compare, threads);
  }
};

/// Runs ex to its step tc by zero commands (it follows its safe path, the plan).
void advanceTo(OnlineExecutor& ex, int tc) {
  while (ex.currentStep() < tc) ASSERT_TRUE(ex.step({}).accepted);
}

/// The executed path audited in the height columns: every step's body and lines of sight,
/// every move within v_max and vz_max; and every move one index step on each axis.
void expectExecutedLegal3d(const OnlineExecutor& ex, const HallPlan& h) {
  CameraPlan run;
  run.status = CameraStatus::Found, run.found = true;
  run.steps = ex.executedPath();
  ASSERT_EQ(run.steps.size(), h.hall.target.size());
  auditCameraPlanInColumns(h.sight, h.hall.target, h.p, run);
  EXPECT_EQ(run.occluded_steps, 0);
  EXPECT_EQ(run.vmax_violations, 0);
  for (std::size_t k = 1; k < run.steps.size(); ++k) {
    const CameraStep &a = run.steps[k - 1], &b = run.steps[k];
    EXPECT_LE(std::abs(b.i - a.i), 1);
    EXPECT_LE(std::abs(b.j - a.j), 1);
    EXPECT_LE(std::abs(b.h - a.h), 1);
    EXPECT_DOUBLE_EQ(b.h_m, h.p.h_min_m + b.h * h.p.h_step_m);
  }
}

TEST(ExecutorHeights, APlanWithLevelsIsExecutedAndItsPlanFollowed) {
  const HallPlan h(kPastTheBeam);
  ASSERT_TRUE(h.plan.found) << h.plan.message;
  bool climbs = false;
  for (std::size_t k = 1; k < h.plan.steps.size(); ++k) climbs |= h.plan.steps[k].h != h.plan.steps[0].h;
  EXPECT_TRUE(climbs) << "the hall's plan changes level (else the test shows little)";
  for (OnlineMode mode : {OnlineMode::Paper, OnlineMode::Viability}) {
    OnlineExecutor ex = h.executor(mode);
    ASSERT_TRUE(ex.ready()) << ex.message();
    advanceTo(ex, ex.steps() - 1);
    for (int k = 0; k < ex.steps(); ++k) {
      EXPECT_EQ(ex.executedPath()[k].h, h.plan.steps[k].h);
      EXPECT_EQ(ex.executedPath()[k].i, h.plan.steps[k].i);
    }
    expectExecutedLegal3d(ex, h);
  }
}

TEST(ExecutorHeights, ASafeLevelPushOfExactlyVzMaxIsAcceptedInBothModes) {
  const HallPlan h(kUnderALowBeam);
  ASSERT_TRUE(h.plan.found);
  ASSERT_EQ(h.p.h_step_m, 0.4);
  ASSERT_NEAR(h.p.vz_max_mps * h.p.dt_s, h.p.h_step_m, 1e-15);  // the boundary: one level is vz_max · dt
  Oracle3 o(h.sight, h.hall.target, h.p);
  // A step t_c where a push of one level (up or down, l and α kept) is legal, its move's
  // bodies free, and the plan's next configuration one legal move away: Figure 5 finds that
  // return at t_s = t_n + 1, so both modes must accept.
  const std::vector<CameraStep>& s = h.plan.steps;
  int found = 0;
  for (int tc = 0; tc + 2 < static_cast<int>(s.size()) && found < 3; ++tc) {
    for (int dh : {+1, -1}) {
      const CameraStep& a = s[tc];
      const int qh = a.h + dh, tn = tc + 1;
      if (qh < 0 || qh >= o.ct().n_h || !o.legal(tn, a.i, a.j, qh)) continue;
      if (!o.moveOk(tc, a.i, a.j, a.h, a.i, a.j, qh)) continue;
      const CameraStep& back = s[tn + 1];
      if (!o.moveOk(tn, a.i, a.j, qh, back.i, back.j, back.h)) continue;
      ASSERT_TRUE(o.reachesEnd(tn, a.i, a.j, qh));
      for (OnlineMode mode : {OnlineMode::Paper, OnlineMode::Viability}) {
        OnlineExecutor ex = h.executor(mode);
        ASSERT_TRUE(ex.ready()) << ex.message();
        advanceTo(ex, tc);
        const OnlineStepResult r = ex.step({0, 0, dh * 0.4});
        EXPECT_TRUE(r.accepted) << toString(mode) << " t_c " << tc << " dh " << dh << ": " << toString(r.reason);
        EXPECT_FALSE(r.zero_command);
        EXPECT_EQ(r.executed.h, qh);
        EXPECT_EQ(r.executed.i, a.i);
        EXPECT_EQ(r.executed.j, a.j);
        EXPECT_DOUBLE_EQ(r.executed.h_m, 1.3 + qh * 0.4);
        advanceTo(ex, ex.steps() - 1);
        expectExecutedLegal3d(ex, h);
      }
      ++found;
      break;
    }
  }
  EXPECT_GT(found, 0) << "no step of the plan allows a safe level push";
}

TEST(ExecutorHeights, APushIntoTheBeamIsACollisionAndTwoLevelsAStepAreSpeed) {
  const HallPlan h(kUnderALowBeam);
  ASSERT_TRUE(h.plan.found);
  Oracle3 o(h.sight, h.hall.target, h.p);
  const Legality& L = o.legality();
  // A step whose push one level up (l and α kept) puts the camera's body into the beam.
  int tc_beam = -1, qh = -1;
  for (int tc = 0; tc + 1 < static_cast<int>(h.plan.steps.size()) && tc_beam < 0; ++tc) {
    const CameraStep& a = h.plan.steps[tc];
    double u, v;
    L.observerAt(tc + 1, a.i, a.j, u, v);
    if (a.h + 1 < o.ct().n_h && v > 2.0 && v < 3.0 && !L.bodyAt(tc + 1, a.i, a.j, a.h + 1))
      tc_beam = tc, qh = a.h + 1;
  }
  ASSERT_GE(tc_beam, 0) << "the plan never passes under the beam below it";
  ASSERT_LT(tc_beam + 6, static_cast<int>(h.plan.steps.size()));
  EXPECT_FALSE(o.legal(tc_beam + 1, h.plan.steps[tc_beam].i, h.plan.steps[tc_beam].j, qh));
  for (OnlineMode mode : {OnlineMode::Paper, OnlineMode::Viability}) {
    OnlineExecutor ex = h.executor(mode);
    ASSERT_TRUE(ex.ready()) << ex.message();
    advanceTo(ex, tc_beam);
    const OnlineStepResult r = ex.step({0, 0, 0.4});
    EXPECT_FALSE(r.accepted);
    EXPECT_EQ(r.reason, OnlineReason::Collision) << toString(mode) << ": " << toString(r.reason);
    EXPECT_EQ(r.executed.h, h.plan.steps[tc_beam + 1].h) << "a refused push keeps the safe path";
    // Two levels in a step (0.8 m: twice vz_max · dt), or 0.7 m (nearest offset 2): Speed.
    for (double dh : {0.8, -0.8, 0.7}) {
      const OnlineStepResult s = ex.step({0, 0, dh});
      EXPECT_EQ(s.reason, OnlineReason::Speed) << toString(mode) << " dh " << dh;
    }
    // A non-finite dh is Speed too.
    EXPECT_EQ(ex.step({0, 0, std::nan("")}).reason, OnlineReason::Speed);
    advanceTo(ex, ex.steps() - 1);
    expectExecutedLegal3d(ex, h);
    EXPECT_EQ(ex.counts().collision, 1);
    EXPECT_EQ(ex.counts().speed, 4);
  }
}

/// Random pushes (mostly of the height) in both modes on the hall of `shape`: every accepted
/// one safe by the test's own search, Viability accepting exactly those, every executed path
/// legal in the columns and within the limits.
void randomPushes(const HallShape& shape) {
  const HallPlan h(shape);
  ASSERT_TRUE(h.plan.found);
  Oracle3 o(h.sight, h.hall.target, h.p);
  const ObserverParams& p = h.p;
  std::mt19937 rng(34);
  std::uniform_int_distribution<int> axis(0, 5), sign(0, 1);
  int accepted_unsafe = 0, mismatch = 0, level_pushes_accepted = 0, collisions = 0, no_return = 0;
  for (OnlineMode mode : {OnlineMode::Paper, OnlineMode::Viability}) {
    for (int run = 0; run < 4; ++run) {
      OnlineExecutor ex = h.executor(mode, mode == OnlineMode::Viability, run % 2 ? 2 : 1);
      ASSERT_TRUE(ex.ready()) << ex.message();
      while (ex.currentStep() + 1 < ex.steps()) {
        const CameraStep q1 = ex.safePath()[0];
        const int tc = ex.currentStep(), tn = tc + 1;
        OnlineCommand u;
        const double f = sign(rng) ? 1 : -1;
        const int a = axis(rng);  // dh three times as often as dl or dα, sometimes two at once
        if (a == 0) u.dl_m = f * p.l_step_m;
        else if (a == 1) u.dalpha_rad = f * p.alpha_step_rad;
        else if (a == 5) u.dh_m = f * p.h_step_m, u.dl_m = -f * p.l_step_m;
        else u.dh_m = f * p.h_step_m;
        const int qi = q1.i + static_cast<int>(std::lround(u.dl_m / p.l_step_m));
        const int qj = q1.j + static_cast<int>(std::lround(u.dalpha_rad / p.alpha_step_rad));
        const int qh = q1.h + static_cast<int>(std::lround(u.dh_m / p.h_step_m));
        const OnlineStepResult r = ex.step(u);
        const bool in_range = qi >= 0 && qj >= 0 && qh >= 0 && qi < o.ct().n_l && qj < o.ct().n_alpha && qh < o.ct().n_h;
        if (!in_range) {
          EXPECT_EQ(r.reason, OnlineReason::OutOfRange);
          continue;
        }
        const bool move_ok = o.moveOk(tc, q1.i, q1.j, q1.h, qi, qj, qh);
        const bool safe = move_ok && o.reachesEnd(tn, qi, qj, qh);
        if (r.accepted) {
          EXPECT_EQ(r.executed.h, qh);
          EXPECT_EQ(r.executed.i, qi);
          EXPECT_EQ(r.executed.j, qj);
          level_pushes_accepted += qh != q1.h;
        }
        accepted_unsafe += r.accepted && !safe;
        if (r.paper_checked && r.paper_accepts && !safe) ++accepted_unsafe;
        if (mode == OnlineMode::Viability && move_ok && r.accepted != safe) ++mismatch;
        if (move_ok && !o.legal(tn, qi, qj, qh)) {
          EXPECT_EQ(r.reason, OnlineReason::Collision);
        }
        collisions += r.reason == OnlineReason::Collision, no_return += r.reason == OnlineReason::NoReturn;
        EXPECT_TRUE(o.reachesEnd(tn, r.executed.i, r.executed.j, r.executed.h)) << "a way to the end";
        // The safe path: legal, every move within the limits.
        const std::vector<CameraStep> sp = ex.safePath();
        for (std::size_t n = 0; n < sp.size(); ++n) {
          ASSERT_TRUE(o.legal(tn + static_cast<int>(n), sp[n].i, sp[n].j, sp[n].h));
          if (n > 0) {
            ASSERT_TRUE(o.moveOk(tn + static_cast<int>(n) - 1, sp[n - 1].i, sp[n - 1].j, sp[n - 1].h, sp[n].i, sp[n].j,
                                 sp[n].h));
          }
        }
      }
      expectExecutedLegal3d(ex, h);
      EXPECT_EQ(ex.counts().paper_accepted_unsafe, 0);
    }
  }
  EXPECT_EQ(accepted_unsafe, 0);
  EXPECT_EQ(mismatch, 0);
  EXPECT_GT(level_pushes_accepted, 10);
  std::printf("level runs: %d level pushes accepted, %d collisions, %d no-return\n", level_pushes_accepted, collisions,
              no_return);
}

TEST(ExecutorHeights, RandomPushesWithLevelsStaySafeAndViabilityAcceptsExactlyTheSafeOnes) {
  for (const HallShape& shape : {kPastTheBeam, kUnderALowBeam}) randomPushes(shape);
}


TEST(ExecutorHeights, RefusesLevelsWithoutColumnsOrALevelStepBeyondVzMax) {
  const HallPlan h(kPastTheBeam);
  ASSERT_TRUE(h.plan.found);
  const SightIndex flat(h.hall.sight, h.p.camera_radius_m);  // no height columns
  OnlineExecutor a(h.plan, flat, h.hall.target, h.p, hallPrefs(), OnlineMode::Viability);
  EXPECT_FALSE(a.ready());
  EXPECT_NE(a.message().find("height columns"), std::string::npos) << a.message();
  ObserverParams slow = h.p;
  slow.vz_max_mps = 1.9;  // 0.38 m a step: a 0.4 m level does not fit
  OnlineExecutor b(h.plan, h.sight, h.hall.target, slow, hallPrefs(), OnlineMode::Paper);
  EXPECT_FALSE(b.ready());
  EXPECT_NE(b.message().find("no level change fits in a step"), std::string::npos) << b.message();
}

TEST(ExecutorHeights, ViabilityTablesAgreeWhateverTheTeam) {
  const HallPlan h(kPastTheBeam);
  ASSERT_TRUE(h.plan.found);
  const OnlineExecutor one = h.executor(OnlineMode::Viability, false, 1), two = h.executor(OnlineMode::Viability, false, 2);
  ASSERT_TRUE(one.ready() && two.ready());
  const CTSpace ct = makeCTSpace(static_cast<int>(h.hall.target.size()), h.p);
  std::size_t viable = 0, differ = 0;
  for (int k = 0; k < ct.steps; k += 3)
    for (int lev = 0; lev < ct.n_h; ++lev)
      for (int i = 0; i < ct.n_l; ++i)
        for (int j = 0; j < ct.n_alpha; ++j) {
          const bool a = one.viable(k, i, j, lev);
          viable += a, differ += a != two.viable(k, i, j, lev);
        }
  EXPECT_GT(viable, 1000u);
  EXPECT_EQ(differ, 0u);
  // Its cost-to-go from the start is the optimal plan's own cost (the same step costs).
  EXPECT_NEAR(one.costToGo(0, h.plan.steps[0].i, h.plan.steps[0].j, h.plan.steps[0].h), h.plan.cost.total, 1e-9);
}

}  // namespace
}  // namespace tourgen
