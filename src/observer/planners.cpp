// The camera planners over CT'' (paper §3.2): best-first on equation (1), optimal
// dynamic programming on its step cost, and the reactive baseline.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <queue>
#include <thread>

#include "tourgen/layout/audit.h"
#include "tourgen/observer/observer.h"

namespace tourgen {
namespace {

constexpr int kMoves = 9;
constexpr int kDi[kMoves] = {0, -1, 1, 0, 0, -1, -1, 1, 1};
constexpr int kDj[kMoves] = {0, 0, 0, -1, 1, -1, 1, -1, 1};
constexpr uint8_t kNoMove = 255;

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The legal slice-0 configuration nearest (in index steps) to the start (l, α).
bool startConfig(Legality& L, const CTSpace& ct, int& si, int& sj) {
  const int i0 = std::clamp(static_cast<int>(std::lround((ct.p.start_l_m - ct.p.l_min_m) / ct.p.l_step_m)), 0, ct.n_l - 1);
  const int j0 = ct.alphaIndex(ct.p.start_alpha_rad);
  for (int ring = 0; ring < std::max(ct.n_l, ct.n_alpha); ++ring)
    for (int di = -ring; di <= ring; ++di)
      for (int dj = -ring; dj <= ring; ++dj) {
        if (std::max(std::abs(di), std::abs(dj)) != ring) continue;
        const int i = i0 + di, j = j0 + dj;
        if (i < 0 || j < 0 || i >= ct.n_l || j >= ct.n_alpha) continue;
        if (L.legal(0, i, j)) {
          si = i, sj = j;
          return true;
        }
      }
  return false;
}

void fillSteps(CameraPlan& plan, const CTSpace& ct, Legality& L, const std::vector<std::pair<int, int>>& ij) {
  plan.steps.clear();
  for (std::size_t k = 0; k < ij.size(); ++k) {
    CameraStep s;
    s.i = ij[k].first, s.j = ij[k].second;
    s.l_m = ct.lOf(s.i), s.alpha_rad = ct.alphaOf(s.j);
    L.observerAt(static_cast<int>(k), s.i, s.j, s.u_m, s.v_m);
    plan.steps.push_back(s);
  }
}

void sumCost(CameraPlan& plan, const std::vector<ViewPreference>& prefs, const ObserverParams& p) {
  plan.cost = {};
  for (std::size_t k = 1; k < plan.steps.size(); ++k) {
    const CameraStep& a = plan.steps[k - 1];
    const CameraStep& b = plan.steps[k];
    const ViewPreference pref = preferenceAt(prefs, k * p.dt_s, p);
    const double moved = std::hypot(b.u_m - a.u_m, b.v_m - a.v_m);
    plan.cost.f2 += pref.w[1] * std::fabs(b.l_m - pref.l0_m) / (p.l_max_m - p.l_min_m);
    plan.cost.f3 += pref.w[2] * std::fabs(b.alpha_rad - pref.alpha0_rad) / (2 * p.alpha_range_rad);
    plan.cost.f4 += pref.w[3] * moved / (p.v_max_mps * p.dt_s);
    plan.cost.total += stepCost(pref, p, b.l_m, b.alpha_rad, moved);
  }
}

}  // namespace

ViewPreference preferenceAt(const std::vector<ViewPreference>& prefs, double t, const ObserverParams& p) {
  ViewPreference out;
  out.l0_m = std::clamp(p.start_l_m, p.l_min_m, p.l_max_m);
  out.alpha0_rad = 0;
  for (const ViewPreference& w : prefs)
    if (t >= w.from_s - 1e-9 && t < w.to_s - 1e-9) out = w;
  return out;
}

double stepCost(const ViewPreference& pref, const ObserverParams& p, double l, double alpha, double moved) {
  return pref.w[1] * std::fabs(l - pref.l0_m) / (p.l_max_m - p.l_min_m) +
         pref.w[2] * std::fabs(alpha - pref.alpha0_rad) / (2 * p.alpha_range_rad) +
         pref.w[3] * moved / (p.v_max_mps * p.dt_s);
}

CameraPlan planBestFirst(const OccupancyGrid& sight, const std::vector<TargetState>& target, const ObserverParams& p,
                         const std::vector<ViewPreference>& prefs, const DistanceMap* dm) {
  const auto t0 = std::chrono::steady_clock::now();
  CameraPlan plan;
  plan.kind = PlannerKind::BestFirst;
  const CTSpace ct = makeCTSpace(static_cast<int>(target.size()), p);
  Legality L(sight, target, ct, dm);
  int si, sj;
  if (target.empty() || !startConfig(L, ct, si, sj)) {
    plan.fail_step = 0;
    return plan;
  }
  const int T = ct.steps;
  std::vector<uint8_t> parent(ct.size(), kNoMove);  // the move that created the cell; visited when set
  const std::size_t s0 = ct.index(0, si, sj);
  parent[s0] = 0;
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;  // ties: lower index first
  open.push({0.0, s0});
  const double step_limit = p.v_max_mps * p.dt_s + 1e-9;
  std::size_t goal = SIZE_MAX;
  int deepest = 0;
  while (!open.empty()) {
    const std::size_t idx = open.top().second;
    open.pop();
    ++plan.cells_visited;
    const int j = static_cast<int>(idx % ct.n_alpha);
    const int i = static_cast<int>((idx / ct.n_alpha) % ct.n_l);
    const int k = static_cast<int>(idx / (static_cast<std::size_t>(ct.n_alpha) * ct.n_l));
    deepest = std::max(deepest, k);
    if (k == T - 1) {
      goal = idx;
      break;
    }
    double u, v;
    L.observerAt(k, i, j, u, v);
    const ViewPreference pref = preferenceAt(prefs, (k + 1) * p.dt_s, p);
    for (int m = 0; m < kMoves; ++m) {
      const int ni = i + kDi[m], nj = j + kDj[m];
      if (ni < 0 || nj < 0 || ni >= ct.n_l || nj >= ct.n_alpha) continue;
      const std::size_t n = ct.index(k + 1, ni, nj);
      if (parent[n] != kNoMove) continue;
      double nu, nv;
      L.observerAt(k + 1, ni, nj, nu, nv);
      const double moved = std::sqrt((nu - u) * (nu - u) + (nv - v) * (nv - v));
      if (moved > step_limit || !L.legal(k + 1, ni, nj)) continue;
      parent[n] = static_cast<uint8_t>(m);
      const double f = pref.w[0] * (T - 1 - (k + 1)) / std::max(1.0, T - 1.0) + stepCost(pref, p, ct.lOf(ni), ct.alphaOf(nj), moved);
      open.push({f, n});
    }
  }
  plan.legality_checks = L.computed();
  plan.exact_los_tests = L.exactTests();
  if (goal == SIZE_MAX) {
    plan.fail_step = deepest + 1;
    plan.plan_s = secondsSince(t0);
    return plan;
  }
  std::vector<std::pair<int, int>> ij(T);
  std::size_t idx = goal;
  for (int k = T - 1; k >= 0; --k) {
    const int j = static_cast<int>(idx % ct.n_alpha), i = static_cast<int>((idx / ct.n_alpha) % ct.n_l);
    ij[k] = {i, j};
    if (k == 0) break;
    const uint8_t m = parent[idx];
    idx = ct.index(k - 1, i - kDi[m], j - kDj[m]);
  }
  plan.found = true;
  fillSteps(plan, ct, L, ij);
  sumCost(plan, prefs, p);
  plan.plan_s = secondsSince(t0);
  return plan;
}

CameraPlan planOptimal(const OccupancyGrid& sight, const std::vector<TargetState>& target, const ObserverParams& p,
                       const std::vector<ViewPreference>& prefs, const DistanceMap* dm) {
  const auto t0 = std::chrono::steady_clock::now();
  CameraPlan plan;
  plan.kind = PlannerKind::Optimal;
  const CTSpace ct = makeCTSpace(static_cast<int>(target.size()), p);
  Legality L(sight, target, ct, dm);
  int si, sj;
  if (target.empty() || !startConfig(L, ct, si, sj)) {
    plan.fail_step = 0;
    return plan;
  }
  const int T = ct.steps, NA = ct.n_alpha, S = ct.n_l * NA;
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> cur(S, inf), next(S, inf), base(S);
  std::vector<double> pu(S), pv(S), nu(S), nv(S);  // observer positions of this and the next slice
  std::vector<uint8_t> move(ct.size(), kNoMove);
  cur[si * NA + sj] = 0;
  const double limit2 = std::pow(p.v_max_mps * p.dt_s + 1e-9, 2);
  const double move_scale = 1.0 / (p.v_max_mps * p.dt_s);
  for (int n = 0; n < S; ++n) L.observerAt(0, n / NA, n % NA, nu[n], nv[n]);  // slice 0
  // Pull form: every cell of slice k + 1 takes the best of its nine predecessors, so the
  // cells of a slice are independent and split between threads; each keeps the first
  // strictly better move in a fixed order, so the result does not depend on the split.
  // Threads pay off only for large slices (starting them costs tens of microseconds).
  const int threads = S >= 16384 ? static_cast<int>(std::max(1u, std::min(4u, std::thread::hardware_concurrency()))) : 1;
  for (int k = 0; k + 1 < T; ++k) {
    std::swap(pu, nu), std::swap(pv, nv);
    const ViewPreference pref = preferenceAt(prefs, (k + 1) * p.dt_s, p);
    std::vector<std::size_t> exact(threads, 0), reached(threads, 0);
    auto slice = [&](int n0, int n1, std::size_t* exact_tests, std::size_t* reached_cells) {
      // This thread's cells of the next slice: their positions and the move-free cost.
      for (int n = n0; n < n1; ++n) {
        *reached_cells += cur[n] < inf;
        const int i = n / NA, j = n % NA;
        L.observerAt(k + 1, i, j, nu[n], nv[n]);
        base[n] = stepCost(pref, p, ct.lOf(i), ct.alphaOf(j), 0.0);
      }
      for (int n = n0; n < n1; ++n) {
        const int i = n / NA, j = n % NA;
        double best = inf;
        int bm = -1;
        for (int m = 0; m < kMoves; ++m) {
          const int qi = i - kDi[m], qj = j - kDj[m];
          if (qi < 0 || qj < 0 || qi >= ct.n_l || qj >= NA) continue;
          const int q = qi * NA + qj;
          const double c = cur[q];
          if (c == inf) continue;
          const double du = nu[n] - pu[q], dv = nv[n] - pv[q], d2 = du * du + dv * dv;
          if (d2 > limit2) continue;
          const double cost = c + base[n] + pref.w[3] * std::sqrt(d2) * move_scale;
          if (cost < best) best = cost, bm = m;
        }
        if (bm >= 0 && L.legal(k + 1, i, j, exact_tests)) {
          next[n] = best;
          move[ct.index(k + 1, i, j)] = static_cast<uint8_t>(bm);
        } else {
          next[n] = inf;
        }
      }
    };
    std::vector<std::thread> pool;
    for (int w = 1; w < threads; ++w)
      pool.emplace_back(slice, S * w / threads, S * (w + 1) / threads, &exact[w], &reached[w]);
    slice(0, S / threads, &exact[0], &reached[0]);
    for (std::thread& th : pool) th.join();
    for (int w = 0; w < threads; ++w) L.addExactTests(exact[w]), plan.cells_visited += reached[w];
    if (std::none_of(next.begin(), next.end(), [&](double c) { return c < inf; })) {
      plan.fail_step = k + 1;
      plan.legality_checks = L.computed();
      plan.exact_los_tests = L.exactTests();
      plan.plan_s = secondsSince(t0);
      return plan;
    }
    std::swap(cur, next);
  }
  int best = -1;
  for (int n = 0; n < S; ++n)
    if (cur[n] < inf && (best < 0 || cur[n] < cur[best])) best = n;
  std::vector<std::pair<int, int>> ij(T);
  int i = best / NA, j = best % NA;
  for (int k = T - 1; k >= 0; --k) {
    ij[k] = {i, j};
    if (k == 0) break;
    const uint8_t m = move[ct.index(k, i, j)];
    i -= kDi[m], j -= kDj[m];
  }
  plan.found = true;
  plan.legality_checks = L.computed();
  plan.exact_los_tests = L.exactTests();
  fillSteps(plan, ct, L, ij);
  sumCost(plan, prefs, p);
  plan.plan_s = secondsSince(t0);
  return plan;
}

CameraPlan planReactive(const OccupancyGrid& sight, const std::vector<TargetState>& target, const ObserverParams& p,
                        const std::vector<ViewPreference>& prefs) {
  const auto t0 = std::chrono::steady_clock::now();
  CameraPlan plan;
  plan.kind = PlannerKind::Reactive;
  const CTSpace ct = makeCTSpace(static_cast<int>(target.size()), p);
  Legality L(sight, target, ct);
  for (int k = 0; k < ct.steps; ++k) {
    const ViewPreference pref = preferenceAt(prefs, k * p.dt_s, p);
    const TargetState& t = target[k];
    const double a = t.heading_rad + M_PI + std::clamp(pref.alpha0_rad, -p.alpha_range_rad, p.alpha_range_rad);
    CameraStep s;
    s.alpha_rad = std::clamp(pref.alpha0_rad, -p.alpha_range_rad, p.alpha_range_rad);
    s.legal = false;
    // Pull forward along the line of sight towards the guide, to the first clear point.
    for (double l = std::clamp(pref.l0_m, p.l_min_m, p.l_max_m); l >= p.l_min_m - 1e-9; l -= p.l_step_m) {
      const double u = t.u_m + l * std::cos(a), v = t.v_m + l * std::sin(a);
      s.l_m = l, s.u_m = u, s.v_m = v;
      if (L.cameraFree(u, v) && L.lineOfSight(u, v, t.u_m, t.v_m)) {
        s.legal = true;
        break;
      }
    }
    if (!s.legal) {  // nothing clear: stay at l0, occluded
      s.l_m = std::clamp(pref.l0_m, p.l_min_m, p.l_max_m);
      s.u_m = t.u_m + s.l_m * std::cos(a), s.v_m = t.v_m + s.l_m * std::sin(a);
    }
    s.i = std::clamp(static_cast<int>(std::lround((s.l_m - p.l_min_m) / p.l_step_m)), 0, ct.n_l - 1);
    s.j = ct.alphaIndex(s.alpha_rad);
    plan.steps.push_back(s);
  }
  plan.found = !plan.steps.empty();
  sumCost(plan, prefs, p);
  auditCameraPlan(sight, target, p, plan);
  plan.plan_s = secondsSince(t0);
  return plan;
}

void smoothViewAngles(CameraPlan& plan, const std::vector<TargetState>& target, double max_beta, double smoothing) {
  double look = 0;
  for (std::size_t k = 0; k < plan.steps.size(); ++k) {
    CameraStep& s = plan.steps[k];
    const double to_guide = std::atan2(target[k].v_m - s.v_m, target[k].u_m - s.u_m);
    if (k == 0) look = to_guide;
    look += smoothing * std::remainder(to_guide - look, 2 * M_PI);
    double beta = std::remainder(look - to_guide, 2 * M_PI);
    beta = std::clamp(beta, -max_beta, max_beta);  // the guide stays in the frame
    look = to_guide + beta;
    s.beta_rad = beta;
  }
}

void auditCameraPlan(const OccupancyGrid& sight, const std::vector<TargetState>& target, const ObserverParams& p,
                     CameraPlan& plan) {
  // Against the obstacle outlines with CGAL's exact predicates, not the planners' checks.
  const ObstacleAudit audit(sight);
  plan.occluded_steps = 0;
  plan.vmax_violations = 0;
  for (std::size_t k = 0; k < plan.steps.size(); ++k) {
    CameraStep& s = plan.steps[k];
    const TargetState& t = target[k];
    const double a = t.heading_rad + M_PI + s.alpha_rad;
    const double u = t.u_m + s.l_m * std::cos(a), v = t.v_m + s.l_m * std::sin(a);
    s.legal = audit.diskClear(u, v, std::max(p.camera_radius_m, 1e-9)) && audit.segmentClear(u, v, t.u_m, t.v_m);
    plan.occluded_steps += !s.legal;
    if (k > 0) {
      const CameraStep& prev = plan.steps[k - 1];
      if (std::hypot(s.u_m - prev.u_m, s.v_m - prev.v_m) > p.v_max_mps * p.dt_s + 1e-9) ++plan.vmax_violations;
    }
  }
}

}  // namespace tourgen
