// The on-line executor (issue 13; paper §4.1, Figure 5): random command sequences on random
// instances, each run audited exactly and checked after every step by the test's own search
// for a way to the end; viability against that search (accepts exactly the safe commands),
// the paper's mode a subset; each refusal reason on a hand-made case; and the paper
// scenario's sizes with a scripted drag (timings printed, not asserted).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>

#include "tourgen/guide/guide.h"
#include "tourgen/observer/distance_map.h"
#include "tourgen/observer/executor.h"
#include "tourgen/observer/observer.h"
#include "tourgen/observer/smoothing.h"
#include "tourgen/observer/speed_limit.h"
#include "observer/random_instances.h"
#include "observer/small_instances.h"

namespace tourgen {
namespace {

using test::block;
using test::room;
using test::smallParams;
using test::cameraAt;
using test::randomInstance;
using test::walk;

/// The test's own answer to "is there a legal path from (k, i, j) to the last slice?": a
/// memoised depth-first search over CT'' on Legality (the exact tests) and the v_max
/// predicate (speed_limit.h: the definition every component shares), positions from its own
/// formula. No move is skipped near v_max dt: at the boundary every component agrees.
class Oracle {
 public:
  Oracle(const SightIndex& S, const std::vector<TargetState>& target, const ObserverParams& p)
      : target_(target), p_(p), ct_(makeCTSpace(static_cast<int>(target.size()), p)), L_(S, target, ct_),
        legal_(ct_.size(), -1), safe_(ct_.size(), -1) {}
  const CTSpace& ct() const { return ct_; }
  bool legal(int k, int i, int j) {
    int8_t& m = legal_[ct_.index(k, i, j)];
    if (m < 0) m = L_.legal(k, i, j) ? 1 : 0;
    return m == 1;
  }
  std::pair<double, double> moved(int k, int i, int j, int ni, int nj) {  // from (k, i, j) to (k + 1, ni, nj) [m]
    double u0, v0, u1, v1;
    cameraAt(target_[k], ct_.lOf(i), ct_.alphaOf(j), u0, v0);
    cameraAt(target_[k + 1], ct_.lOf(ni), ct_.alphaOf(nj), u1, v1);
    near_limit_moves += std::fabs(std::hypot(u1 - u0, v1 - v0) - p_.v_max_mps * p_.dt_s) < 1e-7;
    return {u1 - u0, v1 - v0};
  }
  bool withinVmax(int k, int i, int j, int ni, int nj) {
    const auto [du, dv] = moved(k, i, j, ni, nj);
    return moveWithinLimit(du, dv, stepLimit_m(p_.v_max_mps, p_.dt_s));
  }
  bool reachesEnd(int k, int i, int j) {
    int8_t& m = safe_[ct_.index(k, i, j)];
    if (m >= 0) return m == 1;
    bool ok = legal(k, i, j);
    if (ok && k + 1 < ct_.steps) {
      ok = false;
      for (int ni = i - 1; ni <= i + 1 && !ok; ++ni)
        for (int nj = j - 1; nj <= j + 1 && !ok; ++nj)
          if (ni >= 0 && nj >= 0 && ni < ct_.n_l && nj < ct_.n_alpha && withinVmax(k, i, j, ni, nj))
            ok = reachesEnd(k + 1, ni, nj);
    }
    safe_[ct_.index(k, i, j)] = ok ? 1 : 0;
    return ok;
  }
  /// The least summed step cost (stepCost, f4 from positions) from (k, i, j) to the last
  /// slice, infinity when there is no way.
  double minCost(int k, int i, int j, const std::vector<ViewPreference>& prefs) {
    if (cost_.empty()) cost_.assign(ct_.size(), -1);
    double& c = cost_[ct_.index(k, i, j)];
    if (c >= 0) return c;
    c = std::numeric_limits<double>::infinity();
    if (!legal(k, i, j)) return c;
    if (k + 1 == ct_.steps) return c = 0;
    for (int ni = i - 1; ni <= i + 1; ++ni)
      for (int nj = j - 1; nj <= j + 1; ++nj) {
        if (ni < 0 || nj < 0 || ni >= ct_.n_l || nj >= ct_.n_alpha || !withinVmax(k, i, j, ni, nj)) continue;
        double u0, v0, u1, v1;  // f4: Paper at the parent's pose for both, World each at its time
        cameraAt(target_[k], ct_.lOf(i), ct_.alphaOf(j), u0, v0);
        cameraAt(target_[p_.f4 == F4Mode::Paper ? k : k + 1], ct_.lOf(ni), ct_.alphaOf(nj), u1, v1);
        const double step = stepCost(preferenceAt(prefs, (k + 1) * p_.dt_s, p_), p_, ct_.lOf(ni), ct_.alphaOf(nj),
                                     std::hypot(u1 - u0, v1 - v0));
        c = std::min(c, step + minCost(k + 1, ni, nj, prefs));
      }
    return c;
  }
  /// Whether (k, i, j) is reachable from the start cell (0, si, sj) by a legal path within
  /// v_max (R_f), by a forward sweep.
  bool reachable(int k, int i, int j, int si, int sj) {
    if (fwd_.empty()) {
      fwd_.assign(ct_.size(), 0);
      fwd_[ct_.index(0, si, sj)] = legal(0, si, sj);
      for (int t = 0; t + 1 < ct_.steps; ++t)
        for (int a = 0; a < ct_.n_l; ++a)
          for (int b = 0; b < ct_.n_alpha; ++b) {
            if (!fwd_[ct_.index(t, a, b)]) continue;
            for (int na = a - 1; na <= a + 1; ++na)
              for (int nb = b - 1; nb <= b + 1; ++nb)
                if (na >= 0 && nb >= 0 && na < ct_.n_l && nb < ct_.n_alpha && withinVmax(t, a, b, na, nb) &&
                    legal(t + 1, na, nb))
                  fwd_[ct_.index(t + 1, na, nb)] = 1;
          }
    }
    return fwd_[ct_.index(k, i, j)] != 0;
  }
  /// Moves looked at within 1e-7 m of v_max dt (the tests once skipped them; now they count).
  long near_limit_moves = 0;

 private:
  std::vector<uint8_t> fwd_;
  const std::vector<TargetState>& target_;
  ObserverParams p_;
  CTSpace ct_;
  Legality L_;
  std::vector<int8_t> legal_, safe_;
  std::vector<double> cost_;
};

/// A random command: mostly runs of one push (a drag), some zero commands with a little
/// noise below half an index step, some too large (more than 1.5 index steps).
struct CommandSource {
  std::mt19937& rng;
  const ObserverParams& p;
  int run_left = 0, di = 0, dj = 0;
  OnlineCommand next() {
    std::uniform_real_distribution<double> U(0, 1);
    const double r = U(rng);
    if (r < 0.2) {
      const double s = 0.45 * (2 * U(rng) - 1);
      return {s * p.l_step_m, 0.45 * (2 * U(rng) - 1) * p.alpha_step_rad};  // zero after quantisation
    }
    if (r < 0.27) {  // too large on one axis
      const double f = (1.55 + 2 * U(rng)) * (U(rng) < 0.5 ? -1 : 1);
      return U(rng) < 0.5 ? OnlineCommand{f * p.l_step_m, 0} : OnlineCommand{0, f * p.alpha_step_rad};
    }
    if (run_left <= 0) {
      run_left = std::uniform_int_distribution<int>(1, 12)(rng);
      do {
        di = std::uniform_int_distribution<int>(-1, 1)(rng), dj = std::uniform_int_distribution<int>(-1, 1)(rng);
      } while (di == 0 && dj == 0);
    }
    --run_left;
    return {di * (0.55 + 0.9 * U(rng)) * p.l_step_m, dj * (0.55 + 0.9 * U(rng)) * p.alpha_step_rad};
  }
};

bool sameCell(const CameraStep& a, const CameraStep& b) { return a.i == b.i && a.j == b.j; }

/// Figure 5's decision for q'' = (qi, qj) at t_n = t_c + 1, written here from the paper's
/// words with no marks: StartTime, the first t_s > t_c whose q(t_s) on the safe path `sp`
/// (sp[0] at t_c) lies within t_s − t_n index steps and v_max · dt · (t_s − t_n) of q''; then
/// every cell from which q(t_s) is reachable, slice by slice down to t_n (the whole backward
/// region, not pruned to the cone of q''); accepted when it holds q''. ts is -1 when
/// StartTime finds none. The cone's radius is n step limits (moveWithinLimit, speed_limit.h).
bool figure5(Oracle& oracle, const ObserverParams& p, const std::vector<CameraStep>& sp, int tc, int qi, int qj,
             const std::vector<TargetState>& target, int& ts) {
  const CTSpace& ct = oracle.ct();
  const int tn = tc + 1;
  ts = -1;
  if (sp[1].i == qi && sp[1].j == qj) return true;
  if (tn == ct.steps - 1) return true;  // the executor's documented rule: the last slice needs no way back
  const double lim = stepLimit_m(p.v_max_mps, p.dt_s);
  double qu, qv;
  cameraAt(target[tn], ct.lOf(qi), ct.alphaOf(qj), qu, qv);
  for (int k = tn; k < ct.steps; ++k) {
    const CameraStep& s = sp[k - tc];
    if (std::max(std::abs(s.i - qi), std::abs(s.j - qj)) <= k - tn &&
        moveWithinLimit(s.u_m - qu, s.v_m - qv, lim * (k - tn))) {
      ts = k;
      break;
    }
  }
  if (ts < 0) return false;
  std::vector<uint8_t> reach(static_cast<std::size_t>(ct.n_l) * ct.n_alpha, 0), below(reach.size());
  reach[static_cast<std::size_t>(sp[ts - tc].i) * ct.n_alpha + sp[ts - tc].j] = 1;
  for (int k = ts - 1; k >= tn; --k) {
    std::fill(below.begin(), below.end(), 0);
    for (int i = 0; i < ct.n_l; ++i)
      for (int j = 0; j < ct.n_alpha; ++j) {
        if (!oracle.legal(k, i, j)) continue;
        for (int ni = i - 1; ni <= i + 1; ++ni)
          for (int nj = j - 1; nj <= j + 1; ++nj)
            if (ni >= 0 && nj >= 0 && ni < ct.n_l && nj < ct.n_alpha &&
                reach[static_cast<std::size_t>(ni) * ct.n_alpha + nj] && oracle.withinVmax(k, i, j, ni, nj))
              below[static_cast<std::size_t>(i) * ct.n_alpha + j] = 1;
      }
    std::swap(reach, below);
  }
  return reach[static_cast<std::size_t>(qi) * ct.n_alpha + qj] != 0;
}

/// The checks made after every step of every run: what was executed, that it is the
/// command's q'' exactly when accepted, and that the test's own search finds a way to the
/// end from it; that the safe path is legal, within v_max and one index step per slice;
/// and, in Viability, that acceptance is exactly safety.
struct StepChecker {
  StepChecker(Oracle& o, const ObserverParams& params) : oracle(o), p(params) {}
  Oracle& oracle;
  const ObserverParams& p;
  int accepted_unsafe = 0, viability_mismatch = 0, paper_refused_safe = 0, paper_accepted = 0;
  int no_return = 0, collision = 0, speed = 0, range = 0;
  /// Paper mode against figure5(): decisions compared (not settled), disagreeing, t_s
  /// disagreeing, settled commands Figure 5 without marks would refuse.
  int f5_compared = 0, f5_mismatch = 0, f5_ts_mismatch = 0, settled_beyond_f5 = 0;
  const std::vector<TargetState>* target = nullptr;  // set to compare the paper's mode with figure5()
  OnlineStepResult last;  // the last step's result

  void check(OnlineExecutor& ex, const OnlineCommand& u, bool check_safe_path) {
    const CTSpace& ct = oracle.ct();
    const int tc = ex.currentStep(), tn = tc + 1;
    const std::vector<CameraStep> before = ex.safePath();
    const CameraStep q1 = before[0];
    const OnlineStepResult r = last = ex.step(u);
    ASSERT_EQ(r.t_n, tn);
    ASSERT_EQ(ex.currentStep(), tn);
    ASSERT_TRUE(sameCell(r.executed, ex.executedPath().back()));
    ASSERT_EQ(ex.executedPath().size(), static_cast<std::size_t>(tn + 1));
    // The command's q'' as the executor's header defines it.
    const long di = std::lround(u.dl_m / p.l_step_m), dj = std::lround(u.dalpha_rad / p.alpha_step_rad);
    const int qi = q1.i + static_cast<int>(di), qj = q1.j + static_cast<int>(dj);
    const bool index_ok = std::abs(di) <= 1 && std::abs(dj) <= 1;
    const bool in_range = qi >= 0 && qj >= 0 && qi < ct.n_l && qj < ct.n_alpha;
    const bool zero = di == 0 && dj == 0;
    if (!index_ok) {
      EXPECT_EQ(r.reason, OnlineReason::Speed);
    }
    if (index_ok && !in_range) {
      EXPECT_EQ(r.reason, OnlineReason::OutOfRange);
    }
    speed += r.reason == OnlineReason::Speed, range += r.reason == OnlineReason::OutOfRange;
    if (index_ok && in_range && zero) {
      EXPECT_TRUE(r.accepted);
      EXPECT_TRUE(r.zero_command);
    }
    bool safe_command = false;  // q'' within speed and range, legal, with a way to the end
    if (index_ok && in_range && !zero) {
      const bool fast = !oracle.withinVmax(tc, q1.i, q1.j, qi, qj);
      const bool legal = oracle.legal(tn, qi, qj);
      safe_command = !fast && legal && oracle.reachesEnd(tn, qi, qj);
      if (fast) {
        EXPECT_EQ(r.reason, OnlineReason::Speed);
      } else if (!legal) {
        EXPECT_EQ(r.reason, OnlineReason::Collision);
      }
      if (r.accepted && !safe_command) ++accepted_unsafe;
      if (ex.mode() == OnlineMode::Viability && !fast && legal && r.accepted != safe_command) ++viability_mismatch;
      if (ex.mode() == OnlineMode::Paper && safe_command && !r.accepted) ++paper_refused_safe;
      if (ex.mode() == OnlineMode::Paper && r.accepted) ++paper_accepted;
      if (r.paper_checked && r.paper_accepts && !safe_command) ++accepted_unsafe;
      if (ex.mode() == OnlineMode::Paper && target && !fast && legal) {
        int ts = -1;
        const bool f5 = figure5(oracle, p, before, tc, qi, qj, *target, ts);
        if (r.settled) {
          EXPECT_TRUE(r.accepted);
          settled_beyond_f5 += !f5;
        } else {
          ++f5_compared;
          f5_mismatch += f5 != r.accepted;
          f5_ts_mismatch += r.t_s >= 0 && r.t_s != ts;
        }
      }
      no_return += r.reason == OnlineReason::NoReturn, collision += r.reason == OnlineReason::Collision;
    }
    // What was executed: q'' when accepted (not a zero command), else the safe path's next.
    if (r.accepted && !zero) {
      EXPECT_EQ(r.executed.i, qi);
      EXPECT_EQ(r.executed.j, qj);
    } else {
      EXPECT_TRUE(sameCell(r.executed, before[1])) << "a refused or zero command keeps the saved safe path";
    }
    EXPECT_TRUE(oracle.reachesEnd(tn, r.executed.i, r.executed.j)) << "a way to the end from the executed step";
    if (check_safe_path) {
      const std::vector<CameraStep> sp = ex.safePath();
      ASSERT_EQ(sp.size(), static_cast<std::size_t>(ct.steps - tn));
      ASSERT_TRUE(sameCell(sp[0], r.executed));
      for (std::size_t n = 0; n < sp.size(); ++n) {
        const int k = tn + static_cast<int>(n);
        ASSERT_TRUE(oracle.legal(k, sp[n].i, sp[n].j)) << "safe path step " << k;
        if (n == 0) continue;
        ASSERT_LE(std::abs(sp[n].i - sp[n - 1].i), 1);
        ASSERT_LE(std::abs(sp[n].j - sp[n - 1].j), 1);
        ASSERT_TRUE(oracle.withinVmax(k - 1, sp[n - 1].i, sp[n - 1].j, sp[n].i, sp[n].j));
      }
    }
  }
};

/// The executed path as a plan, audited exactly (CGAL's predicates, not the executor's).
void expectAuditClean(const OnlineExecutor& ex, const OccupancyGrid& g, const std::vector<TargetState>& target,
                      const ObserverParams& p) {
  CameraPlan run;
  run.status = CameraStatus::Found, run.found = true;
  run.steps = ex.executedPath();
  ASSERT_EQ(run.steps.size(), target.size());
  auditCameraPlan(g, target, p, run);
  EXPECT_EQ(run.occluded_steps, 0);
  EXPECT_EQ(run.vmax_violations, 0);
}

TEST(Executor, TenThousandRandomCommandsStaySafeInBothModes) {
  std::mt19937 rng(1313);
  const ObserverParams p0 = smallParams();
  long commands[2] = {0, 0};
  int runs = 0, instances = 0;
  OnlineCounts total[2];
  int refused_safe_by_paper = 0, paper_accepted = 0, f5_compared = 0, settled_beyond_f5 = 0;
  long near_limit_moves = 0;
  while (commands[0] < 10000 || commands[1] < 10000) {
    OccupancyGrid g;
    std::vector<TargetState> target;
    if (!randomInstance(rng, 120, 150, g, target)) continue;
    ObserverParams p = p0;
    p.alpha_step_rad = 4 * M_PI / 180;  // an α step moves the camera about as far as an l step
    p.f4 = instances % 2 ? F4Mode::World : F4Mode::Paper;
    ++instances;
    const SightIndex S(g, p.camera_radius_m);
    const std::vector<ViewPreference> prefs;
    const bool optimal = instances % 3 == 0;
    const CameraPlan plan = optimal ? planOptimal(S, target, p, prefs) : planBestFirst(S, target, p, prefs);
    if (!plan.found) continue;
    Oracle oracle(S, target, p);
    SCOPED_TRACE("instance " + std::to_string(instances));
    for (int m = 0; m < 2; ++m) {
      const OnlineMode mode = m == 0 ? OnlineMode::Paper : OnlineMode::Viability;
      OnlineExecutor ex(plan, S, target, p, prefs, mode, mode == OnlineMode::Viability);
      ASSERT_TRUE(ex.ready()) << ex.message();
      CommandSource src{rng, p};
      StepChecker chk{oracle, p};
      chk.target = &target;
      while (ex.currentStep() + 1 < ex.steps()) {
        chk.check(ex, src.next(), true);
        ++commands[m];
        if (::testing::Test::HasFatalFailure()) return;
      }
      EXPECT_EQ(chk.accepted_unsafe, 0) << "an unsafe command was accepted";
      EXPECT_EQ(chk.viability_mismatch, 0) << "viability accepts exactly the safe commands";
      EXPECT_EQ(chk.f5_mismatch, 0) << "the paper's mode decides as Figure 5 where no earlier search settled it";
      EXPECT_EQ(chk.f5_ts_mismatch, 0) << "StartTime's t_s";
      f5_compared += chk.f5_compared, settled_beyond_f5 += chk.settled_beyond_f5;
      refused_safe_by_paper += chk.paper_refused_safe, paper_accepted += chk.paper_accepted;
      expectAuditClean(ex, g, target, p);
      EXPECT_EQ(ex.counts().paper_accepted_unsafe, 0);
      near_limit_moves += oracle.near_limit_moves, oracle.near_limit_moves = 0;
      const OnlineCounts& c = ex.counts();
      OnlineCounts& t = total[m];
      t.executed += c.executed, t.accepted += c.accepted, t.zero += c.zero, t.settled += c.settled;
      t.collision += c.collision, t.no_return += c.no_return, t.speed += c.speed, t.out_of_range += c.out_of_range;
      t.paper_compared += c.paper_compared, t.paper_refused_safe += c.paper_refused_safe;
      ++runs;
    }
  }
  for (int m = 0; m < 2; ++m) {
    const OnlineCounts& t = total[m];
    std::printf("executor %s: %ld commands, %d accepted (%d zero, %d settled from marks), refused: %d collision, "
                "%d no return, %d speed, %d out of range\n",
                m == 0 ? "paper" : "viability", commands[m], t.accepted, t.zero, t.settled, t.collision, t.no_return,
                t.speed, t.out_of_range);
  }
  std::printf("executor: %d runs on %d instances; paper mode refused %d safe commands (accepted %d non-zero); viability "
              "run: Figure 5 from the same state refused %d of %d viable-or-not decided commands although safe\n",
              runs, instances, refused_safe_by_paper, paper_accepted, total[1].paper_refused_safe,
              total[1].paper_compared);
  std::printf("executor paper mode against the test's Figure 5: %d decisions equal (none skipped: %ld moves looked at "
              "lay within 1e-7 m of v_max dt); %d commands settled by marks that Figure 5 without them refuses\n",
              f5_compared, near_limit_moves, settled_beyond_f5);
  EXPECT_GT(f5_compared, 1000);
  // The runs reach every branch.
  for (int m = 0; m < 2; ++m) {
    EXPECT_GT(total[m].accepted - total[m].zero, 500);
    EXPECT_GT(total[m].collision, 20);
    EXPECT_GT(total[m].no_return, m == 0 ? 200 : 5);  // rare for viability here; the brute-force test has more
    EXPECT_GT(total[m].speed, 200);
    EXPECT_GT(total[m].out_of_range, 5);
  }
  EXPECT_GT(total[0].settled, 20) << "the marks of earlier searches settle later commands";
  EXPECT_GT(refused_safe_by_paper, 0);
  EXPECT_GT(total[1].paper_refused_safe, 0);
}

/// A small instance for the brute-force comparison: a 4 x 4 m room with boxes, a short
/// guide walk, a coarse CT''.
struct SmallCase {
  OccupancyGrid g;
  std::vector<TargetState> target;
  ObserverParams p;
  std::vector<ViewPreference> prefs;
};

SmallCase smallCase(std::mt19937& rng, int n) {
  SmallCase c;
  c.g = room(40, 40);
  std::uniform_int_distribution<int> at(4, 30), size(1, 8);
  for (int b = 0; b < 2; ++b) {
    const int bi = at(rng), bj = at(rng);
    block(c.g, bi, bj, std::min(38, bi + size(rng)), std::min(38, bj + size(rng)));
  }
  std::uniform_real_distribution<double> U(0, 1);
  const int T = std::uniform_int_distribution<int>(8, 16)(rng);
  TargetState t{1.4 + 1.2 * U(rng), 1.4 + 1.2 * U(rng), 2 * M_PI * U(rng)};
  for (int k = 0; k < T; ++k) {
    c.target.push_back(t);
    const double step = 0.03 + 0.1 * U(rng);
    t.u_m += step * std::cos(t.heading_rad), t.v_m += step * std::sin(t.heading_rad);
    t.heading_rad += 0.6 * (U(rng) - 0.5);
    t.u_m = std::clamp(t.u_m, 0.5, 3.5), t.v_m = std::clamp(t.v_m, 0.5, 3.5);
  }
  ObserverParams& p = c.p;
  const int n_l = std::uniform_int_distribution<int>(3, 6)(rng), n_half = std::uniform_int_distribution<int>(1, 3)(rng);
  p.l_min_m = 0.4 + 0.2 * U(rng), p.l_step_m = 0.15 + 0.15 * U(rng);
  p.l_max_m = p.l_min_m + (n_l - 1) * p.l_step_m;
  p.alpha_step_rad = (10 + 15 * U(rng)) * M_PI / 180, p.alpha_range_rad = n_half * p.alpha_step_rad + 1e-6;
  p.v_max_mps = 1.0 + 3.5 * U(rng), p.dt_s = 0.1, p.camera_radius_m = 0.1;
  p.start_l_m = p.l_min_m + (p.l_max_m - p.l_min_m) * U(rng), p.start_alpha_rad = p.alpha_range_rad * (2 * U(rng) - 1);
  p.f4 = n % 2 ? F4Mode::World : F4Mode::Paper;
  ViewPreference w;
  w.l0_m = p.l_min_m + (p.l_max_m - p.l_min_m) * U(rng), w.alpha0_rad = p.alpha_range_rad * (2 * U(rng) - 1);
  for (double& x : w.w) x = 3 * U(rng);
  c.prefs = {w};
  return c;
}

TEST(Executor, ViabilityAcceptsExactlyTheSafeCommandsAndPaperASubset) {
  std::mt19937 rng(2024);
  long near_limit_moves = 0;
  int cases = 0, decided = 0, safe = 0, unsafe_legal = 0, paper_strict = 0, cost_checks = 0,
      continuations = 0;
  for (int n = 0; cases < 1500; ++n) {
    SmallCase c = smallCase(rng, n);
    const SightIndex S(c.g, c.p.camera_radius_m);
    const CameraPlan plan = planOptimal(S, c.target, c.p, c.prefs);
    if (!plan.found) continue;
    Oracle oracle(S, c.target, c.p);
    const CTSpace& ct = oracle.ct();
    // No case is skipped for a move near v_max dt (the predicate is shared: speed_limit.h).
    const int si = plan.steps[0].i, sj = plan.steps[0].j;
    ++cases;
    SCOPED_TRACE("case " + std::to_string(n));
    OnlineExecutor viab(plan, S, c.target, c.p, c.prefs, OnlineMode::Viability, true);
    OnlineExecutor paper(plan, S, c.target, c.p, c.prefs, OnlineMode::Paper);
    ASSERT_TRUE(viab.ready() && paper.ready());
    // The table itself, every cell: viable exactly when it is in R_f (the test's forward
    // sweep) and the test's search finds a way; its cost-to-go the test's least cost.
    for (int k = 0; k < ct.steps; ++k)
      for (int i = 0; i < ct.n_l; ++i)
        for (int j = 0; j < ct.n_alpha; ++j) {
          ASSERT_EQ(viab.viable(k, i, j), oracle.reachable(k, i, j, si, sj) && oracle.reachesEnd(k, i, j))
              << k << " " << i << " " << j;
          if (!viab.viable(k, i, j)) continue;
          const double best = oracle.minCost(k, i, j, c.prefs);
          ASSERT_NEAR(viab.costToGo(k, i, j), best, 1e-9 * std::max(1.0, best));
          ++cost_checks;
        }
    EXPECT_NEAR(viab.costToGo(0, si, sj), plan.cost.total, 1e-9 * std::max(1.0, plan.cost.total))
        << "from the start, the optimal plan's cost";
    // Both executors on random commands; a viability run on every command checks exactly.
    CommandSource sv{rng, c.p}, sp{rng, c.p};
    StepChecker cv{oracle, c.p}, cp{oracle, c.p};
    cp.target = &c.target;
    while (viab.currentStep() + 1 < viab.steps()) {
      cv.check(viab, sv.next(), true);
      if (::testing::Test::HasFatalFailure()) return;
      // After an accepted push the safe path is the cheapest continuation from q'': its
      // summed step cost is the test's least cost from there.
      if (cv.last.accepted && !cv.last.zero_command) {
        const std::vector<CameraStep> sp = viab.safePath();
        const int tn = cv.last.t_n;
        double sum = 0;
        for (std::size_t m = 1; m < sp.size(); ++m) {
          const int k = tn + static_cast<int>(m);
          double u0, v0, u1, v1;
          cameraAt(c.target[k - 1], sp[m - 1].l_m, sp[m - 1].alpha_rad, u0, v0);
          cameraAt(c.target[c.p.f4 == F4Mode::Paper ? k - 1 : k], sp[m].l_m, sp[m].alpha_rad, u1, v1);
          sum += stepCost(preferenceAt(c.prefs, k * c.p.dt_s, c.p), c.p, sp[m].l_m, sp[m].alpha_rad,
                          std::hypot(u1 - u0, v1 - v0));
        }
        const double best = oracle.minCost(tn, sp[0].i, sp[0].j, c.prefs);
        EXPECT_NEAR(sum, best, 1e-9 * std::max(1.0, best));
        ++continuations;
      }
    }
    while (paper.currentStep() + 1 < paper.steps()) {
      cp.check(paper, sp.next(), true);
      if (::testing::Test::HasFatalFailure()) return;
    }
    EXPECT_EQ(cv.accepted_unsafe, 0);
    EXPECT_EQ(cv.viability_mismatch, 0);
    EXPECT_EQ(cp.accepted_unsafe, 0) << "the paper's mode accepts only safe commands";
    EXPECT_EQ(cp.f5_mismatch, 0) << "and decides as Figure 5 where no earlier search settled it";
    EXPECT_EQ(cp.f5_ts_mismatch, 0);
    EXPECT_EQ(viab.counts().paper_accepted_unsafe, 0);
    paper_strict += cp.paper_refused_safe + viab.counts().paper_refused_safe;
    decided += viab.counts().paper_compared;
    safe += viab.counts().accepted - viab.counts().zero;
    unsafe_legal += cv.no_return;
    expectAuditClean(viab, c.g, c.target, c.p);
    expectAuditClean(paper, c.g, c.target, c.p);
    near_limit_moves += oracle.near_limit_moves;
  }
  EXPECT_GT(continuations, 300);
  EXPECT_GT(safe, 300);
  EXPECT_GT(unsafe_legal, 100) << "legal commands without a way back, refused";
  EXPECT_GT(paper_strict, 10) << "safe commands the paper's search refuses";
  EXPECT_GT(near_limit_moves, 0) << "the cases hold moves at the v_max boundary (once skipped)";
  std::printf("brute force: %d small cases (none skipped; %ld moves looked at within 1e-7 m of v_max dt), %d cost-to-go values and %d continuations checked; viability: %d "
              "commands decided on their merits, %d accepted pushes, %d refused with no way back; safe commands the "
              "paper's mode refused: %d\n",
              cases, near_limit_moves, cost_checks, continuations, decided, safe, unsafe_legal, paper_strict);
}

/// A hand-made case: the guide stands at (5, 5) facing +u for 20 steps, the camera 2.1 m
/// behind it (α = 0, at (2.9, 5)), preferring to stay there. A pillar at u 2.6..2.7 stands
/// 0.05 m beyond the camera's disk (radius 0.15), so l = 2.2 touches it; a single blocked
/// cell halfway along the line of sight of α = +10° hides the guide from there.
struct StandingCase {
  OccupancyGrid g = room(100, 100);
  std::vector<TargetState> target = std::vector<TargetState>(20, TargetState{5.0, 5.0, 0.0});
  ObserverParams p;
  std::vector<ViewPreference> prefs;
  StandingCase() {
    p = smallParams();
    p.camera_radius_m = 0.15, p.v_max_mps = 5.0, p.start_l_m = 2.1;
    ViewPreference w;
    w.l0_m = 2.1, w.alpha0_rad = 0;
    prefs = {w};
    block(g, 26, 45, 26, 55);
    double u, v;
    cameraAt(target[0], 2.1, p.alpha_step_rad, u, v);
    const double mu = 0.5 * (u + 5.0), mv = 0.5 * (v + 5.0);
    block(g, g.cellU(mu), g.cellV(mv), g.cellU(mu), g.cellV(mv));
  }
};

TEST(Executor, EachRefusalReasonOnAHandMadeCase) {
  for (const OnlineMode mode : {OnlineMode::Paper, OnlineMode::Viability}) {
    SCOPED_TRACE(toString(mode));
    StandingCase c;
    const SightIndex S(c.g, c.p.camera_radius_m);
    const CameraPlan plan = planOptimal(S, c.target, c.p, c.prefs);
    ASSERT_TRUE(plan.found);
    const CTSpace ct = makeCTSpace(20, c.p);
    const int i0 = static_cast<int>(std::lround((2.1 - c.p.l_min_m) / c.p.l_step_m)), j0 = ct.alphaIndex(0);
    for (const CameraStep& s : plan.steps) ASSERT_TRUE(s.i == i0 && s.j == j0) << "the plan stands still";
    OnlineExecutor ex(plan, S, c.target, c.p, c.prefs, mode);
    ASSERT_TRUE(ex.ready()) << ex.message();
    const Legality L(S, c.target, ct);
    double u, v;

    // Into the pillar: Collision, and the camera keeps the safe path.
    L.observerAt(1, i0 + 1, j0, u, v);
    ASSERT_FALSE(S.cameraFree(u, v)) << "l = 2.2 puts the disk into the pillar";
    OnlineStepResult r = ex.step({0.1, 0});
    EXPECT_FALSE(r.accepted);
    EXPECT_EQ(r.reason, OnlineReason::Collision);
    EXPECT_EQ(r.t_n, 1);
    EXPECT_TRUE(r.executed.i == i0 && r.executed.j == j0);

    // Behind the wall from the guide: the disk is free, the line of sight is not.
    L.observerAt(2, i0, j0 + 1, u, v);
    ASSERT_TRUE(S.cameraFree(u, v));
    ASSERT_FALSE(S.lineOfSight(u, v, 5.0, 5.0));
    r = ex.step({0, c.p.alpha_step_rad});
    EXPECT_EQ(r.reason, OnlineReason::Collision);
    EXPECT_TRUE(r.executed.i == i0 && r.executed.j == j0);

    // The other way round, α = −10°, is clear: accepted, and executed.
    r = ex.step({0, -c.p.alpha_step_rad});
    EXPECT_TRUE(r.accepted);
    EXPECT_EQ(r.reason, OnlineReason::None);
    EXPECT_TRUE(r.executed.i == i0 && r.executed.j == j0 - 1);

    // Two index steps in one execution step: Speed, whatever the world distance.
    r = ex.step({2 * c.p.l_step_m, 0});
    EXPECT_EQ(r.reason, OnlineReason::Speed);
    r = ex.step({0, -1.6 * c.p.alpha_step_rad});
    EXPECT_EQ(r.reason, OnlineReason::Speed);
    r = ex.step({std::nan(""), 0});
    EXPECT_EQ(r.reason, OnlineReason::Speed);

    // Zero commands (and pushes below half an index step): the safe path, unchanged.
    const std::vector<CameraStep> before = ex.safePath();
    r = ex.step({0, 0});
    EXPECT_TRUE(r.accepted);
    EXPECT_TRUE(r.zero_command);
    EXPECT_EQ(r.visited, 0u);
    EXPECT_TRUE(sameCell(r.executed, before[1]));
    r = ex.step({0.04, 0.4 * c.p.alpha_step_rad});
    EXPECT_TRUE(r.accepted && r.zero_command);
    const std::vector<CameraStep> after = ex.safePath();
    ASSERT_EQ(after.size() + 2, before.size());
    for (std::size_t n = 0; n < after.size(); ++n) EXPECT_TRUE(sameCell(after[n], before[n + 2]));

    // To the last slice, then once more: Finished, nothing executed.
    while (ex.currentStep() + 1 < ex.steps()) ex.step({});
    EXPECT_EQ(ex.currentStep(), 19);
    r = ex.step({0.1, 0});
    EXPECT_FALSE(r.accepted);
    EXPECT_EQ(r.reason, OnlineReason::Finished);
    EXPECT_EQ(r.t_n, -1);
    EXPECT_TRUE(sameCell(r.executed, ex.executedPath().back()));
    EXPECT_EQ(ex.currentStep(), 19);
    EXPECT_EQ(ex.executedPath().size(), 20u);
    EXPECT_EQ(ex.safePath().size(), 1u);
    const OnlineCounts& n = ex.counts();
    EXPECT_EQ(n.executed, 19);
    EXPECT_EQ(n.collision, 2);
    EXPECT_EQ(n.speed, 3);
    EXPECT_EQ(n.finished, 1);
    EXPECT_EQ(n.accepted, 19 - 5);
    expectAuditClean(ex, c.g, c.target, c.p);
  }
}

TEST(Executor, SpeedAndRangeRefusals) {
  for (const OnlineMode mode : {OnlineMode::Paper, OnlineMode::Viability}) {
    SCOPED_TRACE(toString(mode));
    // One index step of α moves the camera 2.1 m · 10° = 0.37 m, above v_max dt = 0.2 m;
    // one of l moves it 0.1 m.
    StandingCase c;
    c.p.v_max_mps = 2.0;
    const SightIndex S(c.g, c.p.camera_radius_m);
    const CameraPlan plan = planOptimal(S, c.target, c.p, c.prefs);
    ASSERT_TRUE(plan.found);
    OnlineExecutor ex(plan, S, c.target, c.p, c.prefs, mode);
    ASSERT_TRUE(ex.ready()) << ex.message();
    OnlineStepResult r = ex.step({0, -c.p.alpha_step_rad});
    EXPECT_EQ(r.reason, OnlineReason::Speed) << "one index step, but faster than v_max";
    r = ex.step({-c.p.l_step_m, 0});
    EXPECT_TRUE(r.accepted) << toString(r.reason);
    // At the end of the l range: OutOfRange.
    c.p.l_max_m = 2.1;
    const CameraPlan short_plan = planOptimal(S, c.target, c.p, c.prefs);
    ASSERT_TRUE(short_plan.found);
    OnlineExecutor at_max(short_plan, S, c.target, c.p, c.prefs, mode);
    ASSERT_TRUE(at_max.ready()) << at_max.message();
    r = at_max.step({c.p.l_step_m, 0});
    EXPECT_EQ(r.reason, OnlineReason::OutOfRange);
    EXPECT_EQ(at_max.counts().out_of_range, 1);
  }
}

TEST(Executor, RefusesPlansItCannotExecute) {
  StandingCase c;
  const SightIndex S(c.g, c.p.camera_radius_m);
  CameraPlan plan = planOptimal(S, c.target, c.p, c.prefs);
  ASSERT_TRUE(plan.found);
  auto refused = [&](const CameraPlan& bad, const ObserverParams& p, const char* why) {
    OnlineExecutor ex(bad, S, c.target, p, c.prefs, OnlineMode::Paper);
    EXPECT_FALSE(ex.ready()) << why;
    EXPECT_FALSE(ex.message().empty()) << why;
    const OnlineStepResult r = ex.step({0.1, 0});
    EXPECT_EQ(r.reason, OnlineReason::NoPlan) << why;
    EXPECT_EQ(ex.counts().no_plan, 1);
  };
  CameraPlan none;
  refused(none, c.p, "a plan that was not found");
  CameraPlan jump = plan;
  jump.steps[5].i += 2;
  refused(jump, c.p, "a plan that jumps two index steps");
  CameraPlan into = plan;
  for (std::size_t k = 8; k < into.steps.size(); ++k) into.steps[k].i += 1;  // l = 2.2: in the pillar
  refused(into, c.p, "a plan with an illegal step");
  ObserverParams other = c.p;
  other.camera_radius_m = 0.3;
  refused(plan, other, "params for another camera radius than the sight index's");
  CameraPlan reactive = plan;
  reactive.kind = PlannerKind::Reactive;
  refused(reactive, c.p, "a reactive plan");
}

TEST(Executor, AMovedFromExecutorAnswersAsARefusedOne) {
  StandingCase c;
  const SightIndex S(c.g, c.p.camera_radius_m);
  const CameraPlan plan = planOptimal(S, c.target, c.p, c.prefs);
  ASSERT_TRUE(plan.found);
  for (const OnlineMode mode : {OnlineMode::Paper, OnlineMode::Viability}) {
    OnlineExecutor a(plan, S, c.target, c.p, c.prefs, mode);
    ASSERT_TRUE(a.ready());
    OnlineExecutor b(std::move(a));
    EXPECT_TRUE(b.ready());
    EXPECT_EQ(b.step({0, 0}).reason, OnlineReason::None);
    // a is moved from: every call answers, none crashes.
    EXPECT_FALSE(a.ready());  // NOLINT(bugprone-use-after-move): what the test is about
    EXPECT_FALSE(a.message().empty());
    EXPECT_EQ(a.step({0.1, 0}).reason, OnlineReason::NoPlan);
    EXPECT_TRUE(a.executedPath().empty());
    EXPECT_TRUE(a.safePath().empty());
    EXPECT_EQ(a.counts().executed, 0);
    EXPECT_EQ(a.steps(), 0);
    EXPECT_EQ(a.currentStep(), 0);
    EXPECT_FALSE(a.viable(0, plan.steps[0].i, plan.steps[0].j));
    EXPECT_TRUE(std::isinf(a.costToGo(0, plan.steps[0].i, plan.steps[0].j)));
    EXPECT_EQ(a.bytesPerCell(), 0u);
    EXPECT_EQ(a.passThreads(), 0);
    OnlineExecutor d(plan, S, c.target, c.p, c.prefs, mode);
    d = std::move(b);  // move-assigned: d takes b's state
    EXPECT_EQ(d.currentStep(), 1);
    EXPECT_FALSE(b.ready());  // NOLINT(bugprone-use-after-move)
  }
}

/// The paper's experiment in size (§5.2): a 128 x 128 workspace of 0.1 m cells with walls
/// and doors and a few boxes, a guide walk of 302 steps, l 1.2..6.0 m in 0.1 m, α ±110° in
/// 3° steps (CT'' 302 x 49 x 73), v_max 2 m/s, the distance map. The paper's mode under the
/// Figure 6 drag (40 steps each of +α, −α, +l, −l, then noise), and the viability mode on
/// the same commands; times printed, safety asserted.
TEST(Executor, PaperScenarioSizesScriptedDrag) {
  OccupancyGrid g = room(128, 128);
  block(g, 64, 0, 65, 56), block(g, 64, 72, 65, 127);    // a wall across u = 6.4 with a door
  block(g, 66, 64, 90, 65), block(g, 104, 64, 127, 65);  // and one across v = 6.4, east half
  block(g, 20, 30, 30, 36), block(g, 40, 90, 46, 104), block(g, 90, 20, 98, 30), block(g, 100, 100, 110, 106);
  std::vector<TargetState> target = walk(g, {1.5, 1.5}, {{5.6, 7.2}, {11.0, 9.0}, {10.95, 3.25}, {3.0, 11.0}}, 302, 1.0);
  ASSERT_EQ(target.size(), 302u);
  ObserverParams p;
  p.l_min_m = 1.2, p.l_max_m = 6.0, p.l_step_m = 0.1;
  p.alpha_range_rad = 110 * M_PI / 180, p.alpha_step_rad = 3 * M_PI / 180;
  p.v_max_mps = 2.0, p.dt_s = 0.1, p.camera_radius_m = 0.1, p.start_l_m = 2.0, p.start_alpha_rad = 0;
  ViewPreference w;
  w.l0_m = 2.0, w.alpha0_rad = 0;
  const std::vector<ViewPreference> prefs = {w};
  const DistanceMap dm(g, 120, p.l_max_m);
  const SightIndex S(g, p.camera_radius_m, &dm);
  const CameraPlan plan = planBestFirst(S, target, p, prefs);
  ASSERT_TRUE(plan.found);
  std::vector<OnlineCommand> script;
  std::mt19937 rng(606);
  std::uniform_int_distribution<int> d(-1, 1);
  for (int k = 0; k + 1 < 302; ++k) {
    const int phase = k / 40;
    if (phase == 0) script.push_back({0, p.alpha_step_rad});
    else if (phase == 1) script.push_back({0, -p.alpha_step_rad});
    else if (phase == 2) script.push_back({p.l_step_m, 0});
    else if (phase == 3) script.push_back({-p.l_step_m, 0});
    else script.push_back({d(rng) * p.l_step_m, d(rng) * p.alpha_step_rad});
  }
  auto percentile = [](std::vector<double> x, double q) {
    std::sort(x.begin(), x.end());
    return x[std::min(x.size() - 1, static_cast<std::size_t>(q * (x.size() - 1) + 0.5))];
  };
  for (int run = 0; run < 3; ++run) {
    const OnlineMode mode = run == 0 ? OnlineMode::Paper : OnlineMode::Viability;
    const bool compare = run == 2;
    OnlineExecutor ex(plan, S, target, p, prefs, mode, compare);
    ASSERT_TRUE(ex.ready()) << ex.message();
    std::vector<double> us, searched_us;
    std::size_t visited = 0, max_visited = 0, searches = 0;
    for (const OnlineCommand& u : script) {
      const OnlineStepResult r = ex.step(u);
      us.push_back(r.micros);
      if (r.t_s >= 0) {
        ++searches, visited += r.visited, max_visited = std::max(max_visited, r.visited);
        searched_us.push_back(r.micros);
      }
    }
    expectAuditClean(ex, g, target, p);
    const OnlineCounts& n = ex.counts();
    std::printf("paper scenario sizes (CT'' 302 x 49 x 73), %s mode%s, Figure 6 drag + noise: %d steps, %d accepted "
                "(%d zero, %d settled), refused %d collision, %d no return, %d speed, %d out of range; per step p50 %.2f "
                "us, p90 %.2f us, max %.2f us",
                toString(mode), compare ? " with Figure 5 compared" : "", n.executed, n.accepted, n.zero, n.settled, n.collision, n.no_return, n.speed,
                n.out_of_range, percentile(us, 0.5), percentile(us, 0.9), percentile(us, 1.0));
    if (searches)
      std::printf("; %zu searches, %.1f cells visited on average, %zu at most, search steps p50 %.2f us max %.2f us",
                  searches, static_cast<double>(visited) / searches, max_visited, percentile(searched_us, 0.5),
                  percentile(searched_us, 1.0));
    std::printf("; construction %.2f ms, %zu bytes per CT'' cell", ex.precomputeSeconds() * 1e3, ex.bytesPerCell());
    if (compare)
      std::printf("; Figure 5 from the same state refused %d of %d decided commands although safe", n.paper_refused_safe,
                  n.paper_compared);
    std::printf("\n");
  }
  // The viability pass against planOptimal on the same CT'' (one thread and automatic),
  // median of 5 runs each.
  std::vector<double> pass1, passn, opt1, optn;
  int team = 0;
  for (int run = 0; run < 5; ++run) {
    const OnlineExecutor ex(plan, S, target, p, prefs, OnlineMode::Viability);
    const OnlineExecutor ex1(plan, S, target, p, prefs, OnlineMode::Viability, false, 1);
    passn.push_back(ex.precomputeSeconds() * 1e3), pass1.push_back(ex1.precomputeSeconds() * 1e3);
    team = ex.passThreads();
    for (int k = 0; run == 0 && k < ex.steps(); k += 7)
      for (int i = 0; i < 49; ++i)
        for (int j = 0; j < 73; ++j) {
          ASSERT_EQ(ex.viable(k, i, j), ex1.viable(k, i, j)) << "the table does not depend on the team";
          if (k % 35 == 0 && i % 4 == 0 && j % 4 == 0 && ex.viable(k, i, j)) {
            ASSERT_EQ(ex.costToGo(k, i, j), ex1.costToGo(k, i, j));
          }
        }
    CameraRequest req;
    req.kind = PlannerKind::Optimal, req.sight = &S, req.target = &target, req.params = p, req.prefs = prefs;
    req.threads = 1;
    const CameraPlan o1 = planCamera(req);
    req.threads = 0;
    const CameraPlan on = planCamera(req);
    ASSERT_TRUE(o1.found && on.found);
    opt1.push_back(o1.plan_s * 1e3), optn.push_back(on.plan_s * 1e3);
    if (run == 0) std::printf("optimal: %zu cells evaluated, %zu exact tests\n", o1.legality_checks, o1.exact_los_tests);
    EXPECT_NEAR(ex.costToGo(0, plan.steps[0].i, plan.steps[0].j), o1.cost.total, 1e-9 * std::max(1.0, o1.cost.total));
  }
  std::printf("viability pass (median of 5) %.2f ms with 1 thread, %.2f ms automatic (%d threads); planOptimal %.2f ms "
              "with 1 thread, %.2f ms automatic\n",
              percentile(pass1, 0.5), percentile(passn, 0.5), team, percentile(opt1, 0.5), percentile(optn, 0.5));
}


// The v_max boundary (issue 31, item 11): the planners, the executor (its check of the plan
// and of a command, in both modes), the audit and the smoother judge a move by one predicate
// (speed_limit.h), so at the boundary they agree.

/// The guide walks straight, `move_m` per step along `heading_rad`, and CT'' has one cell per
/// slice (l = 2 m, α = 0): every move of a plan is the guide's own, so a plan exists exactly
/// when that move is within the step limit.
struct FollowCase {
  OccupancyGrid g = room(300, 300);
  std::vector<TargetState> target;
  ObserverParams p = smallParams();
  FollowCase(double move_m, double heading_rad, int steps) {
    for (int k = 0; k < steps; ++k)
      target.push_back({15 + k * move_m * std::cos(heading_rad), 15 + k * move_m * std::sin(heading_rad), heading_rad});
    p.l_min_m = p.l_max_m = p.start_l_m = 2.0;
    p.alpha_range_rad = 0;
  }
};

/// The adjacent v_max values [m/s] at which the predicate's verdict on the move (du, dv) [m]
/// flips: within the step limit at v_in, not at v_out, the next double below (bisection).
void knifeEdge(double du_m, double dv_m, double dt_s, double& v_in, double& v_out) {
  double lo = 0, hi = 1e3;  // lo: not within, hi: within
  for (;;) {
    const double mid = lo + (hi - lo) / 2;
    if (mid <= lo || mid >= hi) break;
    (moveWithinLimit(du_m, dv_m, stepLimit_m(mid, dt_s)) ? hi : lo) = mid;
  }
  v_in = hi, v_out = lo;
}

/// Each component's verdict on the case at v_max = v_mps: true when it finds every move within.
struct Verdicts {
  bool best_first, optimal, audit, executor_paper, executor_viability, smoother;
  bool smoother_judged;  ///< false: the smoother was not asked (at the last bit its positions are its own)
};
Verdicts judge(const FollowCase& c, const CameraPlan& reference, double v_mps, bool with_smoother) {
  ObserverParams p = c.p;
  p.v_max_mps = v_mps;
  const SightIndex S(c.g, p.camera_radius_m);
  Verdicts v{};
  v.best_first = planBestFirst(S, c.target, p, {}).found;
  v.optimal = planOptimal(S, c.target, p, {}).found;
  CameraPlan audited = reference;
  auditCameraPlan(c.g, c.target, p, audited);
  v.audit = audited.vmax_violations == 0;
  for (const OnlineMode mode : {OnlineMode::Paper, OnlineMode::Viability}) {
    const OnlineExecutor ex(reference, S, c.target, p, {}, mode);
    if (!ex.ready()) {
      EXPECT_NE(ex.message().find("faster than v_max"), std::string::npos) << ex.message();
    }
    (mode == OnlineMode::Paper ? v.executor_paper : v.executor_viability) = ex.ready();
  }
  v.smoother_judged = with_smoother;
  if (with_smoother) {  // the plan's own path, nothing to smooth: it comes back as it was unless a move is too fast
    CameraPlan smooth = reference;
    const SmoothingReport rep = smoothCameraPath(smooth, S, c.target, p, {}, SmoothingParams{});
    EXPECT_TRUE(rep.smoothed) << rep.message;
    v.smoother = rep.pulled_steps == 0 && rep.pinned_steps == 1;
  }
  return v;
}

void expectAll(const Verdicts& v, bool within, const std::string& what) {
  EXPECT_EQ(v.best_first, within) << what << ": best-first";
  EXPECT_EQ(v.optimal, within) << what << ": optimal";
  EXPECT_EQ(v.audit, within) << what << ": audit";
  EXPECT_EQ(v.executor_paper, within) << what << ": the executor's plan check (paper)";
  EXPECT_EQ(v.executor_viability, within) << what << ": the executor's plan check (viability)";
  if (v.smoother_judged) {
    EXPECT_EQ(v.smoother, within) << what << ": smoother";
  }
}

TEST(SpeedLimit, AMoveOfExactlyVmaxDtIsWithinAndOneBeyondTheToleranceIsNotForEveryComponent) {
  const double v_mps = 2.0, dt_s = 0.1;
  for (int n = 0; n < 8; ++n) {
    const double heading = 0.37 + 0.79 * n;
    // Exactly v_max dt, one ulp over it (the positions round by that much: within), and
    // just beyond the tolerance (not within).
    const double at = v_mps * dt_s, ulp_over = std::nextafter(at, 1.0), beyond = at + 1.01 * kStepLimitTolerance_m;
    for (const double move : {at, ulp_over, beyond}) {
      const FollowCase c(move, heading, 8);
      ObserverParams loose = c.p;
      loose.v_max_mps = 100;
      const CameraPlan reference = planBestFirst(SightIndex(c.g, c.p.camera_radius_m), c.target, loose, {});
      ASSERT_TRUE(reference.found);
      char what[96];
      std::snprintf(what, sizeof what, "heading %.2f rad, a move of v_max dt %+.3g m", heading, move - at);
      expectAll(judge(c, reference, v_mps, true), move != beyond, what);
    }
  }
}

TEST(SpeedLimit, AtTheLastBitEveryComponentFlipsAtTheSameVmax) {
  // For moves in many directions, the pair of adjacent v_max values at which the predicate
  // flips: every component finds the move within at the one and over v_max at the other.
  for (int n = 0; n < 24; ++n) {
    const double heading = 0.37 + 0.53 * n, move = 0.11 + 0.017 * n;
    SCOPED_TRACE("heading " + std::to_string(heading) + " rad, move " + std::to_string(move) + " m");
    // The plans' one move, from the guide's, as the components compute positions.
    const FollowCase c(move, heading, 2);
    const CTSpace ct = makeCTSpace(2, c.p);
    const SightIndex S(c.g, c.p.camera_radius_m);
    const Legality L(S, c.target, ct);
    double u0, v0, u1, v1;
    L.observerAt(0, 0, 0, u0, v0), L.observerAt(1, 0, 0, u1, v1);
    double v_in, v_out;
    knifeEdge(u1 - u0, v1 - v0, c.p.dt_s, v_in, v_out);
    ASSERT_EQ(std::nextafter(v_in, 0.0), v_out);
    ObserverParams loose = c.p;
    loose.v_max_mps = 100;
    const CameraPlan reference = planBestFirst(S, c.target, loose, {});
    ASSERT_TRUE(reference.found);
    expectAll(judge(c, reference, v_in, false), true, "v_in");
    expectAll(judge(c, reference, v_out, false), false, "v_out");

    // A command: the guide stands, l has two cells; a push of one l step at t_c = 0 moves the
    // camera l_step along its line of sight, accepted at v_in, Speed at v_out, in both modes.
    FollowCase stand(0.0, heading, 3);
    stand.p.l_max_m = stand.p.l_min_m + stand.p.l_step_m * (1 + 0.13 * n / 24);  // 2 l cells, the step varies
    stand.p.l_step_m = stand.p.l_max_m - stand.p.l_min_m;
    const CTSpace cs = makeCTSpace(3, stand.p);
    ASSERT_EQ(cs.n_l, 2);
    const SightIndex SS(stand.g, stand.p.camera_radius_m);
    const Legality LS(SS, stand.target, cs);
    LS.observerAt(0, 0, 0, u0, v0), LS.observerAt(1, 1, 0, u1, v1);
    knifeEdge(u1 - u0, v1 - v0, stand.p.dt_s, v_in, v_out);
    for (const double v : {v_in, v_out}) {
      ObserverParams p = stand.p;
      p.v_max_mps = v;
      const CameraPlan plan = planOptimal(SS, stand.target, p, {});
      ASSERT_TRUE(plan.found);
      ASSERT_EQ(plan.steps[0].i, 0);
      ASSERT_EQ(plan.steps[1].i, 0) << "the plan stands";
      for (const OnlineMode mode : {OnlineMode::Paper, OnlineMode::Viability}) {
        OnlineExecutor ex(plan, SS, stand.target, p, {}, mode);
        ASSERT_TRUE(ex.ready()) << ex.message();
        const OnlineStepResult r = ex.step({p.l_step_m, 0});
        EXPECT_EQ(r.accepted, v == v_in) << toString(mode) << " at " << (v == v_in ? "v_in" : "v_out");
        if (v == v_out) {
          EXPECT_EQ(r.reason, OnlineReason::Speed) << toString(mode);
        }
      }
    }
  }
}

}  // namespace
}  // namespace tourgen
