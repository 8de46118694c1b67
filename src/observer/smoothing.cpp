// A smooth camera with the planners' guarantee (see smoothing.h).
//
// The problem: minimise over the positions x_k [m] (u and v interleaved, one banded system)
//   sum_k track_w_k [track_r_k (e_r.(x_k - y_k))^2 + track_t_k (e_t.(x_k - y_k))^2]  tracking
//   + sum_k accel_w_k |x_{k-1} - 2 x_k + x_{k+1}|^2                                  acceleration
//   + sum_k jerk_w_k |-x_{k-1} + 3 x_k - 3 x_{k+1} + x_{k+2}|^2                       jerk
//   + guide_frame_w sum_k |x_{k+1} - g_{k+1} - R_k (x_k - g_k)|^2     motion in the guide's frame
// y the plan's positions [m]; e_r, e_t along and across the plan's line of sight, stiff as
// equation (1) charges a change of l (w2) and of alpha (w3) there; R_k the guide's turn from
// k to k + 1, so the last term is the Paper f4's distance (World f4: x_{k+1} - x_k). The
// weights have no unit (per unit of tracking). The normal equations are symmetric positive
// definite with half-width 7, solved by a banded Cholesky in O(T). accel_w, jerk_w and
// guide_frame_w scale with powers of tau_steps, the time scale in steps.
// Held steps (the start, pinned steps, steps frozen while another part is repaired) get a
// weight so large that they do not move, and are then set exactly; a repair round solves
// only the window around what changed. Each solution is projected into CT''s ranges of l
// and alpha before it is checked. A stretch solved again after the rounds (smoothing.h)
// adds rows n_k . x_k = r_k (n_k a unit vector away from the obstacle or range limit a step
// or frame failed at), one per pushed step, which keep the half-width.
// With height levels the heights h_k [m] are a second system of half-width 3 with the same
// weights per step: track_w track_z (h_k - h_plan_k)^2, the acceleration and jerk of h, and
// guide_frame_w (h_{k+1} - h_k)^2 (f4 counts a change of height as motion); it is solved
// after the positions in every solve, and the checks are the 3D ones (smoothing.h).
#include "tourgen/observer/smoothing.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>

#include "tourgen/base/units.h"
#include "tourgen/base/timing.h"
#include "tourgen/layout/audit.h"
#include "tourgen/layout/height_columns.h"
#include "tourgen/observer/distance_map.h"
#include "tourgen/observer/speed_limit.h"

namespace tourgen {
namespace {

/// Solves M x = b, M symmetric positive definite with half-width H given as
/// m[k * (H + 1) + d] = M(k, k + d); b is overwritten by x. O(n H^2).
void solveBanded(int n, int H, const std::vector<double>& m, std::vector<double>& b) {
  const int W = H + 1;
  // L(k, k - d) in L[k * W + d].
  std::vector<double> L(static_cast<std::size_t>(n) * W, 0.0);
  auto at = [&](int k, int d) -> double& { return L[static_cast<std::size_t>(k) * W + d]; };
  for (int k = 0; k < n; ++k) {
    for (int d = H; d >= 1; --d) {
      const int j = k - d;
      if (j < 0) continue;
      double sum = m[static_cast<std::size_t>(j) * W + d];  // M(j, k)
      for (int i = std::max(0, k - H); i < j; ++i) sum -= at(k, k - i) * at(j, j - i);
      at(k, d) = sum / at(j, 0);
    }
    double sum = m[static_cast<std::size_t>(k) * W];
    for (int d = 1; d <= H && k - d >= 0; ++d) sum -= at(k, d) * at(k, d);
    at(k, 0) = std::sqrt(std::max(sum, 1e-300));
  }
  for (int k = 0; k < n; ++k) {
    double sum = b[k];
    for (int d = 1; d <= H && k - d >= 0; ++d) sum -= at(k, d) * b[k - d];
    b[k] = sum / at(k, 0);
  }
  for (int k = n - 1; k >= 0; --k) {
    double sum = b[k];
    for (int d = 1; d <= H && k + d < n; ++d) sum -= at(k + d, d) * b[k + d];
    b[k] = sum / at(k, 0);
  }
}

/// A least-squares system of half-width H in its normal equations, over the unknowns
/// first .. first + n - 1 only: a row's terms on other unknowns are constants (value(g))
/// moved to its right-hand side. A row r . x - rhs, weighted by w, adds w r r^T to M and
/// w rhs r to b. The path smoother interleaves u_k at 2k and v_k at 2k + 1 (H = 7: jerk
/// couples four steps); the look direction has one unknown per step (H = 3).
template <int H>
struct BandedSystem {
  int first, n;
  std::vector<double> m, b;
  BandedSystem(int first_unknown, int unknowns)
      : first(first_unknown), n(unknowns), m(static_cast<std::size_t>(unknowns) * (H + 1), 0.0), b(unknowns, 0.0) {}
  template <int N, class Value>
  void row(const int (&idx)[N], const double (&coef)[N], double rhs, double w, const Value& value) {
    bool inside[N], any = false;
    for (int p = 0; p < N; ++p) {
      inside[p] = idx[p] >= first && idx[p] < first + n;
      any |= inside[p];
      if (!inside[p]) rhs -= coef[p] * value(idx[p]);
    }
    if (!any) return;
    for (int p = 0; p < N; ++p) {
      if (!inside[p]) continue;
      const int ip = idx[p] - first;
      b[ip] += w * rhs * coef[p];
      for (int q = 0; q < N; ++q) {
        const int d = idx[q] - idx[p];
        if (inside[q] && d >= 0) m[static_cast<std::size_t>(ip) * (H + 1) + d] += w * coef[p] * coef[q];
      }
    }
  }
  void solve() { solveBanded(n, H, m, b); }  // b becomes x
};

// The objective's weights per unit of tracking, times powers of the time scale in steps.
constexpr double kAccelShare = 0.125, kJerkShare = 0.4, kGuideFrameShare = 1.0;

}  // namespace

void cameraBetween(const TargetState& g0, const TargetState& g1, const CameraStep& c0, const CameraStep& c1, double f,
                   double& cu, double& cv, double& gu, double& gv) {
  gu = g0.u_m + (g1.u_m - g0.u_m) * f, gv = g0.v_m + (g1.v_m - g0.v_m) * f;
  const double heading = g0.heading_rad + wrapAngle(g1.heading_rad - g0.heading_rad) * f;
  const double l = c0.l_m + (c1.l_m - c0.l_m) * f, alpha = c0.alpha_rad + (c1.alpha_rad - c0.alpha_rad) * f;
  cu = gu + l * std::cos(heading + M_PI + alpha), cv = gv + l * std::sin(heading + M_PI + alpha);
}

int samplesBetweenSteps(double fps, double dt) {
  if (!(fps > 0) || !(dt > 0)) return 4;
  // n + 1 = m frames, m >= 2 and n >= 4: every frame time is a sample, with samples between.
  const double frames = std::max(1.0, std::ceil(fps * dt - 1e-9));
  const double m = std::max(2.0, std::ceil(5.0 / frames));
  return static_cast<int>(std::clamp(m * frames - 1, 4.0, 64.0));
}

CameraMotion cameraMotion(const std::vector<CameraStep>& s, const std::vector<TargetState>& target, double dt) {
  CameraMotion m;
  const int n = static_cast<int>(s.size());
  if (n != static_cast<int>(target.size()) || n < 2 || !(dt > 0)) return m;
  double sum2 = 0;
  int count = 0;
  for (int k = 0; k + 1 < n; ++k)
    m.speed_max_mps = std::max(m.speed_max_mps, std::hypot(s[k + 1].u_m - s[k].u_m, s[k + 1].v_m - s[k].v_m) / dt);
  for (int k = 1; k + 1 < n; ++k) {
    const double au = (s[k + 1].u_m - 2 * s[k].u_m + s[k - 1].u_m) / (dt * dt);
    const double av = (s[k + 1].v_m - 2 * s[k].v_m + s[k - 1].v_m) / (dt * dt);
    const double a2 = au * au + av * av;
    sum2 += a2, ++count;
    m.accel_max_mps2 = std::max(m.accel_max_mps2, std::sqrt(a2));
    const double pu = s[k].u_m - s[k - 1].u_m, pv = s[k].v_m - s[k - 1].v_m;
    const double qu = s[k + 1].u_m - s[k].u_m, qv = s[k + 1].v_m - s[k].v_m;
    const double thr = kReversalSpeedMps * dt;
    if (pu * qu + pv * qv < 0 && std::hypot(pu, pv) > thr && std::hypot(qu, qv) > thr) ++m.reversals;
  }
  m.accel_rms_mps2 = count ? std::sqrt(sum2 / count) : 0;
  for (int k = 1; k + 2 < n; ++k) {
    const double ju = (s[k + 2].u_m - 3 * s[k + 1].u_m + 3 * s[k].u_m - s[k - 1].u_m) / (dt * dt * dt);
    const double jv = (s[k + 2].v_m - 3 * s[k + 1].v_m + 3 * s[k].v_m - s[k - 1].v_m) / (dt * dt * dt);
    m.jerk_max_mps3 = std::max(m.jerk_max_mps3, std::hypot(ju, jv));
  }
  std::vector<double> yaw(n);
  for (int k = 0; k < n; ++k)
    yaw[k] = std::atan2(target[k].v_m - s[k].v_m, target[k].u_m - s[k].u_m) + s[k].beta_rad;
  double prev_rate = 0;
  for (int k = 0; k + 1 < n; ++k) {
    const double rate = wrapAngle(yaw[k + 1] - yaw[k]) / dt;
    m.yaw_rate_max_dps = std::max(m.yaw_rate_max_dps, std::fabs(rate) * 180 / M_PI);
    if (k > 0) m.yaw_accel_max_dps2 = std::max(m.yaw_accel_max_dps2, std::fabs(rate - prev_rate) / dt * 180 / M_PI);
    prev_rate = rate;
  }
  for (int k = 0; k + 1 < n; ++k) {
    const double dh = s[k + 1].h_m - s[k].h_m;
    if (std::isfinite(dh)) m.vertical_speed_max_mps = std::max(m.vertical_speed_max_mps, std::fabs(dh) / dt);
    if (k == 0) continue;
    const double ah = (s[k + 1].h_m - 2 * s[k].h_m + s[k - 1].h_m) / (dt * dt);
    if (std::isfinite(ah)) m.vertical_accel_max_mps2 = std::max(m.vertical_accel_max_mps2, std::fabs(ah));
  }
  return m;
}

void dampViewAngles(CameraPlan& plan, const std::vector<TargetState>& target, double dt, double max_beta,
                    double time_scale_s, double framing, double max_yaw_accel) {
  // Offline, so without the lag of a causal filter: the look direction psi of least squared
  // angular acceleration and jerk near theta, the direction to the guide plus the framing
  // (unwrapped), with |psi - theta| <= max_beta; where psi leaves that band it is pulled
  // back (a larger tracking weight there), where it turns faster than max_yaw_accel it is
  // smoothed harder, a bounded number of rounds; what is still outside is clamped.
  const int n = static_cast<int>(std::min(plan.steps.size(), target.size()));
  if (n == 0) return;
  std::vector<double> theta(n);
  for (int k = 0; k < n; ++k) {
    const CameraStep& s = plan.steps[k];
    const double to_guide_rad = std::atan2(target[k].v_m - s.v_m, target[k].u_m - s.u_m) + framing;
    theta[k] = k == 0 ? to_guide_rad : theta[k - 1] + wrapAngle(to_guide_rad - theta[k - 1]);
  }
  const double tau_steps = std::max(time_scale_s, dt) / dt;
  const double accel_w0 = kAccelShare * std::pow(tau_steps, 4), jerk_w0 = kJerkShare * std::pow(tau_steps, 6);
  std::vector<double> track_w(n, 1.0), accel_w(n, accel_w0), jerk_w(n, jerk_w0), psi = theta;
  track_w[0] = track_w[n - 1] = 1e12;  // the first and the last view are framed exactly
  const double band = std::max(0.0, max_beta - 1e-6), acc_lim = max_yaw_accel * dt * dt;
  for (int round = 0; round < 30 && n >= 4; ++round) {
    BandedSystem<3> ls(0, n);
    auto none = [](int) { return 0.0; };  // every unknown is in the system
    for (int k = 0; k < n; ++k) ls.row({k}, {1.0}, theta[k], track_w[k], none);
    for (int r = 1; r + 1 < n; ++r) ls.row({r - 1, r, r + 1}, {1.0, -2.0, 1.0}, 0.0, accel_w[r], none);
    for (int r = 1; r + 2 < n; ++r) ls.row({r - 1, r, r + 1, r + 2}, {-1.0, 3.0, -3.0, 1.0}, 0.0, jerk_w[r], none);
    ls.solve();
    psi = ls.b;
    bool changed = false;
    for (int k = 0; k < n; ++k)
      if (std::fabs(psi[k] - theta[k] + framing) > band) {
        for (int q = std::max(0, k - 2); q <= std::min(n - 1, k + 2); ++q) track_w[q] = std::min(track_w[q] * 3, 1e12);
        changed = true;
      }
    if (!changed)
      for (int k = 1; k + 1 < n; ++k)
        if (std::fabs(psi[k + 1] - 2 * psi[k] + psi[k - 1]) > acc_lim && accel_w[k] < 4096 * accel_w0) {
          for (int q = std::max(1, k - 2); q <= std::min(n - 2, k + 2); ++q) accel_w[q] *= 2, jerk_w[q] *= 2;
          changed = true;
        }
    if (!changed) break;
  }
  for (int k = 0; k < n; ++k) plan.steps[k].beta_rad = std::clamp(wrapAngle(psi[k] - theta[k] + framing), -max_beta, max_beta);
}

namespace {

// What a step's position is held to in a solve: free, frozen where it is (the rest of the
// path, while a window is repaired), or pinned to the plan's own configuration.
enum : uint8_t { kFree = 0, kFrozen = 1, kPinned = 2 };
// A move from k - 1 to k: legal; over v_max; (with levels) over vz_max; not clear between
// its steps; not clear between its steps where the plan's own move is not either.
enum class Move { Ok, Speed, Climb, Between, RawBetween };

constexpr double kPull = 3;  // a failed check multiplies the tracking weight near it by this
// A step pushed away from an obstacle: at most kMaxPushes times, the first with weight
// kPushWeight (1 + accel_w0), each further one kPushGrowth times the last, kPushMargin_m
// beyond the nearest legal position times (1 + the pushes so far).
constexpr int kMaxPushes = 8;
constexpr double kPushWeight = 1.0, kPushGrowth = 4, kPushMargin_m = 0.01;
constexpr int kRepairRounds = 60;  // solve-and-push rounds of a stretch solved again
// The nearest legal position is looked for in kDirs directions on rings kRing_m apart, out
// to kPushReach_m.
constexpr int kDirs = 48;
constexpr double kRing_m = 0.01, kPushReach_m = 0.6;
// With levels, a step that fails at its height tracks the nearest legal height at its
// position instead (kHeightScan_m apart, out to kHeightReach_m, kHeightMargin_m beyond it
// when that is legal too), at most kMaxHeightRetargets times; then the plan's height.
constexpr double kHeightScan_m = 0.02, kHeightReach_m = 1.2, kHeightMargin_m = 0.05;
constexpr int kMaxHeightRetargets = 4;

/// The pushes one round of a stretch's repair asks for: per step the longest move wanted
/// [m], and the steps in the order first asked (-1: a pull back for v_max, no push).
struct PushRequests {
  std::vector<double> want_u, want_v;
  std::vector<int> steps;
  bool give_up = false;  ///< a failure with no legal position near it, or pushed too often
};

/// One run of smoothCameraPath: the plan, the objective's weights per step, the current
/// solution and what each step is held to. smoothCameraPath calls its phases in order:
/// the rounds (runRounds), the stretches over max_accel (repairOverAccel), the result.
struct PathSmoother {
  PathSmoother(const std::vector<CameraStep>& plan_steps, const SightIndex& sight_index,
               const std::vector<TargetState>& guide, const ObserverParams& p, const std::vector<ViewPreference>& prefs,
               const SmoothingParams& smoothing, const ObstacleAudit* exact_audit, SmoothingReport& report);

  // Setting up (the constructor).
  void setTrackingStiffness(const std::vector<ViewPreference>& prefs);
  void setHeightStiffness(const std::vector<ViewPreference>& prefs);
  void setFrameFractions();

  // The banded system and the projection into CT''.
  void solve(int wlo, int whi);
  void solveHeights(int wlo, int whi);
  CameraStep toStep(int k, double u, double v) const;

  // The planners' checks of steps, moves and the frames between them.
  bool legalAt(double u, double v, double h, double gu, double gv) const;
  bool sweepFree(const CameraStep& a, const CameraStep& b) const;
  bool stateOk(int k) const;
  bool betweenOk(const std::vector<CameraStep>& path, int k, double* at_f = nullptr) const;
  Move moveOk(int k);
  bool inRange(const TargetState& g, double u, double v) const;
  bool nearestLegal(double u, double v, double h, double gu, double gv, const TargetState* g, double margin_m,
                    double& du, double& dv) const;
  bool exactClear(int k) const;

  // The rounds.
  void runRounds();
  void solveAndProject(int lo, int hi);
  void checkRound(int lo, int hi, std::vector<int>& bad, std::vector<int>& stuck, std::vector<int>& heights);
  void pullBack(const std::vector<int>& bad, std::vector<int>& changed);
  void retarget(int k);
  bool retargetHeight(int k);
  bool retargetMoveHeight(int k);
  bool fixClimb(int k);
  void heavierHeight(int k);
  bool nearestLegalHeight(double u, double v, double h, double gu, double gv, double first_sign, double& out_h) const;
  void smoothHarder(std::vector<int>& changed);
  void auditExact(std::vector<int>& changed);
  void freeNear(std::vector<int>& changed, int& lo, int& hi);

  // The stretches still over max_accel, solved again with pushes.
  double accelAt(int k) const;
  double verticalAccelAt(int k) const;
  bool accelOver(int k) const;
  bool verticalOver(int k) const;
  bool reversalAt(int k) const;
  bool overAt(int k) const;
  void figuresOf(int lo_k, int hi_k, double& worst, int& reversals) const;
  void repairOverAccel();
  bool repairStretch(int wlo, int whi);
  bool solveStretch(int wlo, int whi);
  void wantPush(PushRequests& req, int wlo, int whi, int k, double du, double dv) const;
  void projectStretch(PushRequests& req, int wlo, int whi);
  void pushFailures(PushRequests& req, int wlo, int whi);
  bool smoothStretchHarder(int wlo, int whi);
  bool applyPushes(const PushRequests& req);

  // The result.
  void finish(CameraPlan& plan, const std::vector<ViewPreference>& prefs);

  const SightIndex& sight;
  const std::vector<TargetState>& target;  ///< the guide's state at each step
  const ObserverParams& op;
  const SmoothingParams& sp;
  const ObstacleAudit* exact;
  SmoothingReport& rep;
  const std::vector<CameraStep> raw;  ///< the plan as it came
  const int n_steps;
  CTSpace ct;
  double dt_s = 0;                    // CT''s time step [s]
  double step_limit_m = 0;            // the planners' v_max as the longest move [m]
  double tau_steps = 0;               // the time scale [steps]
  double accel_w0 = 0, jerk_w0 = 0, guide_frame_w = 0;  // the weights at the start
  double hold_w = 0;                  // a held step's tracking weight: it does not move
  double pull_cap = 0;                // the largest tracking weight before a step is pinned
  int reach_steps = 0;                // how far a local change is felt [steps]
  double accel_lim_m = 0, jerk_lim_m = 0;  // max_accel and max_jerk as differences of positions a step apart [m]
  double reversal_m = 0;              // a move this long or shorter is not moving
  bool world = false;                 // World f4: the guide-frame term is the world's motion
  // With height levels (and the sight index's columns): h is smoothed and checked in 3D.
  bool levels = false;
  double climb_limit_m = 0;                       // vz_max as the largest change of height a step [m]
  double vaccel_lim_m = 0, vjerk_lim_m = 0;       // max_accel and max_jerk for h, as differences [m]
  std::vector<double> xh, frozen_h, track_z;      // heights [m]: solution, frozen; h's tracking stiffness
  std::vector<double> yh;                         // what free steps' heights track: the plan's, or a nearer legal one [m]
  std::vector<int> height_retargets;              // per step, in the rounds (at most kMaxHeightRetargets)
  std::vector<double> height_w;                   // h's own tracking weight factor, raised by height repairs
  const DistanceMap* dm = nullptr;

  std::vector<uint8_t> hold;                    // kFree, kFrozen, kPinned
  std::vector<double> track_w, accel_w, jerk_w;  // the objective's weights per step
  std::vector<double> xu, xv;                   // the current solution [m]
  std::vector<double> frozen_u, frozen_v;       // where frozen steps are held [m]
  std::vector<double> yu, yv;                   // what free steps track: the plan, or a nearer legal point [m]
  std::vector<CameraStep> cur;                  // the current solution as steps
  std::vector<uint8_t> pulled, harder;          // for the report
  std::vector<int> fails;                       // checks failed per step, in the rounds
  // Pushes away from an obstacle: a row n_k . x_k = r_k (n a unit vector, weight push_w),
  // towards the nearest legal position found around a step or a frame that failed.
  std::vector<double> push_w, push_nu, push_nv, push_r;
  std::vector<int> pushes;
  std::vector<uint8_t> exact_pin;  // pinned because the exact audit refused the step
  // The tracking term's direction (along the plan's line of sight, unit) and stiffness
  // along and across it, per step.
  std::vector<double> dir_u, dir_v, track_r, track_t;
  std::vector<double> turn_cos, turn_sin;  // the guide's turn from k to k + 1
  // The frames' own fractions inside each move k - 1 -> k: frame_at[frame_from[k] ..
  // frame_from[k + 1]).
  std::vector<double> frame_at;
  std::vector<int> frame_from;
  std::vector<uint8_t> raw_between;  // the plan's own moves between its steps: 0 unknown, 1 clear, 2 not
  bool pinning = false, audited = false;  // the rounds' state: pin instead of pulling; exact audit done
};

PathSmoother::PathSmoother(const std::vector<CameraStep>& plan_steps, const SightIndex& sight_index,
                           const std::vector<TargetState>& guide, const ObserverParams& p,
                           const std::vector<ViewPreference>& prefs, const SmoothingParams& smoothing,
                           const ObstacleAudit* exact_audit, SmoothingReport& report)
    : sight(sight_index),
      target(guide),
      op(p),
      sp(smoothing),
      exact(exact_audit),
      rep(report),
      raw(plan_steps),
      n_steps(static_cast<int>(plan_steps.size())),
      ct(makeCTSpace(n_steps, p)) {
  dt_s = p.dt_s, step_limit_m = stepLimit_m(p.v_max_mps, p.dt_s);  // the planners' v_max
  // The weights, per unit of tracking (see the top of this file): the time scale tau in
  // steps, and fixed shares for acceleration, jerk and the guide-frame motion, measured on
  // the demo tour and the paper scenario (docs/smoothing.md: the trade-off against equation (1)).
  tau_steps = sp.time_scale_s / dt_s;
  accel_w0 = kAccelShare * std::pow(tau_steps, 4), jerk_w0 = kJerkShare * std::pow(tau_steps, 6);
  guide_frame_w = kGuideFrameShare * tau_steps * tau_steps;
  hold_w = 1e9 * (1 + accel_w0 + jerk_w0);
  reach_steps = static_cast<int>(std::ceil(4 * tau_steps)) + 8;
  accel_lim_m = sp.max_accel_mps2 * dt_s * dt_s, jerk_lim_m = sp.max_jerk_mps3 * dt_s * dt_s * dt_s;
  reversal_m = kReversalSpeedMps * dt_s;
  pull_cap = 1e-3 * hold_w;
  levels = ct.n_h > 1 && sight.columns();
  climb_limit_m = stepLimit_m(p.vz_max_mps, p.dt_s);
  vaccel_lim_m = accel_lim_m, vjerk_lim_m = jerk_lim_m;  // the same aims as the horizontal (smoothing.h)

  hold.assign(n_steps, kFree);
  hold[0] = kPinned;  // the start stays where the tour puts it
  track_w.assign(n_steps, 1.0), accel_w.assign(n_steps, accel_w0), jerk_w.assign(n_steps, jerk_w0);
  xu.resize(n_steps), xv.resize(n_steps), frozen_u.resize(n_steps), frozen_v.resize(n_steps), yu.resize(n_steps), yv.resize(n_steps);
  for (int k = 0; k < n_steps; ++k)
    xu[k] = frozen_u[k] = yu[k] = raw[k].u_m, xv[k] = frozen_v[k] = yv[k] = raw[k].v_m;
  cur = raw;
  pulled.assign(n_steps, 0), harder.assign(n_steps, 0);
  fails.assign(n_steps, 0);
  push_w.assign(n_steps, 0.0), push_nu.assign(n_steps, 0.0), push_nv.assign(n_steps, 0.0), push_r.assign(n_steps, 0.0);
  pushes.assign(n_steps, 0);
  exact_pin.assign(n_steps, 0);
  raw_between.assign(n_steps, 0);

  // The motion in the guide's frame from k to k + 1, the Paper f4 (guideFrameDistance): with
  // R_k the guide's turn from k to k + 1, r_k = x_{k+1} - g_{k+1} - R_k (x_k - g_k), linear in
  // x; |r_k| is f4's distance. (World f4: r_k = x_{k+1} - x_k.) Its square is in the
  // objective with weight guide_frame_w, so the smoothed path does not trade the plan's
  // steady view in the guide's frame for smoothness in the world more than it must.
  world = p.f4 == F4Mode::World;
  setTrackingStiffness(prefs);
  // The guide's turn from k to k + 1 (none for the world f4), for the guide-frame term.
  turn_cos.assign(n_steps, 1.0), turn_sin.assign(n_steps, 0.0);
  if (!world)
    for (int k = 0; k + 1 < n_steps; ++k) {
      const double turn_rad = wrapAngle(target[k + 1].heading_rad - target[k].heading_rad);
      turn_cos[k] = std::cos(turn_rad), turn_sin[k] = std::sin(turn_rad);
    }
  // The planners' tests; the distance map, when there is one, settles most lines of sight
  // without casting a ray (it is conservative, as in Legality::evaluate).
  dm = sight.distanceMap();
  setFrameFractions();
  if (levels) {
    xh.resize(n_steps), frozen_h.resize(n_steps), yh.resize(n_steps);
    for (int k = 0; k < n_steps; ++k) xh[k] = frozen_h[k] = yh[k] = raw[k].h_m;
    height_retargets.assign(n_steps, 0), height_w.assign(n_steps, 1.0);
    setHeightStiffness(prefs);
  }
}

/// The height's tracking stiffness per step, as setTrackingStiffness's: equation (1) charges
/// w5 / (h_max - h_min) per metre of h, against the horizontal terms' (whose shares sum to 2).
void PathSmoother::setHeightStiffness(const std::vector<ViewPreference>& prefs) {
  track_z.assign(n_steps, 1.0);
  const double l_range_m = std::max(op.l_max_m - op.l_min_m, 1e-9), alpha_range_rad = std::max(2 * op.alpha_range_rad, 1e-9);
  const double h_range_m = std::max(op.h_max_m - op.h_min_m, 1e-9);
  for (int k = 0; k < n_steps; ++k) {
    const ViewPreference pref = preferenceAt(prefs, k * dt_s, op);
    const double l_m = std::max(raw[k].l_m, 1e-6);
    const double cost_r = pref.w[1] / l_range_m, cost_t = pref.w[2] / (alpha_range_rad * l_m), cost_z = pref.w5 / h_range_m;
    const double horizontal = cost_r * cost_r + cost_t * cost_t;
    if (horizontal > 0) track_z[k] = std::clamp(2 * cost_z * cost_z / horizontal, 0.02, 50.0);
  }
}

/// The tracking term's stiffness along and across the plan's line of sight at each step:
/// equation (1) charges w2 / (l_max - l_min) per metre of l and w3 / (2 alpha_range) per
/// radian of alpha, l metres sideways; the two shares sum to 2 (1 and 1 when they agree).
void PathSmoother::setTrackingStiffness(const std::vector<ViewPreference>& prefs) {
  dir_u.resize(n_steps), dir_v.resize(n_steps), track_r.assign(n_steps, 1.0), track_t.assign(n_steps, 1.0);
  const double l_range_m = std::max(op.l_max_m - op.l_min_m, 1e-9), alpha_range_rad = std::max(2 * op.alpha_range_rad, 1e-9);
  for (int k = 0; k < n_steps; ++k) {
    const TargetState& g = target[k];
    const double l_m = std::max(raw[k].l_m, 1e-6);
    dir_u[k] = (raw[k].u_m - g.u_m) / l_m, dir_v[k] = (raw[k].v_m - g.v_m) / l_m;
    const ViewPreference pref = preferenceAt(prefs, k * dt_s, op);
    const double cost_r = pref.w[1] / l_range_m, cost_t = pref.w[2] / (alpha_range_rad * l_m);  // per metre
    const double sr = cost_r * cost_r, st = cost_t * cost_t;
    if (sr + st > 0) track_r[k] = 2 * sr / (sr + st), track_t[k] = 2 * st / (sr + st);
    track_r[k] = std::max(track_r[k], 0.02), track_t[k] = std::max(track_t[k], 0.02);
  }
}

/// The frames' own fractions inside each move k - 1 -> k: frame n lies at s = (n / fps) / dt
/// steps, at fraction s - (k - 1) of the move from k - 1 = floor(s), computed as framePoses
/// does (a frame exactly on a step is the step, checked as such).
void PathSmoother::setFrameFractions() {
  frame_from.assign(n_steps + 1, 0);
  if (!(sp.frame_rate_fps > 0)) return;
  const double per_step = sp.frame_rate_fps * dt_s;  // frames per step, not always whole
  for (int k = 1; k < n_steps; ++k) {
    frame_from[k] = static_cast<int>(frame_at.size());
    for (long n = std::max(0L, static_cast<long>(std::floor((k - 1) * per_step)) - 1);; ++n) {
      const double s = (n / sp.frame_rate_fps) / dt_s;
      if (s >= k) break;
      if (s > k - 1) frame_at.push_back(s - (k - 1));
    }
  }
  frame_from[n_steps] = static_cast<int>(frame_at.size());
}

/// Solves for the steps wlo..whi; the others keep their positions (constants here).
void PathSmoother::solve(int wlo, int whi) {
  BandedSystem<7> ne(2 * wlo, 2 * (whi - wlo + 1));
  auto value = [&](int unknown) { return unknown % 2 ? xv[unknown / 2] : xu[unknown / 2]; };
  for (int k = wlo; k <= whi; ++k) {
    const double w = hold[k] ? hold_w : track_w[k];
    const double tu = hold[k] == kPinned ? raw[k].u_m : (hold[k] == kFrozen ? frozen_u[k] : yu[k]);
    const double tv = hold[k] == kPinned ? raw[k].v_m : (hold[k] == kFrozen ? frozen_v[k] : yv[k]);
    if (hold[k]) {
      ne.row({2 * k}, {1.0}, tu, w, value);
      ne.row({2 * k + 1}, {1.0}, tv, w, value);
      continue;
    }
    // Along the plan's line of sight (a change of l) and across it (of alpha), each as
    // stiff as equation (1) weighs it there (track_r, track_t).
    const double er_u = dir_u[k], er_v = dir_v[k];
    ne.row({2 * k, 2 * k + 1}, {er_u, er_v}, er_u * tu + er_v * tv, w * track_r[k], value);
    ne.row({2 * k, 2 * k + 1}, {-er_v, er_u}, -er_v * tu + er_u * tv, w * track_t[k], value);
    if (push_w[k] > 0) ne.row({2 * k, 2 * k + 1}, {push_nu[k], push_nv[k]}, push_r[k], push_w[k], value);
  }
  for (int r = std::max(1, wlo - 1); r + 1 < n_steps && r <= whi + 1; ++r)
    for (int ax = 0; ax < 2; ++ax)
      ne.row({2 * (r - 1) + ax, 2 * r + ax, 2 * (r + 1) + ax}, {1.0, -2.0, 1.0}, 0.0, accel_w[r], value);
  for (int r = std::max(1, wlo - 2); r + 2 < n_steps && r <= whi + 1; ++r)
    for (int ax = 0; ax < 2; ++ax)
      ne.row({2 * (r - 1) + ax, 2 * r + ax, 2 * (r + 1) + ax, 2 * (r + 2) + ax}, {-1.0, 3.0, -3.0, 1.0}, 0.0, jerk_w[r],
             value);
  for (int k = std::max(0, wlo - 1); k + 1 < n_steps && k <= whi; ++k) {
    const TargetState &g0 = target[k], &g1 = target[k + 1];
    const double co = turn_cos[k], si = turn_sin[k];
    // r = x1 - R x0 - (g1 - R g0); world: x1 - x0.
    const double bu = world ? 0.0 : g1.u_m - (co * g0.u_m - si * g0.v_m);
    const double bv = world ? 0.0 : g1.v_m - (si * g0.u_m + co * g0.v_m);
    ne.row({2 * k, 2 * k + 1, 2 * k + 2}, {-co, si, 1.0}, bu, guide_frame_w, value);
    ne.row({2 * k, 2 * k + 1, 2 * k + 3}, {-si, -co, 1.0}, bv, guide_frame_w, value);
  }
  ne.solve();
  for (int k = wlo; k <= whi; ++k) {
    if (hold[k] == kPinned) xu[k] = raw[k].u_m, xv[k] = raw[k].v_m;
    else if (hold[k] == kFrozen) xu[k] = frozen_u[k], xv[k] = frozen_v[k];
    else xu[k] = ne.b[2 * (k - wlo)], xv[k] = ne.b[2 * (k - wlo) + 1];
  }
  if (levels) solveHeights(wlo, whi);
}

/// The heights of steps wlo..whi (the others constants): tracking the plan's height (or the
/// nearer legal one retargetHeight found), the acceleration and jerk of h with the positions'
/// weights, and the change of height (f4).
void PathSmoother::solveHeights(int wlo, int whi) {
  BandedSystem<3> ne(wlo, whi - wlo + 1);
  auto value = [&](int k) { return xh[k]; };
  for (int k = wlo; k <= whi; ++k) {
    const double th = hold[k] == kFrozen ? frozen_h[k] : (hold[k] == kPinned ? raw[k].h_m : yh[k]);
    ne.row({k}, {1.0}, th, hold[k] ? hold_w : track_w[k] * track_z[k] * height_w[k], value);
  }
  for (int r = std::max(1, wlo - 1); r + 1 < n_steps && r <= whi + 1; ++r)
    ne.row({r - 1, r, r + 1}, {1.0, -2.0, 1.0}, 0.0, accel_w[r], value);
  for (int r = std::max(1, wlo - 2); r + 2 < n_steps && r <= whi + 1; ++r)
    ne.row({r - 1, r, r + 1, r + 2}, {-1.0, 3.0, -3.0, 1.0}, 0.0, jerk_w[r], value);
  for (int k = std::max(0, wlo - 1); k + 1 < n_steps && k <= whi; ++k)
    ne.row({k, k + 1}, {-1.0, 1.0}, 0.0, guide_frame_w, value);
  ne.solve();
  for (int k = wlo; k <= whi; ++k)
    xh[k] = hold[k] == kPinned ? raw[k].h_m : (hold[k] == kFrozen ? frozen_h[k] : ne.b[k - wlo]);
}

/// The step of position (u, v) at k: l and α in the guide's frame, then the position again
/// from them exactly as the audit computes it, so the two agree to the last bit.
CameraStep PathSmoother::toStep(int k, double u, double v) const {
  if (hold[k] == kPinned) return raw[k];
  const TargetState& g = target[k];
  CameraStep s;
  // Projected into CT''s ranges of l and alpha (the plan often runs along l_min or the
  // angle's limit; a solution a hair outside is put on the limit, not pulled back).
  s.l_m = std::clamp(std::hypot(u - g.u_m, v - g.v_m), op.l_min_m, op.l_max_m);
  s.alpha_rad = std::clamp(wrapAngle(std::atan2(v - g.v_m, u - g.u_m) - g.heading_rad - M_PI), -op.alpha_range_rad,
                           op.alpha_range_rad);
  const double ang = g.heading_rad + M_PI + s.alpha_rad;
  s.u_m = g.u_m + s.l_m * std::cos(ang), s.v_m = g.v_m + s.l_m * std::sin(ang);
  s.i = static_cast<int>(std::clamp<long>(std::lround((s.l_m - op.l_min_m) / op.l_step_m), 0, ct.n_l - 1));
  s.j = ct.alphaIndex(s.alpha_rad);
  s.beta_rad = raw[k].beta_rad;
  s.h = raw[k].h, s.h_m = raw[k].h_m;  // one height
  if (levels) {  // continuous, inside CT''s range of heights; h the nearest level
    s.h_m = std::clamp(xh[k], op.h_min_m, op.h_max_m);
    s.h = static_cast<int>(std::clamp<long>(std::lround((s.h_m - op.h_min_m) / op.h_step_m), 0, ct.n_h - 1));
  }
  return s;
}

/// The camera at (u, v) seen from the guide at (gu, gv): its disk free, the line of sight clear.
/// With levels, at height h in the columns: its body free, its lines of sight to the guide's
/// chest and head clear (as auditCameraPlanInColumns).
bool PathSmoother::legalAt(double u, double v, double h, double gu, double gv) const {
  if (levels) return sight.bodyFree3d(u, v, h) && sight.sight3d(u, v, h, gu, gv);
  if (!sight.cameraFree(u, v)) return false;
  if (dm && dm->freeDistance(u, v, std::atan2(gv - v, gu - u)) >= std::hypot(gu - u, gv - v)) return true;
  return sight.lineOfSight(u, v, gu, gv);
}

/// Step k as it is now: inside CT''s ranges and legal (a pinned step is the plan's own).
bool PathSmoother::stateOk(int k) const {
  if (hold[k] == kPinned) return true;  // the plan's own step: legal
  const CameraStep& s = cur[k];
  return s.l_m >= op.l_min_m - 1e-9 && s.l_m <= op.l_max_m + 1e-9 && std::fabs(s.alpha_rad) <= op.alpha_range_rad + 1e-9 &&
         legalAt(s.u_m, s.v_m, s.h_m, target[k].u_m, target[k].v_m);
}

/// With levels: the body swept along the straight 3D move from a to b is free in the columns.
/// Each point of the disks of radius r along the segment lies within sqrt(r² + (d/2)²) of its
/// nearer end (d its horizontal length), and the body's heights within [min h − r, max h + r].
bool PathSmoother::sweepFree(const CameraStep& a, const CameraStep& b) const {
  const HeightColumns& c = *sight.columns();
  const double r = op.camera_radius_m, d = std::hypot(b.u_m - a.u_m, b.v_m - a.v_m);
  const double radius = std::sqrt(r * r + 0.25 * d * d);
  const double lo = c.floor_y_m + std::min(a.h_m, b.h_m) - r, hi = c.floor_y_m + std::max(a.h_m, b.h_m) + r;
  return bodyFree(c, a.u_m, -a.v_m, radius, lo, hi) && bodyFree(c, b.u_m, -b.v_m, radius, lo, hi);
}

/// The positions inside move k - 1 -> k of `path` (the samples, then the frames); at_f:
/// where the first one that fails lies.
bool PathSmoother::betweenOk(const std::vector<CameraStep>& path, int k, double* at_f) const {
  auto clearAt = [&](double f) {
    double cu, cv, gu, gv;
    cameraBetween(target[k - 1], target[k], path[k - 1], path[k], f, cu, cv, gu, gv);
    const double ch = path[k - 1].h_m + (path[k].h_m - path[k - 1].h_m) * f;  // as the frames interpolate it
    if (legalAt(cu, cv, ch, gu, gv)) return true;
    if (at_f) *at_f = f;
    return false;
  };
  for (int q = 1; q <= sp.samples_per_step; ++q)
    if (!clearAt(static_cast<double>(q) / (sp.samples_per_step + 1))) return false;
  for (int n = frame_from[k]; n < frame_from[k + 1]; ++n)
    if (!clearAt(frame_at[n])) return false;
  if (levels && !sweepFree(path[k - 1], path[k])) {
    if (at_f) *at_f = 0.5;
    return false;
  }
  return true;
}

/// The move from k - 1 to k as it is now (the plan's own moves between its steps checked
/// once, when needed).
Move PathSmoother::moveOk(int k) {
  const CameraStep &s0 = cur[k - 1], &s1 = cur[k];
  if (!moveWithinLimit(s1.u_m - s0.u_m, s1.v_m - s0.v_m, step_limit_m)) return Move::Speed;
  if (levels && !climbWithinLimit(s1.h_m - s0.h_m, climb_limit_m)) return Move::Climb;
  if (hold[k - 1] == kPinned && hold[k] == kPinned) return Move::Ok;  // the plan's own move, as it was
  if (betweenOk(cur, k)) return Move::Ok;
  if (!raw_between[k]) raw_between[k] = betweenOk(raw, k) ? 1 : 2;
  return raw_between[k] == 2 ? Move::RawBetween : Move::Between;
}

/// (u, v) inside CT''s ranges of l and alpha around the guide state g.
bool PathSmoother::inRange(const TargetState& g, double u, double v) const {
  const double l = std::hypot(u - g.u_m, v - g.v_m);
  const double al = wrapAngle(std::atan2(v - g.v_m, u - g.u_m) - g.heading_rad - M_PI);
  return l >= op.l_min_m && l <= op.l_max_m && std::fabs(al) <= op.alpha_range_rad;
}

/// The nearest legal position around (u, v) seen from the guide at (gu, gv), on rings of
/// kRing_m up to kPushReach_m: on the first ring with legal positions, the middle of its
/// longest run of legal directions (the way out of the obstacle, not along its edge). g:
/// keep l and alpha inside CT''s ranges around that guide state. Gives the move (du, dv) to
/// it, and further by `margin_m` that way when that is legal too; false when none is found.
bool PathSmoother::nearestLegal(double u, double v, double h, double gu, double gv, const TargetState* g,
                                double margin_m, double& du, double& dv) const {
  bool ok[kDirs];
  for (int ring = 1; ring * kRing_m <= kPushReach_m + 1e-12; ++ring) {
    const double r = ring * kRing_m;
    bool any = false;
    for (int d = 0; d < kDirs; ++d) {
      const double th = 2 * M_PI * d / kDirs, cu = u + r * std::cos(th), cv = v + r * std::sin(th);
      ok[d] = (!g || inRange(*g, cu, cv)) && legalAt(cu, cv, h, gu, gv);
      any |= ok[d];
    }
    if (!any) continue;
    int best = -1, best_len = -1;
    for (int d = 0; d < kDirs; ++d) {
      if (!ok[d] || ok[(d + kDirs - 1) % kDirs]) continue;  // the start of a run
      int len = 0;
      while (len < kDirs && ok[(d + len) % kDirs]) ++len;
      if (len > best_len) best_len = len, best = (d + len / 2) % kDirs;
    }
    if (best < 0) best = 0;  // every direction legal (not from a failed position)
    const double th = 2 * M_PI * best / kDirs;
    double reach = r + margin_m;
    const double out_u = u + reach * std::cos(th), out_v = v + reach * std::sin(th);
    if (!((!g || inRange(*g, out_u, out_v)) && legalAt(out_u, out_v, h, gu, gv))) reach = r;
    du = reach * std::cos(th), dv = reach * std::sin(th);
    return true;
  }
  return false;
}

/// Step k against the exact outlines: its disk and its line of sight.
bool PathSmoother::exactClear(int k) const {
  const CameraStep& s = cur[k];
  return exact->diskClear(s.u_m, s.v_m, std::max(op.camera_radius_m, 1e-9)) &&
         exact->segmentClear(s.u_m, s.v_m, target[k].u_m, target[k].v_m);
}

/// Rounds: solve; check the steps that may have changed; pull back where a check fails (or,
/// after max_rounds, pin); where all pass, smooth harder where the limits are exceeded; then
/// the exact audit, once the planners' tests pass everywhere. Ends when nothing changes.
void PathSmoother::runRounds() {
  int lo = 0, hi = n_steps - 1;  // the steps that may have changed since the last check
  for (;;) {
    ++rep.rounds;
    solveAndProject(lo, hi);
    // bad: pull back (or pin, after max_rounds); stuck: pin now — a move that is not clear
    // between its steps where the plan's own move is not either (pulling towards the plan
    // cannot clear it; the frames snap there as they do for the plan).
    // heights: (with levels) steps whose height now tracks a legal one, their position kept.
    std::vector<int> bad, stuck, heights;
    checkRound(lo, hi, bad, stuck, heights);
    std::vector<int> changed;  // steps whose weights change now
    for (int k : stuck)
      if (k > 0 && hold[k] != kPinned) hold[k] = kPinned, changed.push_back(k);
    for (int k : heights)
      if (k > 0 && hold[k] != kPinned) changed.push_back(k);
    if (!bad.empty()) {
      pullBack(bad, changed);
      if (changed.empty()) break;  // only the plan's own steps and moves: nothing else to do
    } else if (stuck.empty() && heights.empty() && !pinning && rep.rounds < sp.max_rounds) {
      smoothHarder(changed);
    }
    if (changed.empty() && exact && !audited) auditExact(changed);
    if (changed.empty()) break;
    freeNear(changed, lo, hi);
  }
}

/// Solves steps lo..hi and puts each into CT''s ranges (cur, and xu, xv where it moved).
void PathSmoother::solveAndProject(int lo, int hi) {
  solve(lo, hi);
  for (int k = lo; k <= hi; ++k) {
    cur[k] = toStep(k, xu[k], xv[k]);
    xu[k] = cur[k].u_m, xv[k] = cur[k].v_m;  // the projection, where it moved the step
    if (levels) xh[k] = cur[k].h_m;
  }
}

/// The checks of steps lo..hi and the moves into them and out of hi: a failed step goes
/// to `bad`, a failed move's two steps to `bad`, or to `stuck` where the plan's own move fails.
/// With levels, a failure that another height clears (a step, a frame, a climb over vz_max)
/// first retargets the heights (`heights`), the positions kept, a bounded number of times.
void PathSmoother::checkRound(int lo, int hi, std::vector<int>& bad, std::vector<int>& stuck, std::vector<int>& heights) {
  auto checkMove = [&](int k) {
    const Move mv = moveOk(k);
    if (mv == Move::Ok) return;
    const bool by_height = levels && ((mv == Move::Climb && fixClimb(k)) ||
                                      ((mv == Move::Between || mv == Move::RawBetween) && retargetMoveHeight(k)));
    if (by_height) heights.push_back(k - 1), heights.push_back(k);
    else if (mv == Move::RawBetween) stuck.push_back(k - 1), stuck.push_back(k);
    else bad.push_back(k - 1), bad.push_back(k);
  };
  for (int k = std::max(lo, 1); k <= hi; ++k) {
    if (stateOk(k)) checkMove(k);
    else if (levels && retargetHeight(k)) heights.push_back(k);
    else bad.push_back(k);
  }
  if (hi + 1 < n_steps) checkMove(hi + 1);
}

/// Each failed step pulled back towards the plan (a larger tracking weight near it), or
/// pinned after max_rounds or at the largest weight; the steps dealt with go to `changed`.
void PathSmoother::pullBack(const std::vector<int>& bad, std::vector<int>& changed) {
  if (rep.rounds >= sp.max_rounds) pinning = true;
  for (int k : bad) {
    if (k <= 0 || hold[k] == kPinned) continue;
    // Pinned: after max_rounds, or when its tracking weight is already as large as it
    // gets (the plan's own step is legal but a point next to it is not: a grazing line of
    // sight). Its neighbours then track the plan's steps too, so the path comes to the
    // pin within v_max.
    if (pinning || track_w[k] >= pull_cap) {
      hold[k] = kPinned;
      for (int q = std::max(1, k - 3); q <= std::min(n_steps - 1, k + 3); ++q) {
        yu[q] = raw[q].u_m, yv[q] = raw[q].v_m;
        if (levels) yh[q] = raw[q].h_m;
      }
      changed.push_back(k);
      continue;
    }
    for (int q = std::max(1, k - 2); q <= std::min(n_steps - 1, k + 2); ++q)
      track_w[q] = std::min(track_w[q] * kPull, pull_cap), pulled[q] = 1;
    // The first failure tracks the nearest in-range point (when that is the trouble),
    // a second one the plan's own step.
    if (fails[k]++ == 0) retarget(k);
    else yu[k] = raw[k].u_m, yv[k] = raw[k].v_m;
    if (levels) yh[k] = raw[k].h_m;
    changed.push_back(k);
  }
}

/// What a step that failed its check tracks from now on: when only the distance or the
/// angle left CT'' (the camera cut inside a turn of the guide), the nearest position with
/// both just inside, if that is legal, so the path bends around the limit instead of
/// snapping back to the plan's cells; else the plan's own position.
void PathSmoother::retarget(int k) {
  const TargetState& g = target[k];
  const CameraStep& s = cur[k];
  yu[k] = raw[k].u_m, yv[k] = raw[k].v_m;
  const double margin_l = 1e-3 * std::max(1.0, op.l_max_m - op.l_min_m), margin_a = 1e-3;
  const double l = std::clamp(s.l_m, op.l_min_m + margin_l, std::max(op.l_min_m + margin_l, op.l_max_m - margin_l));
  const double al = std::clamp(s.alpha_rad, -op.alpha_range_rad + margin_a,
                               std::max(-op.alpha_range_rad + margin_a, op.alpha_range_rad - margin_a));
  if (l == s.l_m && al == s.alpha_rad) return;
  const double ang = g.heading_rad + M_PI + al;
  const double u = g.u_m + l * std::cos(ang), v = g.v_m + l * std::sin(ang);
  if (legalAt(u, v, s.h_m, g.u_m, g.v_m)) yu[k] = u, yv[k] = v;
}

/// With levels: the nearest height to h, kHeightScan_m apart out to kHeightReach_m inside CT''s
/// range, at which the camera at (u, v) is legal seen from the guide at (gu, gv), and
/// kHeightMargin_m beyond it when that is legal too; the direction first_sign first on a tie.
bool PathSmoother::nearestLegalHeight(double u, double v, double h, double gu, double gv, double first_sign,
                                      double& out_h) const {
  for (int n = 1; n * kHeightScan_m <= kHeightReach_m + 1e-12; ++n)
    for (const double sgn : {first_sign, -first_sign}) {
      const double at = h + sgn * n * kHeightScan_m;
      if (at < op.h_min_m || at > op.h_max_m || !legalAt(u, v, at, gu, gv)) continue;
      const double further = std::clamp(at + sgn * kHeightMargin_m, op.h_min_m, op.h_max_m);
      out_h = legalAt(u, v, further, gu, gv) ? further : at;
      return true;
    }
  return false;
}

/// With levels, what step k's height tracks after a failed check: where the step itself
/// fails at its height, the nearest legal height at its position (the path then passes over
/// or under the obstacle there instead of being pulled back to the plan's level change, a
/// jump), towards the plan's height first, tracked harder. False (nothing changed) after
/// kMaxHeightRetargets tries, when the step is out of CT''s ranges, or with none found.
bool PathSmoother::retargetHeight(int k) {
  const CameraStep& s = cur[k];
  const TargetState& g = target[k];
  if (hold[k] == kPinned || height_retargets[k] >= kMaxHeightRetargets || !inRange(g, s.u_m, s.v_m)) return false;
  double h = raw[k].h_m;
  if (!nearestLegalHeight(s.u_m, s.v_m, s.h_m, g.u_m, g.v_m, raw[k].h_m >= s.h_m ? 1.0 : -1.0, h)) return false;
  ++height_retargets[k];
  yh[k] = h;
  heavierHeight(k);
  return true;
}

/// Step k's height tracked harder (kPull times, up to the largest tracking weight).
void PathSmoother::heavierHeight(int k) {
  const double base = track_w[k] * track_z[k];
  height_w[k] = std::min(height_w[k] * kPull, pull_cap / std::max(base, 1e-300));
}

/// With levels, a move k - 1 -> k over vz_max: the heights its ends track brought within
/// 0.9 vz_max dt of each other (the end retargeted less often moves), both tracked harder.
/// False when neither end may move (pinned, or retargeted kMaxHeightRetargets times).
bool PathSmoother::fixClimb(int k) {
  const int a = k - 1, b = k;
  const bool a_free = a > 0 && hold[a] != kPinned && height_retargets[a] < kMaxHeightRetargets;
  const bool b_free = hold[b] != kPinned && height_retargets[b] < kMaxHeightRetargets;
  if (!a_free && !b_free) return false;
  const double reach = 0.9 * op.vz_max_mps * dt_s;
  const int q = !a_free ? b : (!b_free ? a : (height_retargets[b] <= height_retargets[a] ? b : a));
  const int other = q == a ? b : a;
  const double want = hold[other] == kPinned ? raw[other].h_m : yh[other];
  yh[q] = std::clamp(yh[q], want - reach, want + reach);
  for (const int e : {a, b})
    if (e > 0 && hold[e] != kPinned && height_retargets[e] < kMaxHeightRetargets) ++height_retargets[e], heavierHeight(e);
  return true;
}

/// With levels, a move k - 1 -> k whose position between its steps fails at the height
/// interpolated there: both ends' heights (those not pinned, not retargeted too often) track
/// heights shifted by as much as the nearest legal height there is away. False when there is
/// nothing to do so (the failure is the sweep's, no legal height is near, or no end may move).
bool PathSmoother::retargetMoveHeight(int k) {
  double f = -1;
  if (betweenOk(cur, k, &f) || f < 0) return false;
  double cu, cv, gu, gv;
  cameraBetween(target[k - 1], target[k], cur[k - 1], cur[k], f, cu, cv, gu, gv);
  const double ch = cur[k - 1].h_m + (cur[k].h_m - cur[k - 1].h_m) * f;
  const double plan_h = raw[k - 1].h_m + (raw[k].h_m - raw[k - 1].h_m) * f;
  double h = ch;
  if (legalAt(cu, cv, ch, gu, gv) || !nearestLegalHeight(cu, cv, ch, gu, gv, plan_h >= ch ? 1.0 : -1.0, h)) return false;
  bool moved = false;
  for (const int q : {k - 1, k}) {
    if (q <= 0 || hold[q] == kPinned || height_retargets[q] >= kMaxHeightRetargets) continue;
    ++height_retargets[q];
    yh[q] = std::clamp(cur[q].h_m + (h - ch), op.h_min_m, op.h_max_m);
    heavierHeight(q);
    moved = true;
  }
  return moved;
}

/// Where every check passes: smoother (larger acceleration and jerk weights) around each
/// step over the acceleration or jerk aimed at, or reversing while moving; those go to `changed`.
void PathSmoother::smoothHarder(std::vector<int>& changed) {
  for (int k = 1; k + 1 < n_steps; ++k) {
    if (hold[k] == kPinned || accel_w[k] > 4096 * accel_w0) continue;
    const double au = xu[k + 1] - 2 * xu[k] + xu[k - 1], av = xv[k + 1] - 2 * xv[k] + xv[k - 1];
    bool over = au * au + av * av > accel_lim_m * accel_lim_m;
    if (!over && k + 2 < n_steps) {
      const double ju = xu[k + 2] - 3 * xu[k + 1] + 3 * xu[k] - xu[k - 1];
      const double jv = xv[k + 2] - 3 * xv[k + 1] + 3 * xv[k] - xv[k - 1];
      over = ju * ju + jv * jv > jerk_lim_m * jerk_lim_m;
    }
    if (!over) over = reversalAt(k);  // a direction reversal while moving, as cameraMotion counts it
    if (!over && levels) over = verticalOver(k);
    if (!over) continue;
    for (int q = std::max(1, k - 2); q <= std::min(n_steps - 2, k + 2); ++q) accel_w[q] *= 4, jerk_w[q] *= 4, harder[q] = 1;
    changed.push_back(k);
  }
}

/// The exact outlines, once the planners' tests pass everywhere: the steps they refuse are
/// pinned (and go to `changed`), and audited again after the pins.
void PathSmoother::auditExact(std::vector<int>& changed) {
  audited = true;
  for (int k = 1; k < n_steps; ++k) {
    if (hold[k] == kPinned || exactClear(k)) continue;
    hold[k] = kPinned, ++rep.exact_pinned, exact_pin[k] = 1;
    changed.push_back(k);
    pinning = true, audited = false;  // audit again after the pins
  }
}

/// The next round's window lo..hi: free within reach_steps of the changes, the rest held
/// where it is.
void PathSmoother::freeNear(std::vector<int>& changed, int& lo, int& hi) {
  std::sort(changed.begin(), changed.end());
  lo = std::max(0, changed.front() - reach_steps), hi = std::min(n_steps - 1, changed.back() + reach_steps);
  std::vector<uint8_t> near(n_steps, 0);
  for (int k : changed)
    for (int q = std::max(0, k - reach_steps); q <= std::min(n_steps - 1, k + reach_steps); ++q) near[q] = 1;
  for (int k = 0; k < n_steps; ++k) {
    if (hold[k] == kPinned) continue;
    hold[k] = near[k] ? kFree : kFrozen;
    if (!near[k]) frozen_u[k] = xu[k], frozen_v[k] = xv[k];
    if (!near[k] && levels) frozen_h[k] = xh[k];
  }
}

/// The acceleration at step k as a second difference of positions [m].
double PathSmoother::accelAt(int k) const {
  const double au = xu[k + 1] - 2 * xu[k] + xu[k - 1], av = xv[k + 1] - 2 * xv[k] + xv[k - 1];
  return std::sqrt(au * au + av * av);
}

/// The vertical acceleration at step k as a second difference of heights [m] (levels only).
double PathSmoother::verticalAccelAt(int k) const { return std::fabs(xh[k + 1] - 2 * xh[k] + xh[k - 1]); }

/// Step k over the acceleration aimed at: horizontally, or (with levels) vertically.
bool PathSmoother::accelOver(int k) const {
  return accelAt(k) > accel_lim_m || (levels && verticalAccelAt(k) > vaccel_lim_m);
}

/// With levels: step k's height over the acceleration or jerk aimed at.
bool PathSmoother::verticalOver(int k) const {
  if (verticalAccelAt(k) > vaccel_lim_m) return true;
  return k + 2 < n_steps && std::fabs(xh[k + 2] - 3 * xh[k + 1] + 3 * xh[k] - xh[k - 1]) > vjerk_lim_m;
}

/// A direction reversal at step k while moving, as cameraMotion counts it.
bool PathSmoother::reversalAt(int k) const {
  const double pu = xu[k] - xu[k - 1], pv = xv[k] - xv[k - 1], qu = xu[k + 1] - xu[k], qv = xv[k + 1] - xv[k];
  return pu * qu + pv * qv < 0 && std::hypot(pu, pv) > reversal_m && std::hypot(qu, qv) > reversal_m;
}

/// Step k over the acceleration or jerk aimed at, or reversing.
bool PathSmoother::overAt(int k) const {
  if (accelAt(k) > accel_lim_m || reversalAt(k)) return true;
  if (levels && verticalOver(k)) return true;
  if (k + 2 >= n_steps) return false;
  const double ju = xu[k + 2] - 3 * xu[k + 1] + 3 * xu[k] - xu[k - 1], jv = xv[k + 2] - 3 * xv[k + 1] + 3 * xv[k] - xv[k - 1];
  return ju * ju + jv * jv > jerk_lim_m * jerk_lim_m;
}

/// The largest acceleration (as accelAt [m]; with levels the vertical one too, its aim being
/// the same) and the reversals of steps lo_k..hi_k.
void PathSmoother::figuresOf(int lo_k, int hi_k, double& worst, int& reversals) const {
  worst = 0, reversals = 0;
  for (int k = std::max(1, lo_k); k <= std::min(n_steps - 2, hi_k); ++k) {
    worst = std::max(worst, accelAt(k)), reversals += reversalAt(k);
    if (levels) worst = std::max(worst, verticalAccelAt(k) * (accel_lim_m / vaccel_lim_m));
  }
}

/// The repair in the rounds only pulls towards the plan, so where the smoothed path cut an
/// obstacle the plan's own cells come back (a V of the plan at 10 Hz, several m/s²). Here,
/// each stretch still above the acceleration aimed at is solved again on its own, within
/// reach_steps of it (repairStretch).
void PathSmoother::repairOverAccel() {
  for (int k = 1; k + 1 < n_steps; ++k) {
    if (!accelOver(k)) continue;
    int k1 = k;
    while (k1 + 1 < n_steps - 1 && (accelOver(k1 + 1) || (k1 + 2 < n_steps - 1 && accelOver(k1 + 2)))) ++k1;
    const int wlo = std::max(1, k - reach_steps), whi = std::min(n_steps - 1, k1 + reach_steps);
    repairStretch(wlo, whi);
    k = k1 + 1;
  }
}

/// Steps wlo..whi solved again from the plan, with the steps and frames that fail pushed
/// away from the obstacle (to the nearest legal position around them, harder each time),
/// the rest of the path held. Kept (true) only when every step, move and frame of the
/// stretch passes the same checks (and the exact audit) and the stretch's largest
/// acceleration is lower, with no more reversals; else everything is as it was.
bool PathSmoother::repairStretch(int wlo, int whi) {
  const int flo = wlo - 2, fhi = whi + 2;  // the accelerations the stretch touches
  double before, after;
  int rev_before, rev_after;
  figuresOf(flo, fhi, before, rev_before);
  const auto s_xu = xu, s_xv = xv, s_yu = yu, s_yv = yv, s_a = track_w, s_c = accel_w, s_e = jerk_w, s_pw = push_w;
  const auto s_cur = cur;
  const auto s_hold = hold;
  const auto s_pushes = pushes;
  const auto s_xh = xh, s_yh = yh, s_hw = height_w;
  auto restore = [&] {
    xu = s_xu, xv = s_xv, yu = s_yu, yv = s_yv, track_w = s_a, accel_w = s_c, jerk_w = s_e, push_w = s_pw, cur = s_cur,
    hold = s_hold;
    pushes = s_pushes;
    xh = s_xh, yh = s_yh, height_w = s_hw;
    return false;
  };
  for (int k = wlo; k <= whi; ++k) {
    if (!exact_pin[k]) hold[k] = kFree;
    track_w[k] = 1, yu[k] = raw[k].u_m, yv[k] = raw[k].v_m, push_w[k] = 0, pushes[k] = 0, accel_w[k] = accel_w0,
    jerk_w[k] = jerk_w0;
    if (levels) yh[k] = raw[k].h_m, height_w[k] = 1;
  }
  bool legal = solveStretch(wlo, whi);
  if (legal && exact)
    for (int k = wlo; k <= whi && legal; ++k) legal = hold[k] == kPinned || exactClear(k);
  if (!legal) return restore();
  figuresOf(flo, fhi, after, rev_after);
  if (!(after < before) || rev_after > rev_before) return restore();
  for (int k = wlo; k <= whi; ++k) rep.pushed_steps += pushes[k] > 0;
  return true;
}

/// Rounds of solving steps wlo..whi, pushing what fails and smoothing harder where all
/// passes; true when every check of the stretch passes and nothing is over the aims (or
/// cannot be smoothed harder), false when a failure has no way out.
bool PathSmoother::solveStretch(int wlo, int whi) {
  for (int round = 0; round < kRepairRounds; ++round) {
    solve(wlo, whi);
    PushRequests req;
    req.want_u.assign(n_steps, 0.0), req.want_v.assign(n_steps, 0.0);
    projectStretch(req, wlo, whi);
    pushFailures(req, wlo, whi);
    if (req.give_up) return false;
    if (req.steps.empty()) {
      if (!smoothStretchHarder(wlo, whi)) return true;
      continue;
    }
    if (applyPushes(req)) return false;
  }
  return false;
}

/// Asks for step k (inside wlo..whi, not pinned) to move by (du, dv) [m]; the longest ask wins.
void PathSmoother::wantPush(PushRequests& req, int wlo, int whi, int k, double du, double dv) const {
  if (k < wlo || k > whi || hold[k] == kPinned || (du == 0 && dv == 0)) return;
  if (req.want_u[k] == 0 && req.want_v[k] == 0) req.steps.push_back(k);
  if (du * du + dv * dv > req.want_u[k] * req.want_u[k] + req.want_v[k] * req.want_v[k])
    req.want_u[k] = du, req.want_v[k] = dv;
}

/// Puts the solution of wlo..whi into CT''s ranges (cur, xu, xv). A solution outside them
/// is projected onto them, which bends the path at the limit: pushed inside instead, a
/// little further each time.
void PathSmoother::projectStretch(PushRequests& req, int wlo, int whi) {
  for (int k = wlo; k <= whi; ++k) {
    cur[k] = toStep(k, xu[k], xv[k]);
    if (hold[k] != kPinned) {
      const TargetState& g = target[k];
      const double l = std::hypot(xu[k] - g.u_m, xv[k] - g.v_m);
      const double al = wrapAngle(std::atan2(xv[k] - g.v_m, xu[k] - g.u_m) - g.heading_rad - M_PI);
      const double m_l = kPushMargin_m * (1 + pushes[k]), m_a = m_l / std::max(l, 0.1);
      if (l < op.l_min_m - 1e-4 || l > op.l_max_m + 1e-4 || std::fabs(al) > op.alpha_range_rad + 1e-4 / std::max(l, 0.1)) {
        const double lq = std::clamp(l, op.l_min_m + m_l, std::max(op.l_min_m + m_l, op.l_max_m - m_l));
        const double aq = std::clamp(al, -op.alpha_range_rad + m_a, std::max(-op.alpha_range_rad + m_a, op.alpha_range_rad - m_a));
        const double ang = g.heading_rad + M_PI + aq;
        wantPush(req, wlo, whi, k, g.u_m + lq * std::cos(ang) - cur[k].u_m, g.v_m + lq * std::sin(ang) - cur[k].v_m);
      }
    }
    xu[k] = cur[k].u_m, xv[k] = cur[k].v_m;
    if (levels) xh[k] = cur[k].h_m;
  }
}

/// The checks of wlo..whi's steps and moves (and the move out of whi): a failed step or
/// frame asks for a push to the nearest legal position around it; a move over v_max pulls
/// its steps back towards the plan.
void PathSmoother::pushFailures(PushRequests& req, int wlo, int whi) {
  for (int k = wlo; k <= std::min(n_steps - 1, whi + 1); ++k) {
    double du, dv;
    if (k <= whi && !stateOk(k)) {
      const TargetState& g = target[k];
      if (nearestLegal(cur[k].u_m, cur[k].v_m, cur[k].h_m, g.u_m, g.v_m, &g, kPushMargin_m * (1 + pushes[k]), du, dv))
        wantPush(req, wlo, whi, k, du, dv);
      else req.give_up = true;
      continue;
    }
    const Move mv = moveOk(k);
    if (mv == Move::Ok) continue;
    if (mv == Move::Speed || mv == Move::Climb) {  // pulled back towards the plan there
      for (int q = std::max(wlo, k - 2); q <= std::min(whi, k + 1); ++q) {
        if (track_w[q] >= pull_cap) req.give_up = true;
        track_w[q] = std::min(track_w[q] * kPull, pull_cap);
      }
      req.steps.push_back(-1);
      continue;
    }
    double f = 0.5, cu, cv, gu, gv;
    betweenOk(cur, k, &f);
    cameraBetween(target[k - 1], target[k], cur[k - 1], cur[k], f, cu, cv, gu, gv);
    const double ch = cur[k - 1].h_m + (cur[k].h_m - cur[k - 1].h_m) * f;
    if (nearestLegal(cu, cv, ch, gu, gv, nullptr, kPushMargin_m * (1 + std::max(pushes[k - 1], pushes[k])), du, dv))
      wantPush(req, wlo, whi, k - 1, du, dv), wantPush(req, wlo, whi, k, du, dv);
    else req.give_up = true;
  }
}

/// Smoother around each step of the stretch over the aims; false when none is (or none
/// can be made smoother).
bool PathSmoother::smoothStretchHarder(int wlo, int whi) {
  bool harder_now = false;
  for (int k = std::max(1, wlo - 1); k <= std::min(n_steps - 2, whi + 1); ++k) {
    if (!overAt(k)) continue;
    for (int q = std::max(wlo, k - 2); q <= std::min(whi, k + 2); ++q)
      if (accel_w[q] <= 4096 * accel_w0) accel_w[q] *= 4, jerk_w[q] *= 4, harder_now = true;
  }
  return harder_now;
}

/// The push rows for the steps asked for (each further one harder); true when one has
/// been pushed kMaxPushes times already (give up).
bool PathSmoother::applyPushes(const PushRequests& req) {
  bool give_up = false;
  for (int k : req.steps) {
    if (k < 0) continue;
    if (pushes[k] >= kMaxPushes) give_up = true;
    ++pushes[k];
    const double len = std::hypot(req.want_u[k], req.want_v[k]);
    push_nu[k] = req.want_u[k] / len, push_nv[k] = req.want_v[k] / len;
    push_r[k] = push_nu[k] * (xu[k] + req.want_u[k]) + push_nv[k] * (xv[k] + req.want_v[k]);
    push_w[k] = push_w[k] > 0 ? std::min(push_w[k] * kPushGrowth, pull_cap) : kPushWeight * (1 + accel_w0);
  }
  return give_up;
}

/// The smoothed steps into `plan` (all legal), its cost summed again, and the report's counts.
void PathSmoother::finish(CameraPlan& plan, const std::vector<ViewPreference>& prefs) {
  for (int k = 0; k < n_steps; ++k) {
    rep.pinned_steps += hold[k] == kPinned;
    if (hold[k] == kPinned) rep.pinned.push_back(k);
    rep.pulled_steps += pulled[k];
    rep.harder_steps += harder[k];
    cur[k].legal = true;
  }
  plan.steps = cur;
  sumCameraCost(plan, prefs, op);
  rep.smoothed = true;
  if (!levels) return;
  for (int k = 1; k + 1 < n_steps; ++k) rep.vertical_over_steps += verticalAccelAt(k) > vaccel_lim_m;
  const CameraMotion m = cameraMotion(cur, target, dt_s);
  rep.vertical_speed_max_mps = m.vertical_speed_max_mps, rep.vertical_accel_max_mps2 = m.vertical_accel_max_mps2;
}

}  // namespace

SmoothingReport smoothCameraPath(CameraPlan& plan, const SightIndex& sight, const std::vector<TargetState>& target,
                                 const ObserverParams& p, const std::vector<ViewPreference>& prefs,
                                 const SmoothingParams& sp, const ObstacleAudit* exact) {
  const auto t0 = std::chrono::steady_clock::now();
  SmoothingReport rep;
  auto leave = [&](const char* why) {
    rep.message = why;
    rep.seconds = secondsSince(t0);
    return rep;
  };
  const int n_steps = static_cast<int>(plan.steps.size());
  if (!plan.found || plan.status != CameraStatus::Found) return leave("the plan was not found");
  if (plan.kind == PlannerKind::Reactive) return leave("the reactive planner's path is not legal to begin with");
  if (n_steps != static_cast<int>(target.size())) return leave("the plan and the guide differ in steps");
  if (n_steps < 4) return leave("the plan is shorter than four steps");
  const bool levels = makeCTSpace(1, p).n_h > 1;
  if (levels && !sight.columns()) return leave("the plan has height levels but the sight index has no height columns");
  if (!(sp.time_scale_s >= 0.05 && sp.time_scale_s <= 10) || !(sp.max_accel_mps2 > 0) || !(sp.max_jerk_mps3 > 0) ||
      sp.samples_per_step < 0 || sp.samples_per_step > 64 || sp.max_rounds < 1 || sp.max_rounds > 1000 ||
      !(sp.frame_rate_fps >= 0 && sp.frame_rate_fps <= 1000))
    return leave("the smoothing parameters are out of their limits (smoothing.h)");

  // With levels the 2D outlines are one height's, not the camera's: audit3d checks the model.
  PathSmoother smoother(plan.steps, sight, target, p, prefs, sp, levels ? nullptr : exact, rep);
  smoother.runRounds();
  smoother.repairOverAccel();
  smoother.finish(plan, prefs);
  rep.seconds = secondsSince(t0);
  return rep;
}

}  // namespace tourgen
