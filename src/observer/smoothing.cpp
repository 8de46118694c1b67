// A smooth camera with the planners' guarantee (see smoothing.h).
//
// The problem: minimise over the positions x_k (u and v interleaved, one banded system)
//   sum_k a_k [ρr (e_r.(x_k - y_k))^2 + ρt (e_t.(x_k - y_k))^2]      tracking the plan
//   + sum_k c_k |x_{k-1} - 2 x_k + x_{k+1}|^2                         acceleration
//   + sum_k e_k |-x_{k-1} + 3 x_k - 3 x_{k+1} + x_{k+2}|^2            jerk
//   + mu sum_k |x_{k+1} - g_{k+1} - R_k (x_k - g_k)|^2                motion in the guide's frame
// y the plan's positions; e_r, e_t along and across the plan's line of sight, stiff as
// equation (1) charges a change of l (w2) and of alpha (w3) there; R_k the guide's turn from
// k to k + 1, so the last term is the Paper f4's distance (World f4: x_{k+1} - x_k). The
// normal equations are symmetric positive definite with half-width 7, solved by a banded
// Cholesky in O(T). c, e and mu scale with powers of the time scale tau in steps.
// Held steps (the start, pinned steps, steps frozen while another part is repaired) get a
// weight so large that they do not move, and are then set exactly; a repair round solves
// only the window around what changed. Each solution is projected into CT''s ranges of l
// and alpha before it is checked. A stretch solved again after the rounds (smoothing.h)
// adds rows n_k . x_k = r_k (n_k a unit vector away from the obstacle or range limit a step
// or frame failed at), one per pushed step, which keep the half-width.
#include "tourgen/observer/smoothing.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>

#include "tourgen/base/units.h"
#include "tourgen/base/timing.h"
#include "tourgen/layout/audit.h"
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
    const double d = std::atan2(target[k].v_m - s.v_m, target[k].u_m - s.u_m) + framing;
    theta[k] = k == 0 ? d : theta[k - 1] + wrapAngle(d - theta[k - 1]);
  }
  const double ratio = std::max(time_scale_s, dt) / dt;
  const double c0 = kAccelShare * std::pow(ratio, 4), e0 = kJerkShare * std::pow(ratio, 6);
  std::vector<double> a(n, 1.0), c(n, c0), e(n, e0), psi = theta;
  a[0] = a[n - 1] = 1e12;  // the first and the last view are framed exactly
  const double band = std::max(0.0, max_beta - 1e-6), acc_lim = max_yaw_accel * dt * dt;
  for (int round = 0; round < 30 && n >= 4; ++round) {
    BandedSystem<3> ls(0, n);
    auto none = [](int) { return 0.0; };  // every unknown is in the system
    for (int k = 0; k < n; ++k) ls.row({k}, {1.0}, theta[k], a[k], none);
    for (int r = 1; r + 1 < n; ++r) ls.row({r - 1, r, r + 1}, {1.0, -2.0, 1.0}, 0.0, c[r], none);
    for (int r = 1; r + 2 < n; ++r) ls.row({r - 1, r, r + 1, r + 2}, {-1.0, 3.0, -3.0, 1.0}, 0.0, e[r], none);
    ls.solve();
    psi = ls.b;
    bool changed = false;
    for (int k = 0; k < n; ++k)
      if (std::fabs(psi[k] - theta[k] + framing) > band) {
        for (int q = std::max(0, k - 2); q <= std::min(n - 1, k + 2); ++q) a[q] = std::min(a[q] * 3, 1e12);
        changed = true;
      }
    if (!changed)
      for (int k = 1; k + 1 < n; ++k)
        if (std::fabs(psi[k + 1] - 2 * psi[k] + psi[k - 1]) > acc_lim && c[k] < 4096 * c0) {
          for (int q = std::max(1, k - 2); q <= std::min(n - 2, k + 2); ++q) c[q] *= 2, e[q] *= 2;
          changed = true;
        }
    if (!changed) break;
  }
  for (int k = 0; k < n; ++k) plan.steps[k].beta_rad = std::clamp(wrapAngle(psi[k] - theta[k] + framing), -max_beta, max_beta);
}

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
  const int T = static_cast<int>(plan.steps.size());
  if (!plan.found || plan.status != CameraStatus::Found) return leave("the plan was not found");
  if (plan.kind == PlannerKind::Reactive) return leave("the reactive planner's path is not legal to begin with");
  if (T != static_cast<int>(target.size())) return leave("the plan and the guide differ in steps");
  if (T < 4) return leave("the plan is shorter than four steps");
  if (!(sp.time_scale_s >= 0.05 && sp.time_scale_s <= 10) || !(sp.max_accel_mps2 > 0) || !(sp.max_jerk_mps3 > 0) ||
      sp.samples_per_step < 0 || sp.samples_per_step > 64 || sp.max_rounds < 1 || sp.max_rounds > 1000 ||
      !(sp.frame_rate_fps >= 0 && sp.frame_rate_fps <= 1000))
    return leave("the smoothing parameters are out of their limits (smoothing.h)");

  const std::vector<CameraStep> raw = plan.steps;
  const CTSpace ct = makeCTSpace(T, p);
  const double dt = p.dt_s, limit = stepLimit_m(p.v_max_mps, p.dt_s);  // the planners' v_max
  // The weights, per unit of tracking (see the top of this file): the time scale tau in
  // steps, and fixed shares for acceleration, jerk and the guide-frame motion, measured on
  // the demo tour and the paper scenario (docs/smoothing.md: the trade-off against equation (1)).
  const double ratio = sp.time_scale_s / dt;
  const double c0 = kAccelShare * std::pow(ratio, 4), e0 = kJerkShare * std::pow(ratio, 6);
  const double mu = kGuideFrameShare * ratio * ratio;
  const double hold_w = 1e9 * (1 + c0 + e0);  // a held step does not move
  const int reach = static_cast<int>(std::ceil(4 * ratio)) + 8;  // how far a local change is felt [steps]
  const double accel_lim = sp.max_accel_mps2 * dt * dt, jerk_lim = sp.max_jerk_mps3 * dt * dt * dt;  // per step
  const double reversal_m = kReversalSpeedMps * dt;  // a move this long or shorter is not moving

  enum : uint8_t { kFree = 0, kFrozen = 1, kPinned = 2 };
  const double kPull = 3;  // a failed check multiplies the tracking weight near it by this
  // A step pushed away from an obstacle: at most kMaxPushes times, the first with weight
  // kPushWeight (1 + c0), each further one kPushGrowth times the last.
  constexpr int kMaxPushes = 8;
  constexpr double kPushWeight = 1.0, kPushGrowth = 4, kPushMargin = 0.01;
  constexpr int kRepairRounds = 60;
  std::vector<uint8_t> hold(T, kFree);
  hold[0] = kPinned;  // the start stays where the tour puts it
  std::vector<double> a(T, 1.0), c(T, c0), e(T, e0);
  std::vector<double> xu(T), xv(T), fu(T), fv(T);  // current solution; frozen values
  std::vector<double> yu(T), yv(T);                // what free steps track: the plan, or a nearer legal point
  for (int k = 0; k < T; ++k) xu[k] = fu[k] = yu[k] = raw[k].u_m, xv[k] = fv[k] = yv[k] = raw[k].v_m;
  std::vector<CameraStep> cur = raw;
  std::vector<uint8_t> pulled(T, 0), harder(T, 0);
  std::vector<int> fails(T, 0);
  // Pushes away from an obstacle: a row n_k . x_k = r_k (n a unit vector, weight push_w),
  // towards the nearest legal position found around a step or a frame that failed.
  std::vector<double> push_w(T, 0.0), push_nu(T, 0.0), push_nv(T, 0.0), push_r(T, 0.0);
  std::vector<int> pushes(T, 0);
  std::vector<uint8_t> exact_pin(T, 0);  // pinned because the exact audit refused the step
  const double pull_cap = 1e-3 * hold_w;  // the largest tracking weight before a step is pinned

  // The motion in the guide's frame from k to k + 1, the Paper f4 (guideFrameDistance): with
  // R_k the guide's turn from k to k + 1, r_k = x_{k+1} - g_{k+1} - R_k (x_k - g_k), linear in
  // x; |r_k| is f4's distance. (World f4: r_k = x_{k+1} - x_k.) Its square is in the
  // objective with weight mu, so the smoothed path does not trade the plan's steady view
  // in the guide's frame for smoothness in the world more than it must.
  const bool world = p.f4 == F4Mode::World;
  // The tracking term's stiffness along and across the plan's line of sight at each step:
  // equation (1) charges w2 / (l_max - l_min) per metre of l and w3 / (2 alpha_range) per
  // radian of alpha, l metres sideways; the two shares sum to 2 (1 and 1 when they agree).
  std::vector<double> dir_u(T), dir_v(T), track_r(T, 1.0), track_t(T, 1.0);
  {
    const double l_range = std::max(p.l_max_m - p.l_min_m, 1e-9), a_range = std::max(2 * p.alpha_range_rad, 1e-9);
    for (int k = 0; k < T; ++k) {
      const TargetState& g = target[k];
      const double l = std::max(raw[k].l_m, 1e-6);
      dir_u[k] = (raw[k].u_m - g.u_m) / l, dir_v[k] = (raw[k].v_m - g.v_m) / l;
      const ViewPreference pref = preferenceAt(prefs, k * dt, p);
      const double cr = pref.w[1] / l_range, ct_ = pref.w[2] / (a_range * l);
      const double sr = cr * cr, st = ct_ * ct_;
      if (sr + st > 0) track_r[k] = 2 * sr / (sr + st), track_t[k] = 2 * st / (sr + st);
      track_r[k] = std::max(track_r[k], 0.02), track_t[k] = std::max(track_t[k], 0.02);
    }
  }
  // The guide's turn from k to k + 1 (none for the world f4), for the guide-frame term.
  std::vector<double> turn_cos(T, 1.0), turn_sin(T, 0.0);
  if (!world)
    for (int k = 0; k + 1 < T; ++k) {
      const double th = wrapAngle(target[k + 1].heading_rad - target[k].heading_rad);
      turn_cos[k] = std::cos(th), turn_sin[k] = std::sin(th);
    }
  // Solves for the steps wlo..whi; the others keep their positions (constants here).
  auto solve = [&](int wlo, int whi) {
    BandedSystem<7> ne(2 * wlo, 2 * (whi - wlo + 1));
    auto value = [&](int g) { return g % 2 ? xv[g / 2] : xu[g / 2]; };
    for (int k = wlo; k <= whi; ++k) {
      const double w = hold[k] ? hold_w : a[k];
      const double tu = hold[k] == kPinned ? raw[k].u_m : (hold[k] == kFrozen ? fu[k] : yu[k]);
      const double tv = hold[k] == kPinned ? raw[k].v_m : (hold[k] == kFrozen ? fv[k] : yv[k]);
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
    for (int r = std::max(1, wlo - 1); r + 1 < T && r <= whi + 1; ++r)
      for (int ax = 0; ax < 2; ++ax)
        ne.row({2 * (r - 1) + ax, 2 * r + ax, 2 * (r + 1) + ax}, {1.0, -2.0, 1.0}, 0.0, c[r], value);
    for (int r = std::max(1, wlo - 2); r + 2 < T && r <= whi + 1; ++r)
      for (int ax = 0; ax < 2; ++ax)
        ne.row({2 * (r - 1) + ax, 2 * r + ax, 2 * (r + 1) + ax, 2 * (r + 2) + ax}, {-1.0, 3.0, -3.0, 1.0}, 0.0, e[r], value);
    for (int k = std::max(0, wlo - 1); k + 1 < T && k <= whi; ++k) {
      const TargetState &g0 = target[k], &g1 = target[k + 1];
      const double co = turn_cos[k], si = turn_sin[k];
      // r = x1 - R x0 - (g1 - R g0); world: x1 - x0.
      const double bu = world ? 0.0 : g1.u_m - (co * g0.u_m - si * g0.v_m);
      const double bv = world ? 0.0 : g1.v_m - (si * g0.u_m + co * g0.v_m);
      ne.row({2 * k, 2 * k + 1, 2 * k + 2}, {-co, si, 1.0}, bu, mu, value);
      ne.row({2 * k, 2 * k + 1, 2 * k + 3}, {-si, -co, 1.0}, bv, mu, value);
    }
    ne.solve();
    for (int k = wlo; k <= whi; ++k) {
      if (hold[k] == kPinned) xu[k] = raw[k].u_m, xv[k] = raw[k].v_m;
      else if (hold[k] == kFrozen) xu[k] = fu[k], xv[k] = fv[k];
      else xu[k] = ne.b[2 * (k - wlo)], xv[k] = ne.b[2 * (k - wlo) + 1];
    }
  };
  // The step of position (u, v) at k: l and α in the guide's frame, then the position again
  // from them exactly as the audit computes it, so the two agree to the last bit.
  auto toStep = [&](int k, double u, double v) {
    if (hold[k] == kPinned) return raw[k];
    const TargetState& g = target[k];
    CameraStep s;
    // Projected into CT''s ranges of l and alpha (the plan often runs along l_min or the
    // angle's limit; a solution a hair outside is put on the limit, not pulled back).
    s.l_m = std::clamp(std::hypot(u - g.u_m, v - g.v_m), p.l_min_m, p.l_max_m);
    s.alpha_rad = std::clamp(wrapAngle(std::atan2(v - g.v_m, u - g.u_m) - g.heading_rad - M_PI), -p.alpha_range_rad,
                             p.alpha_range_rad);
    const double ang = g.heading_rad + M_PI + s.alpha_rad;
    s.u_m = g.u_m + s.l_m * std::cos(ang), s.v_m = g.v_m + s.l_m * std::sin(ang);
    s.i = static_cast<int>(std::clamp<long>(std::lround((s.l_m - p.l_min_m) / p.l_step_m), 0, ct.n_l - 1));
    s.j = ct.alphaIndex(s.alpha_rad);
    s.beta_rad = raw[k].beta_rad;
    return s;
  };
  // The planners' tests; the distance map, when there is one, settles most lines of sight
  // without casting a ray (it is conservative, as in Legality::evaluate).
  const DistanceMap* dm = sight.distanceMap();
  auto legalAt = [&](double u, double v, double gu, double gv) {
    if (!sight.cameraFree(u, v)) return false;
    if (dm && dm->freeDistance(u, v, std::atan2(gv - v, gu - u)) >= std::hypot(gu - u, gv - v)) return true;
    return sight.lineOfSight(u, v, gu, gv);
  };
  auto stateOk = [&](int k) {
    if (hold[k] == kPinned) return true;  // the plan's own step: legal
    const CameraStep& s = cur[k];
    return s.l_m >= p.l_min_m - 1e-9 && s.l_m <= p.l_max_m + 1e-9 && std::fabs(s.alpha_rad) <= p.alpha_range_rad + 1e-9 &&
           legalAt(s.u_m, s.v_m, target[k].u_m, target[k].v_m);
  };
  // The frames' own fractions inside each move k - 1 -> k (frame_at[frame_from[k] ..
  // frame_from[k + 1])): frame n lies at s = (n / fps) / dt steps, at fraction s - (k - 1) of
  // the move from k - 1 = floor(s), computed as framePoses does (a frame exactly on a step is
  // the step, checked as such).
  std::vector<double> frame_at;
  std::vector<int> frame_from(T + 1, 0);
  if (sp.frame_rate_fps > 0) {
    const double per_step = sp.frame_rate_fps * dt;  // frames per step, not always whole
    for (int k = 1; k < T; ++k) {
      frame_from[k] = static_cast<int>(frame_at.size());
      for (long n = std::max(0L, static_cast<long>(std::floor((k - 1) * per_step)) - 1);; ++n) {
        const double s = (n / sp.frame_rate_fps) / dt;
        if (s >= k) break;
        if (s > k - 1) frame_at.push_back(s - (k - 1));
      }
    }
    frame_from[T] = static_cast<int>(frame_at.size());
  }
  // The positions inside move k - 1 -> k; at_f: where the first one that fails lies.
  auto betweenOk = [&](const std::vector<CameraStep>& path, int k, double* at_f = nullptr) {
    auto clearAt = [&](double f) {
      double cu, cv, gu, gv;
      cameraBetween(target[k - 1], target[k], path[k - 1], path[k], f, cu, cv, gu, gv);
      if (legalAt(cu, cv, gu, gv)) return true;
      if (at_f) *at_f = f;
      return false;
    };
    for (int q = 1; q <= sp.samples_per_step; ++q)
      if (!clearAt(static_cast<double>(q) / (sp.samples_per_step + 1))) return false;
    for (int n = frame_from[k]; n < frame_from[k + 1]; ++n)
      if (!clearAt(frame_at[n])) return false;
    return true;
  };
  // The nearest legal position around (u, v) seen from the guide at (gu, gv), on rings of
  // 1 cm up to kPushReach: on the first ring with legal positions, the middle of its longest
  // run of legal directions (the way out of the obstacle, not along its edge). g: keep l
  // and alpha inside CT''s ranges around that guide state. Gives the move (du, dv) to it,
  // and further by `margin` that way when that is legal too.
  constexpr int kDirs = 48;
  constexpr double kRing = 0.01, kPushReach = 0.6;
  auto inRange = [&](const TargetState& g, double u, double v) {
    const double l = std::hypot(u - g.u_m, v - g.v_m);
    const double al = wrapAngle(std::atan2(v - g.v_m, u - g.u_m) - g.heading_rad - M_PI);
    return l >= p.l_min_m && l <= p.l_max_m && std::fabs(al) <= p.alpha_range_rad;
  };
  auto nearestLegal = [&](double u, double v, double gu, double gv, const TargetState* g, double margin, double& du,
                          double& dv) {
    bool ok[kDirs];
    for (int ring = 1; ring * kRing <= kPushReach + 1e-12; ++ring) {
      const double r = ring * kRing;
      bool any = false;
      for (int d = 0; d < kDirs; ++d) {
        const double th = 2 * M_PI * d / kDirs, cu = u + r * std::cos(th), cv = v + r * std::sin(th);
        ok[d] = (!g || inRange(*g, cu, cv)) && legalAt(cu, cv, gu, gv);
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
      double reach = r + margin;
      const double fu2 = u + reach * std::cos(th), fv2 = v + reach * std::sin(th);
      if (!((!g || inRange(*g, fu2, fv2)) && legalAt(fu2, fv2, gu, gv))) reach = r;
      du = reach * std::cos(th), dv = reach * std::sin(th);
      return true;
    }
    return false;
  };
  // The plan's own moves between its steps, checked once when needed: 1 clear, 2 not.
  std::vector<uint8_t> raw_between(T, 0);
  enum class Move { Ok, Speed, Between, RawBetween };
  auto moveOk = [&](int k) {  // from k - 1 to k
    const CameraStep &s0 = cur[k - 1], &s1 = cur[k];
    if (!moveWithinLimit(s1.u_m - s0.u_m, s1.v_m - s0.v_m, limit)) return Move::Speed;
    if (hold[k - 1] == kPinned && hold[k] == kPinned) return Move::Ok;  // the plan's own move, as it was
    if (betweenOk(cur, k)) return Move::Ok;
    if (!raw_between[k]) raw_between[k] = betweenOk(raw, k) ? 1 : 2;
    return raw_between[k] == 2 ? Move::RawBetween : Move::Between;
  };

  // What a step that failed its check tracks from now on: when only the distance or the
  // angle left CT'' (the camera cut inside a turn of the guide), the nearest position with
  // both just inside, if that is legal, so the path bends around the limit instead of
  // snapping back to the plan's cells; else the plan's own position.
  auto retarget = [&](int k) {
    const TargetState& g = target[k];
    const CameraStep& s = cur[k];
    yu[k] = raw[k].u_m, yv[k] = raw[k].v_m;
    const double margin_l = 1e-3 * std::max(1.0, p.l_max_m - p.l_min_m), margin_a = 1e-3;
    const double l = std::clamp(s.l_m, p.l_min_m + margin_l, std::max(p.l_min_m + margin_l, p.l_max_m - margin_l));
    const double al = std::clamp(s.alpha_rad, -p.alpha_range_rad + margin_a, std::max(-p.alpha_range_rad + margin_a, p.alpha_range_rad - margin_a));
    if (l == s.l_m && al == s.alpha_rad) return;
    const double ang = g.heading_rad + M_PI + al;
    const double u = g.u_m + l * std::cos(ang), v = g.v_m + l * std::sin(ang);
    if (legalAt(u, v, g.u_m, g.v_m)) yu[k] = u, yv[k] = v;
  };

  // Rounds: solve; check the steps that may have changed; pull back where a check fails (or,
  // after max_rounds, pin); where all pass, smooth harder where the limits are exceeded.
  int lo = 0, hi = T - 1;  // the steps that may have changed since the last check
  bool pinning = false, audited = false;
  for (;;) {
    ++rep.rounds;
    solve(lo, hi);
    for (int k = lo; k <= hi; ++k) {
      cur[k] = toStep(k, xu[k], xv[k]);
      xu[k] = cur[k].u_m, xv[k] = cur[k].v_m;  // the projection, where it moved the step
    }
    // bad: pull back (or pin, after max_rounds); stuck: pin now — a move that is not clear
    // between its steps where the plan's own move is not either (pulling towards the plan
    // cannot clear it; the frames snap there as they do for the plan).
    std::vector<int> bad, stuck;
    auto checkMove = [&](int k) {
      const Move mv = moveOk(k);
      if (mv == Move::RawBetween) stuck.push_back(k - 1), stuck.push_back(k);
      else if (mv != Move::Ok) bad.push_back(k - 1), bad.push_back(k);
    };
    for (int k = std::max(lo, 1); k <= hi; ++k) {
      if (!stateOk(k)) bad.push_back(k);
      else checkMove(k);
    }
    if (hi + 1 < T) checkMove(hi + 1);
    std::vector<int> changed;  // steps whose weights change now
    for (int k : stuck)
      if (k > 0 && hold[k] != kPinned) hold[k] = kPinned, changed.push_back(k);
    if (!bad.empty()) {
      if (rep.rounds >= sp.max_rounds) pinning = true;
      for (int k : bad) {
        if (k <= 0 || hold[k] == kPinned) continue;
        // Pinned: after max_rounds, or when its tracking weight is already as large as it
        // gets (the plan's own step is legal but a point next to it is not: a grazing line of
        // sight). Its neighbours then track the plan's steps too, so the path comes to the
        // pin within v_max.
        if (pinning || a[k] >= pull_cap) {
          hold[k] = kPinned;
          for (int q = std::max(1, k - 3); q <= std::min(T - 1, k + 3); ++q) yu[q] = raw[q].u_m, yv[q] = raw[q].v_m;
          changed.push_back(k);
          continue;
        }
        for (int q = std::max(1, k - 2); q <= std::min(T - 1, k + 2); ++q) a[q] = std::min(a[q] * kPull, pull_cap), pulled[q] = 1;
        // The first failure tracks the nearest in-range point (when that is the trouble),
        // a second one the plan's own step.
        if (fails[k]++ == 0) retarget(k);
        else yu[k] = raw[k].u_m, yv[k] = raw[k].v_m;
        changed.push_back(k);
      }
      if (changed.empty()) break;  // only the plan's own steps and moves: nothing else to do
    } else if (stuck.empty() && !pinning && rep.rounds < sp.max_rounds) {
      for (int k = 1; k + 1 < T; ++k) {
        if (hold[k] == kPinned || c[k] > 4096 * c0) continue;
        const double au = xu[k + 1] - 2 * xu[k] + xu[k - 1], av = xv[k + 1] - 2 * xv[k] + xv[k - 1];
        bool over = au * au + av * av > accel_lim * accel_lim;
        if (!over && k + 2 < T) {
          const double ju = xu[k + 2] - 3 * xu[k + 1] + 3 * xu[k] - xu[k - 1];
          const double jv = xv[k + 2] - 3 * xv[k + 1] + 3 * xv[k] - xv[k - 1];
          over = ju * ju + jv * jv > jerk_lim * jerk_lim;
        }
        if (!over) {  // a direction reversal while moving, as cameraMotion counts it
          const double pu = xu[k] - xu[k - 1], pv = xv[k] - xv[k - 1], qu = xu[k + 1] - xu[k], qv = xv[k + 1] - xv[k];
          over = pu * qu + pv * qv < 0 && std::hypot(pu, pv) > reversal_m && std::hypot(qu, qv) > reversal_m;
        }
        if (!over) continue;
        for (int q = std::max(1, k - 2); q <= std::min(T - 2, k + 2); ++q) c[q] *= 4, e[q] *= 4, harder[q] = 1;
        changed.push_back(k);
      }
    }
    if (changed.empty() && exact && !audited) {
      // The exact outlines, once the planners' tests pass everywhere.
      audited = true;
      for (int k = 1; k < T; ++k) {
        if (hold[k] == kPinned) continue;
        const CameraStep& s = cur[k];
        if (exact->diskClear(s.u_m, s.v_m, std::max(p.camera_radius_m, 1e-9)) &&
            exact->segmentClear(s.u_m, s.v_m, target[k].u_m, target[k].v_m))
          continue;
        hold[k] = kPinned, ++rep.exact_pinned, exact_pin[k] = 1;
        changed.push_back(k);
        pinning = true, audited = false;  // audit again after the pins
      }
    }
    if (changed.empty()) break;
    // Next round: free near the changes, the rest held where it is.
    std::sort(changed.begin(), changed.end());
    lo = std::max(0, changed.front() - reach), hi = std::min(T - 1, changed.back() + reach);
    std::vector<uint8_t> near(T, 0);
    for (int k : changed)
      for (int q = std::max(0, k - reach); q <= std::min(T - 1, k + reach); ++q) near[q] = 1;
    for (int k = 0; k < T; ++k) {
      if (hold[k] == kPinned) continue;
      hold[k] = near[k] ? kFree : kFrozen;
      if (!near[k]) fu[k] = xu[k], fv[k] = xv[k];
    }
  }
  // The repair above only pulls towards the plan, so where the smoothed path cut an
  // obstacle the plan's own cells come back (a V of the plan at 10 Hz, several m/s²). Here,
  // each stretch still above the acceleration aimed at is solved again on its own, from the
  // plan, with the steps and frames that fail pushed away from the obstacle instead (to the
  // nearest legal position around them, harder each time), the rest of the path held. Kept
  // only when every step, move and frame of the stretch passes the same checks (and the
  // exact audit) and the stretch's largest acceleration is lower, with no more reversals.
  auto accelAt = [&](int k) {
    const double au = xu[k + 1] - 2 * xu[k] + xu[k - 1], av = xv[k + 1] - 2 * xv[k] + xv[k - 1];
    return std::sqrt(au * au + av * av);
  };
  auto reversalAt = [&](int k) {
    const double pu = xu[k] - xu[k - 1], pv = xv[k] - xv[k - 1], qu = xu[k + 1] - xu[k], qv = xv[k + 1] - xv[k];
    return pu * qu + pv * qv < 0 && std::hypot(pu, pv) > reversal_m && std::hypot(qu, qv) > reversal_m;
  };
  auto overAt = [&](int k) {
    if (accelAt(k) > accel_lim || reversalAt(k)) return true;
    if (k + 2 >= T) return false;
    const double ju = xu[k + 2] - 3 * xu[k + 1] + 3 * xu[k] - xu[k - 1], jv = xv[k + 2] - 3 * xv[k + 1] + 3 * xv[k] - xv[k - 1];
    return ju * ju + jv * jv > jerk_lim * jerk_lim;
  };
  auto figuresOf = [&](int lo_k, int hi_k, double& worst, int& reversals) {
    worst = 0, reversals = 0;
    for (int k = std::max(1, lo_k); k <= std::min(T - 2, hi_k); ++k) worst = std::max(worst, accelAt(k)), reversals += reversalAt(k);
  };
  auto repairStretch = [&](int wlo, int whi) {
    const int flo = wlo - 2, fhi = whi + 2;  // the accelerations the stretch touches
    double before, after;
    int rev_before, rev_after;
    figuresOf(flo, fhi, before, rev_before);
    const auto s_xu = xu, s_xv = xv, s_yu = yu, s_yv = yv, s_a = a, s_c = c, s_e = e, s_pw = push_w;
    const auto s_cur = cur;
    const auto s_hold = hold;
    const auto s_pushes = pushes;
    auto restore = [&] {
      xu = s_xu, xv = s_xv, yu = s_yu, yv = s_yv, a = s_a, c = s_c, e = s_e, push_w = s_pw, cur = s_cur, hold = s_hold;
      pushes = s_pushes;
      return false;
    };
    for (int k = wlo; k <= whi; ++k) {
      if (!exact_pin[k]) hold[k] = kFree;
      a[k] = 1, yu[k] = raw[k].u_m, yv[k] = raw[k].v_m, push_w[k] = 0, pushes[k] = 0, c[k] = c0, e[k] = e0;
    }
    bool legal = false;
    for (int round = 0; round < kRepairRounds; ++round) {
      solve(wlo, whi);
      std::vector<double> want_u(T, 0.0), want_v(T, 0.0);
      std::vector<int> push;
      bool give_up = false;
      auto wantPush = [&](int k, double du, double dv) {
        if (k < wlo || k > whi || hold[k] == kPinned || (du == 0 && dv == 0)) return;
        if (want_u[k] == 0 && want_v[k] == 0) push.push_back(k);
        if (du * du + dv * dv > want_u[k] * want_u[k] + want_v[k] * want_v[k]) want_u[k] = du, want_v[k] = dv;
      };
      for (int k = wlo; k <= whi; ++k) {
        cur[k] = toStep(k, xu[k], xv[k]);
        if (hold[k] != kPinned) {
          // A solution outside CT''s ranges is projected onto them, which bends the path at
          // the limit: pushed inside instead, a little further each time.
          const TargetState& g = target[k];
          const double l = std::hypot(xu[k] - g.u_m, xv[k] - g.v_m);
          const double al = wrapAngle(std::atan2(xv[k] - g.v_m, xu[k] - g.u_m) - g.heading_rad - M_PI);
          const double m_l = kPushMargin * (1 + pushes[k]), m_a = m_l / std::max(l, 0.1);
          if (l < p.l_min_m - 1e-4 || l > p.l_max_m + 1e-4 || std::fabs(al) > p.alpha_range_rad + 1e-4 / std::max(l, 0.1)) {
            const double lq = std::clamp(l, p.l_min_m + m_l, std::max(p.l_min_m + m_l, p.l_max_m - m_l));
            const double aq = std::clamp(al, -p.alpha_range_rad + m_a, std::max(-p.alpha_range_rad + m_a, p.alpha_range_rad - m_a));
            const double ang = g.heading_rad + M_PI + aq;
            wantPush(k, g.u_m + lq * std::cos(ang) - cur[k].u_m, g.v_m + lq * std::sin(ang) - cur[k].v_m);
          }
        }
        xu[k] = cur[k].u_m, xv[k] = cur[k].v_m;
      }
      for (int k = wlo; k <= std::min(T - 1, whi + 1); ++k) {
        double du, dv;
        if (k <= whi && !stateOk(k)) {
          const TargetState& g = target[k];
          if (nearestLegal(cur[k].u_m, cur[k].v_m, g.u_m, g.v_m, &g, kPushMargin * (1 + pushes[k]), du, dv)) wantPush(k, du, dv);
          else give_up = true;
          continue;
        }
        const Move mv = moveOk(k);
        if (mv == Move::Ok) continue;
        if (mv == Move::Speed) {  // pulled back towards the plan there
          for (int q = std::max(wlo, k - 2); q <= std::min(whi, k + 1); ++q) {
            if (a[q] >= pull_cap) give_up = true;
            a[q] = std::min(a[q] * kPull, pull_cap);
          }
          push.push_back(-1);
          continue;
        }
        double f = 0.5, cu, cv, gu, gv;
        betweenOk(cur, k, &f);
        cameraBetween(target[k - 1], target[k], cur[k - 1], cur[k], f, cu, cv, gu, gv);
        if (nearestLegal(cu, cv, gu, gv, nullptr, kPushMargin * (1 + std::max(pushes[k - 1], pushes[k])), du, dv))
          wantPush(k - 1, du, dv), wantPush(k, du, dv);
        else give_up = true;
      }
      if (give_up) break;
      if (push.empty()) {
        bool harder_now = false;
        for (int k = std::max(1, wlo - 1); k <= std::min(T - 2, whi + 1); ++k) {
          if (!overAt(k)) continue;
          for (int q = std::max(wlo, k - 2); q <= std::min(whi, k + 2); ++q)
            if (c[q] <= 4096 * c0) c[q] *= 4, e[q] *= 4, harder_now = true;
        }
        if (!harder_now) {
          legal = true;
          break;
        }
        continue;
      }
      for (int k : push) {
        if (k < 0) continue;
        if (pushes[k] >= kMaxPushes) give_up = true;
        ++pushes[k];
        const double len = std::hypot(want_u[k], want_v[k]);
        push_nu[k] = want_u[k] / len, push_nv[k] = want_v[k] / len;
        push_r[k] = push_nu[k] * (xu[k] + want_u[k]) + push_nv[k] * (xv[k] + want_v[k]);
        push_w[k] = push_w[k] > 0 ? std::min(push_w[k] * kPushGrowth, pull_cap) : kPushWeight * (1 + c0);
      }
      if (give_up) break;
    }
    if (legal && exact)
      for (int k = wlo; k <= whi && legal; ++k)
        legal = hold[k] == kPinned || (exact->diskClear(cur[k].u_m, cur[k].v_m, std::max(p.camera_radius_m, 1e-9)) &&
                                       exact->segmentClear(cur[k].u_m, cur[k].v_m, target[k].u_m, target[k].v_m));
    if (!legal) return restore();
    figuresOf(flo, fhi, after, rev_after);
    if (!(after < before) || rev_after > rev_before) return restore();
    for (int k = wlo; k <= whi; ++k) rep.pushed_steps += pushes[k] > 0;
    return true;
  };
  for (int k = 1; k + 1 < T; ++k) {
    if (accelAt(k) <= accel_lim) continue;
    int k1 = k;
    while (k1 + 1 < T - 1 && (accelAt(k1 + 1) > accel_lim || (k1 + 2 < T - 1 && accelAt(k1 + 2) > accel_lim))) ++k1;
    const int wlo = std::max(1, k - reach), whi = std::min(T - 1, k1 + reach);
    repairStretch(wlo, whi);
    k = k1 + 1;
  }
  for (int k = 0; k < T; ++k) {
    rep.pinned_steps += hold[k] == kPinned;
    if (hold[k] == kPinned) rep.pinned.push_back(k);
    rep.pulled_steps += pulled[k];
    rep.harder_steps += harder[k];
    cur[k].legal = true;
  }
  plan.steps = cur;
  sumCameraCost(plan, prefs, p);
  rep.smoothed = true;
  rep.seconds = secondsSince(t0);
  return rep;
}

}  // namespace tourgen
