// The camera planners over CT'' (paper §3.2): best-first on equation (1), optimal
// dynamic programming on its step cost, and the reactive baseline; planCamera checks a
// request once and runs one of them. f4 follows the paper's definition unless the request
// asks for the world displacement (F4Mode in observer.h).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <queue>
#include <thread>

#include "tourgen/base/limits.h"
#include "tourgen/base/threads.h"
#include "tourgen/base/timing.h"
#include "tourgen/layout/audit.h"
#include "tourgen/observer/observer.h"
#include "tourgen/observer/speed_limit.h"

#include "internal.h"
#include "request_checks.h"

namespace tourgen {
namespace {

/// The legal slice-0 configuration nearest (in index steps) to the start (l, α, h); false
/// when there is none. si is its row (CTSpace: level · n_l + distance). `exact` counts its tests.
bool startConfig(const CTSpace& ct, const Legality& legality, int& si, int& sj, std::size_t& exact) {
  const int i0 = std::clamp(static_cast<int>(std::lround((ct.p.start_l_m - ct.p.l_min_m) / ct.p.l_step_m)), 0, ct.n_l - 1);
  const int j0 = ct.alphaIndex(ct.p.start_alpha_rad);
  const int h0 = ct.n_h > 1 ? std::clamp(static_cast<int>(std::lround((ct.p.start_h_m - ct.p.h_min_m) / ct.p.h_step_m)),
                                         0, ct.n_h - 1)
                            : 0;
  for (int ring = 0; ring < std::max({ct.n_l, ct.n_alpha, ct.n_h}); ++ring)
    for (int di = -ring; di <= ring; ++di)
      for (int dj = -ring; dj <= ring; ++dj)
        for (int dh = std::max(-ring, -h0); dh <= std::min(ring, ct.n_h - 1 - h0); ++dh) {
          if (std::max({std::abs(di), std::abs(dj), std::abs(dh)}) != ring) continue;
          const int i = i0 + di, j = j0 + dj, h = h0 + dh;
          if (i < 0 || j < 0 || h < 0 || i >= ct.n_l || j >= ct.n_alpha || h >= ct.n_h) continue;
          if (legality.evaluate(0, i, j, &exact, h)) {
            si = h * ct.n_l + i, sj = j;
            return true;
          }
        }
  return false;
}

/// The four weighted, normalised terms of a step (stepCost's, one definition for all).
struct StepTerms {
  double f2, f3, f4, f5;
};
/// The height range of p's levels [m]: 0 with one level (its term is then 0).
double heightRange(const ObserverParams& p) { return makeCTSpace(1, p).n_h > 1 ? p.h_max_m - p.h_min_m : 0.0; }
StepTerms stepTerms(const ViewPreference& pref, const ObserverParams& p, double l, double alpha, double h,
                    double f4_m, double f4_range) {
  const double l_range = p.l_max_m - p.l_min_m, a_range = 2 * p.alpha_range_rad, h_range = heightRange(p);
  return {l_range > 0 ? pref.w[1] * std::fabs(l - pref.l0_m) / l_range : 0.0,
          a_range > 0 ? pref.w[2] * std::fabs(alpha - pref.alpha0_rad) / a_range : 0.0,
          f4_range > 0 ? pref.w[3] * f4_m / f4_range : 0.0,
          h_range > 0 ? pref.w5 * std::fabs(h - pref.h0_m) / h_range : 0.0};
}

/// 1 / range, or 0 for an axis of one value (its term is then 0, not 0 / 0).
double inverseRange(double range) { return range > 0 ? 1 / range : 0; }

/// The steps of a path given by the (row, α index) of every slice (CTSpace's rows).
void fillSteps(CameraPlan& plan, const CTSpace& ct, const Legality& legality, const std::vector<std::pair<int, int>>& ij) {
  plan.steps.clear();
  for (std::size_t k = 0; k < ij.size(); ++k) {
    CameraStep s;
    s.h = ij[k].first / ct.n_l, s.i = ij[k].first % ct.n_l, s.j = ij[k].second;
    s.l_m = ct.lOf(s.i), s.alpha_rad = ct.alphaOf(s.j), s.h_m = ct.hOf(s.h);
    legality.observerAt(static_cast<int>(k), s.i, s.j, s.u_m, s.v_m);
    plan.steps.push_back(s);
  }
}

void sumCost(CameraPlan& plan, const std::vector<ViewPreference>& prefs, const ObserverParams& p) {
  plan.cost = {};
  const double range = f4Range(p);
  for (std::size_t k = 1; k < plan.steps.size(); ++k) {
    const CameraStep& a = plan.steps[k - 1];
    const CameraStep& b = plan.steps[k];
    const ViewPreference pref = preferenceAt(prefs, k * p.dt_s, p);
    const StepTerms t = stepTerms(pref, p, b.l_m, b.alpha_rad, b.h_m, f4Distance(p, a, b), range);
    plan.cost.f2 += t.f2, plan.cost.f3 += t.f3, plan.cost.f4 += t.f4, plan.cost.f5 += t.f5;
    plan.cost.total += t.f2 + t.f3 + t.f4 + t.f5;
  }
}

/// A found path: its steps from the (i, j) of every slice, its cost, the time taken.
void finishPath(CameraPlan& plan, const CTSpace& ct, const Legality& legality, const std::vector<std::pair<int, int>>& ij,
                const std::vector<ViewPreference>& prefs, const ObserverParams& p, std::chrono::steady_clock::time_point t0) {
  plan.status = CameraStatus::Found;
  fillSteps(plan, ct, legality, ij);
  sumCost(plan, prefs, p);
  plan.plan_s = secondsSince(t0);
}

/// An open-list entry of best-first: f as float bits (f >= 0, so the bits order like the
/// values) above the CT'' index, so one integer comparison orders by f, then by index.
uint64_t openKey(float f, std::size_t idx) {
  uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  return (static_cast<uint64_t>(bits) << 32) | static_cast<uint32_t>(idx);
}

/// Checks a request once (what the searches then take for granted). False, with the
/// plan's status and message set, when it cannot be planned.
bool checkRequest(const CameraRequest& r, CameraPlan& plan) {
  auto bad = [&](CameraStatus s, const std::string& why) {
    plan.status = s, plan.message = why;
    return false;
  };
  auto num = requestNumber;
  if (r.kind != PlannerKind::BestFirst && r.kind != PlannerKind::Optimal && r.kind != PlannerKind::Reactive)
    return bad(CameraStatus::BadRequest, "unknown planner kind");
  if (!r.sight) return bad(CameraStatus::BadRequest, "no sight index");
  if (!r.target) return bad(CameraStatus::BadRequest, "no guide trajectory");
  if (r.target->empty()) return bad(CameraStatus::BadRequest, "the guide trajectory has no time step");
  const ObserverParams& p = r.params;
  const std::string problem = observerRequestProblem(
      p,
      {{"time_budget_s", r.time_budget_s, r.time_budget_s >= 0 && std::isfinite(r.time_budget_s), ">= 0"},
       {"threads", static_cast<double>(r.threads), r.threads >= 0 && r.threads <= 64, "in [0, 64]"}},
      *r.target, r.prefs);
  if (!problem.empty()) return bad(CameraStatus::BadRequest, problem);
  const std::string radius = cameraRadiusProblem(r.sight->cameraRadius(), p.camera_radius_m);
  if (!radius.empty()) return bad(CameraStatus::BadRequest, radius);
  // Sizes, in floating point before anything is cast or allocated.
  double n_l = 0, n_alpha = 0, n_h = 1;
  const std::string axes = axisSizeProblem(p, n_l, n_alpha, n_h);
  if (!axes.empty()) return bad(n_h > 1 && n_h <= kMaxHeightLevelsPlanned && n_l * n_h <= kMaxAxisCells &&
                                        n_alpha <= kMaxAxisCells
                                    ? CameraStatus::BadRequest
                                    : CameraStatus::TooLarge,
                                axes);
  if (n_h > 1 && !r.sight->columns())
    return bad(CameraStatus::BadRequest, "height levels need a sight index with height columns (SightIndex::setColumns)");
  const double cells = static_cast<double>(r.target->size()) * n_l * n_alpha * n_h;
  if (r.target->size() > static_cast<std::size_t>(std::numeric_limits<int>::max()) ||
      (r.kind != PlannerKind::Reactive && cells > static_cast<double>(kMaxCTCells)))
    return bad(CameraStatus::TooLarge, "CT'' would have " + num(cells) + " cells (" + std::to_string(r.target->size()) +
                                           " steps); the planners take at most " + num(static_cast<double>(kMaxCTCells)));
  // Memory, before it is asked for: best-first's bitmap and optimal's moves are a byte per
  // cell; optimal keeps six doubles per cell of two slices; the reactive planner a step's.
  const double slice = n_l * n_alpha * n_h;
  const double bytes = r.kind == PlannerKind::Reactive ? 0.0
                       : r.kind == PlannerKind::Optimal ? cells + 6.0 * 8.0 * slice
                                                        : cells;
  std::string why;
  if (!fitsMemoryBudget(bytes, why))
    return bad(CameraStatus::TooLarge, "CT'' would have " + num(cells) + " cells (" + std::to_string(r.target->size()) +
                                           " steps of " + num(n_l) + " x " + num(n_alpha) +
                                           (n_h > 1 ? " x " + num(n_h) + " heights" : std::string()) + "), which " + why);
  return true;
}

/// `plan` when no configuration at step 0 is legal: NoPath at step 0, with the exact tests the
/// start's search made and the time since t0.
CameraPlan noLegalStart(CameraPlan& plan, std::size_t exact_tests, std::chrono::steady_clock::time_point t0) {
  plan.status = CameraStatus::NoPath;
  plan.fail_step = 0;
  plan.exact_los_tests = exact_tests;
  plan.plan_s = secondsSince(t0);
  return plan;
}

/// Best-first's byte per CT'' cell: the paper's bitmap, a byte for every cell (dense), or
/// with height levels an open-addressing table of the cells the search has seen (sparse): CT''
/// is then n_h times larger while the search sees about as many cells, and a dense bitmap's
/// pages cost more than the search. A cell not yet seen reads as `unseen`.
class CellMarks {
 public:
  CellMarks(std::size_t cells, bool sparse, uint8_t unseen) : sparse_(sparse), unseen_(unseen) {
    if (!sparse) dense_.assign(cells, unseen);
    else keys_.assign(std::size_t{1} << 12, kEmpty), vals_.assign(keys_.size(), unseen);
  }
  uint8_t& operator[](std::size_t idx) {
    if (!sparse_) return dense_[idx];
    if (2 * (used_ + 1) > keys_.size()) grow();
    const uint32_t key = static_cast<uint32_t>(idx);  // < kMaxCTCells (checkRequest)
    std::size_t slot = hash(key);
    while (keys_[slot] != key && keys_[slot] != kEmpty) slot = (slot + 1) & (keys_.size() - 1);
    if (keys_[slot] == kEmpty) keys_[slot] = key, vals_[slot] = unseen_, ++used_;
    return vals_[slot];
  }

 private:
  static constexpr uint32_t kEmpty = 0xFFFFFFFFu;
  std::size_t hash(uint32_t key) const {
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> shift_);  // the top log2(size) bits
  }
  void grow() {
    --shift_;
    std::vector<uint32_t> keys(keys_.size() * 2, kEmpty);
    std::vector<uint8_t> vals(keys.size(), unseen_);
    keys.swap(keys_), vals.swap(vals_);
    for (std::size_t n = 0; n < keys.size(); ++n) {
      if (keys[n] == kEmpty) continue;
      std::size_t slot = hash(keys[n]);
      while (keys_[slot] != kEmpty) slot = (slot + 1) & (keys_.size() - 1);
      keys_[slot] = keys[n], vals_[slot] = vals[n];
    }
  }
  bool sparse_;
  uint8_t unseen_;
  std::size_t used_ = 0;
  int shift_ = 64 - 12;  // the table holds 2^(64 - shift_) slots
  std::vector<uint8_t> dense_;
  std::vector<uint32_t> keys_;
  std::vector<uint8_t> vals_;
};

CameraPlan bestFirst(const CameraRequest& req, std::chrono::steady_clock::time_point t0) {
  const SightIndex& sight = *req.sight;
  const std::vector<TargetState>& target = *req.target;
  const ObserverParams& p = req.params;
  CameraPlan plan;
  plan.kind = PlannerKind::BestFirst;
  const CTSpace ct = makeCTSpace(static_cast<int>(target.size()), p);
  Legality legality(sight, target, ct);
  legality.sweepRays(true);  // with height columns: a ray's cells decided at once
  std::size_t exact_start = 0;
  int si, sj;
  if (!startConfig(ct, legality, si, sj, exact_start)) return noLegalStart(plan, exact_start, t0);
  const int steps = ct.steps, l_count = ct.n_l, alpha_count = ct.n_alpha, rows = ct.rows(), levels = ct.n_h;
  const std::size_t slice_cells = static_cast<std::size_t>(rows) * alpha_count;
  // The paper's bitmap of visited configurations, one byte per CT'' cell: the move that
  // created it in the low bits (kUnseen: not yet), and its legality once known.
  constexpr uint8_t kMoveBits = 0x1F, kUnseen = 0x1F, kLegal = 0x20, kIllegal = 0x40;
  CellMarks cell(ct.size(), levels > 1, kUnseen);
  std::size_t legality_checks = 0, exact = exact_start;
  auto legalAt = [&](uint8_t& c, int k, int i, int j, int h) {
    if (!(c & (kLegal | kIllegal))) {
      ++legality_checks;
      c |= legality.evaluate(k, i, j, &exact, h) ? kLegal : kIllegal;
    }
    return (c & kLegal) != 0;
  };
  const int moves = movesOf(ct);
  // The preference in force at each step, looked up once.
  std::vector<ViewPreference> pref_at(steps);
  for (int k = 0; k < steps; ++k) pref_at[k] = preferenceAt(req.prefs, k * p.dt_s, p);
  const std::size_t s0 = ct.index(0, si, sj);
  cell[s0] = 0;
  std::priority_queue<uint64_t, std::vector<uint64_t>, std::greater<uint64_t>> open;  // ties: lower index first
  open.push(openKey(0.0f, s0));
  const double step_limit = stepLimit_m(p.v_max_mps, p.dt_s);
  const double inv_l = inverseRange(p.l_max_m - p.l_min_m), inv_a = inverseRange(2 * p.alpha_range_rad);
  const double inv_h = inverseRange(heightRange(p));
  // f4: the world move over its range, or the Paper table (already normalised).
  const bool world = p.f4 == F4Mode::World;
  const double inv_move = 1.0 / f4Range(p), dz2 = p.h_step_m * p.h_step_m;
  const std::vector<double> f4_paper = world ? std::vector<double>() : paperF4Table(ct);
  const std::size_t max_nodes = req.max_nodes;
  const double budget_s = req.time_budget_s;
  std::size_t goal = SIZE_MAX;
  int deepest = 0;
  bool exhausted = false;
  while (!open.empty()) {
    if ((max_nodes && plan.cells_visited >= max_nodes) ||
        (budget_s > 0 && (plan.cells_visited & 1023) == 0 && secondsSince(t0) > budget_s)) {
      exhausted = true;
      break;
    }
    const std::size_t idx = static_cast<uint32_t>(open.top());
    open.pop();
    ++plan.cells_visited;
    const int k = static_cast<int>(idx / slice_cells);
    const int rem = static_cast<int>(idx - k * slice_cells);
    const int r = rem / alpha_count, j = rem - r * alpha_count;
    const int h = r / l_count, i = r - h * l_count;
    deepest = std::max(deepest, k);
    if (k == steps - 1) {
      goal = idx;
      break;
    }
    double u, v;
    legality.observerAt(k, i, j, u, v);
    const ViewPreference& pref = pref_at[k + 1];
    // f1 = (t_e - t) / t_e for the children: the remaining time, normalised like f2..f4.
    const double f1 = pref.w[0] * (steps - 1 - (k + 1)) / std::max(1.0, steps - 1.0);
    for (int m = 0; m < moves; ++m) {
      const int pm = m % kMoves, dh = kDh[m / kMoves];
      const int ni = i + kDi[pm], nj = j + kDj[pm], nh = h + dh;
      if (ni < 0 || nj < 0 || nh < 0 || ni >= l_count || nj >= alpha_count || nh >= levels) continue;
      const std::size_t n = idx + slice_cells + static_cast<std::ptrdiff_t>(rowStepOf(m, l_count)) * alpha_count + kDj[pm];
      uint8_t& c = cell[n];
      if ((c & kMoveBits) != kUnseen) continue;
      double nu, nv;
      legality.observerAt(k + 1, ni, nj, nu, nv);
      // v_max: always the world move, judged by the one predicate (speed_limit.h); a level
      // change is within vz_max by the request's check (h_step <= vz_max dt).
      if (!moveWithinLimit(nu - u, nv - v, step_limit) || !legalAt(c, k + 1, ni, nj, nh)) continue;
      // A level change sweeps both levels: each end's body free at the other's (Legality::bodyAt).
      if (dh && (!legality.bodyAt(k, i, j, nh) || !legality.bodyAt(k + 1, ni, nj, h))) continue;
      c = static_cast<uint8_t>((c & ~kMoveBits) | m);
      const double dz2_m = dh ? dz2 : 0.0;
      const double w4f4 = world ? pref.w[3] * std::sqrt((nu - u) * (nu - u) + (nv - v) * (nv - v) + dz2_m) * inv_move
                                : pref.w[3] * f4_paper[static_cast<std::size_t>(m) * l_count + ni];
      double f = f1 + pref.w[1] * std::fabs(ct.lOf(ni) - pref.l0_m) * inv_l +
                 pref.w[2] * std::fabs(ct.alphaOf(nj) - pref.alpha0_rad) * inv_a + w4f4;
      if (levels > 1) f += pref.w5 * std::fabs(ct.hOf(nh) - pref.h0_m) * inv_h;
      open.push(openKey(static_cast<float>(f), n));
    }
  }
  plan.legality_checks = legality_checks;
  plan.exact_los_tests = exact;
  if (goal == SIZE_MAX) {
    plan.status = exhausted ? CameraStatus::BudgetExhausted : CameraStatus::NoPath;
    plan.fail_step = deepest + 1;
    plan.plan_s = secondsSince(t0);
    return plan;
  }
  std::vector<std::pair<int, int>> ij(steps);
  std::size_t idx = goal;
  for (int k = steps - 1; k >= 0; --k) {
    const int j = static_cast<int>(idx % alpha_count), r = static_cast<int>((idx / alpha_count) % rows);
    ij[k] = {r, j};
    if (k == 0) break;
    const uint8_t m = cell[idx] & kMoveBits;
    idx = ct.index(k - 1, r - rowStepOf(m, l_count), j - kDj[m % kMoves]);
  }
  finishPath(plan, ct, legality, ij, req.prefs, p, t0);
  return plan;
}

}  // namespace

// paperF4Table (internal.h): the Paper f4 of every move into every l index, normalised.
std::vector<double> paperF4Table(const CTSpace& ct) {
  const double range = f4Range(ct.p), inv = range > 0 ? 1 / range : 0;
  const int moves = movesOf(ct);
  std::vector<double> tab(static_cast<std::size_t>(moves) * ct.n_l, 0.0);
  for (int m = 0; m < moves; ++m)
    for (int i = 0; i < ct.n_l; ++i) {
      const int pm = m % kMoves, qi = i - kDi[pm];
      if (qi < 0 || qi >= ct.n_l) continue;
      const double d = guideFrameDistance(ct.lOf(qi), 0.0, ct.lOf(i), kDj[pm] * ct.p.alpha_step_rad);
      tab[static_cast<std::size_t>(m) * ct.n_l + i] = (m < kMoves ? d : std::hypot(d, ct.p.h_step_m)) * inv;
    }
  return tab;
}

void sumCameraCost(CameraPlan& plan, const std::vector<ViewPreference>& prefs, const ObserverParams& p) {
  sumCost(plan, prefs, p);
}

const char* toString(CameraStatus s) {
  switch (s) {
    case CameraStatus::Found: return "found";
    case CameraStatus::NoPath: return "no path";
    case CameraStatus::BudgetExhausted: return "budget exhausted";
    case CameraStatus::TooLarge: return "too large";
    case CameraStatus::BadRequest: return "bad request";
  }
  return "unknown";
}

ViewPreference preferenceAt(const std::vector<ViewPreference>& prefs, double t, const ObserverParams& p) {
  ViewPreference out;
  out.l0_m = std::clamp(p.start_l_m, p.l_min_m, p.l_max_m);
  out.alpha0_rad = 0;
  for (const ViewPreference& w : prefs)
    if (t >= w.from_s - 1e-9 && t < w.to_s - 1e-9) out = w;
  return out;
}

double guideFrameDistance(double l_from, double alpha_from, double l_to, double alpha_to) {
  const double dl = l_to - l_from, s = std::sin(0.5 * (alpha_to - alpha_from));
  return std::sqrt(dl * dl + 4 * l_from * l_to * s * s);  // the law of cosines, without its cancellation
}

double f4Range(const ObserverParams& p) {
  const CTSpace one = makeCTSpace(1, p);
  if (one.n_h > 1) {  // a level change adds its step to the longest move
    ObserverParams flat = p;
    flat.h_max_m = flat.h_min_m;
    const double d = f4Range(flat);
    return std::sqrt(d * d + p.h_step_m * p.h_step_m);
  }
  if (p.f4 == F4Mode::World) return p.v_max_mps * p.dt_s;
  // The distance grows with l_p l for the same |Δl| and |Δα|, so the largest is a move into
  // the last l index (from it or from the one below).
  const CTSpace ct = makeCTSpace(1, p);
  const int top = ct.n_l - 1;
  double range = 0;
  for (int m = 0; m < kMoves; ++m) {
    const int qi = top - kDi[m];
    if (qi < 0 || qi > top || (kDj[m] != 0 && ct.n_alpha < 2)) continue;
    range = std::max(range, guideFrameDistance(ct.lOf(qi), 0.0, ct.lOf(top), kDj[m] * p.alpha_step_rad));
  }
  return range;
}

double f4Distance(const ObserverParams& p, const CameraStep& a, const CameraStep& b) {
  const double d = p.f4 == F4Mode::World ? std::hypot(b.u_m - a.u_m, b.v_m - a.v_m)
                                         : guideFrameDistance(a.l_m, a.alpha_rad, b.l_m, b.alpha_rad);
  const double dh = b.h_m - a.h_m;
  return dh != 0 && std::isfinite(dh) ? std::hypot(d, dh) : d;
}

double stepCost(const ViewPreference& pref, const ObserverParams& p, double l, double alpha, double f4_m) {
  const StepTerms t = stepTerms(pref, p, l, alpha, pref.h0_m, f4_m, f4Range(p));
  return t.f2 + t.f3 + t.f4;
}

double stepCost(const ViewPreference& pref, const ObserverParams& p, double l, double alpha, double h, double f4_m) {
  const StepTerms t = stepTerms(pref, p, l, alpha, h, f4_m, f4Range(p));
  return t.f2 + t.f3 + t.f4 + t.f5;
}

namespace {

/// The optimal planner's terms of slice k under `pref`: f2 of every row (its distance's, plus
/// with levels f5 of its height), f3 of every angle, and the direction from the guide per angle.
void sliceTerms(const CTSpace& ct, const Legality& legality, const ViewPreference& pref, int k, double inv_l,
                double inv_a, double inv_h, std::vector<double>& f2_of_row, std::vector<double>& f3_of_alpha,
                std::vector<double>& dir_u, std::vector<double>& dir_v) {
  const int l_count = ct.n_l, rows_count = ct.rows();
  for (int i = 0; i < l_count; ++i) f2_of_row[i] = pref.w[1] * std::fabs(ct.lOf(i) - pref.l0_m) * inv_l;
  for (int r = l_count; r < rows_count; ++r) f2_of_row[r] = f2_of_row[r % l_count];
  if (ct.n_h > 1)
    for (int r = 0; r < rows_count; ++r) f2_of_row[r] += pref.w5 * std::fabs(ct.hOf(r / l_count) - pref.h0_m) * inv_h;
  for (int j = 0; j < ct.n_alpha; ++j) {
    f3_of_alpha[j] = pref.w[2] * std::fabs(ct.alphaOf(j) - pref.alpha0_rad) * inv_a;
    dir_u[j] = legality.dir_u(k, j), dir_v[j] = legality.dir_v(k, j);
  }
}

/// What one thread of the optimal planner found in its rows of a slice.
struct SlicePart {
  Box reached;
  std::size_t exact = 0, evaluated = 0, legal = 0;
};

/// A level change's best (cost, move) replaces (best, best_move) when it exists, is strictly
/// cheaper and `allowed()` (the cell's body at the level it comes from), asked only then.
template <class Allowed>
void takeIfBetter(double& best, double& best_move, double cost, double move, Allowed&& allowed) {
  if (move >= 0 && cost < best && allowed()) best = cost, best_move = move;
}

/// With height columns (optimal): the occupied levels round every camera position of a slice,
/// one disk per (distance, angle) shared by all its levels (Legality::bodyLevels), so a cell's
/// body at any level is one mask test (Legality::bodyFreeAt), the same answer as bodyAt.
struct SliceBodies {
  const Legality* legality = nullptr;
  int n_alpha = 0;
  std::vector<uint64_t> levels;  ///< two words per (i, j)
  std::vector<uint8_t> on_grid;
  SliceBodies(const Legality& l, const CTSpace& ct)
      : legality(&l), n_alpha(ct.n_alpha), levels(2 * static_cast<std::size_t>(ct.n_l) * ct.n_alpha),
        on_grid(static_cast<std::size_t>(ct.n_l) * ct.n_alpha) {}
  int k = 0;  ///< the slice filled
  /// Slice k's distances [i0, i1) and angles [j0, j1].
  void fill(int k_fill, int i0, int i1, int j0, int j1) {
    k = k_fill;
    for (int i = i0; i < i1; ++i)
      for (int j = j0; j <= j1; ++j) {
        const std::size_t n = static_cast<std::size_t>(i) * n_alpha + j;
        on_grid[n] = legality->bodyLevels(k, i, j, &levels[2 * n]);
      }
  }
  bool free(int i, int j, int h) const {
    const std::size_t n = static_cast<std::size_t>(i) * n_alpha + j;
    return legality->bodyFreeAt(&levels[2 * n], on_grid[n] != 0, h) && legality->moversAllow(k, i, j, h, true, false);
  }
};

/// Rows [r0, r1) of slice k's level-change costs (optimal): cur where the cell's body is free
/// at the level below (cur_down) or above (cur_up), else inf; only inside `reached`.
void levelChangeCosts(const SliceBodies& bodies, const CTSpace& ct, const Box& reached, int r0, int r1,
                      const std::vector<double>& cur, std::vector<double>& cur_down, std::vector<double>& cur_up) {
  const double inf = std::numeric_limits<double>::infinity();
  for (int row = r0; row < r1; ++row) {
    const int lev = row / ct.n_l, i = row - lev * ct.n_l;
    for (int j = reached.j0; j <= reached.j1; ++j) {
      const std::size_t n = static_cast<std::size_t>(row) * ct.n_alpha + j;
      const bool finite = cur[n] < inf;
      cur_down[n] = finite && lev > 0 && bodies.free(i, j, lev - 1) ? cur[n] : inf;
      cur_up[n] = finite && lev + 1 < ct.n_h && bodies.free(i, j, lev + 1) ? cur[n] : inf;
    }
  }
}

/// Member w of `threads` decides its share of the span's rays (Legality::decideRays).
void decideRaysOf(const Legality& legality, int k, const Box& span, int w, int threads) {
  const int n = span.j1 - span.j0 + 1;
  legality.decideRays(k, span.j0 + n * w / threads, span.j0 + n * (w + 1) / threads - 1);
}

/// The optimal planner's plan when it stops before the last slice: status, where, its counts.
CameraPlan stoppedPlan(CameraPlan& plan, CameraStatus status, int fail_step, std::size_t evaluated, std::size_t exact,
                       std::chrono::steady_clock::time_point t0) {
  plan.status = status;
  plan.fail_step = fail_step;
  plan.legality_checks = evaluated;
  plan.exact_los_tests = exact;
  plan.plan_s = secondsSince(t0);
  return plan;
}

/// The (row, j) of every slice on the way back from the last slice's cheapest cell (cost:
/// the last slice's, finite somewhere in reached) along the moves into each cell.
std::vector<std::pair<int, int>> cheapestPathBack(const CTSpace& ct, const std::vector<double>& cost, const Box& reached,
                                                  const uint8_t* move) {
  const double inf = std::numeric_limits<double>::infinity();
  int best = -1;
  for (int i = reached.i0; i <= reached.i1; ++i)
    for (int j = reached.j0; j <= reached.j1; ++j) {
      const int n = i * ct.n_alpha + j;
      if (cost[n] < inf && (best < 0 || cost[n] < cost[best])) best = n;
    }
  std::vector<std::pair<int, int>> ij(ct.steps);
  int i = best / ct.n_alpha, j = best % ct.n_alpha;
  for (int k = ct.steps - 1; k >= 0; --k) {
    ij[k] = {i, j};
    if (k == 0) break;
    const uint8_t m = move[ct.index(k, i, j)];
    i -= rowStepOf(m, ct.n_l), j -= kDj[m % kMoves];
  }
  return ij;
}

CameraPlan optimal(const CameraRequest& req, std::chrono::steady_clock::time_point t0) {
  const SightIndex& sight = *req.sight;
  const std::vector<TargetState>& target = *req.target;
  const ObserverParams& p = req.params;
  CameraPlan plan;
  plan.kind = PlannerKind::Optimal;
  const CTSpace ct = makeCTSpace(static_cast<int>(target.size()), p);
  const Legality legality(sight, target, ct);
  std::size_t exact_start = 0;
  int si, sj;
  if (!startConfig(ct, legality, si, sj, exact_start)) return noLegalStart(plan, exact_start, t0);
  const int steps = ct.steps, l_count = ct.n_l, alpha_count = ct.n_alpha, rows_count = ct.rows();
  const int slice_cells = rows_count * alpha_count;  // checked to fit (checkRequest)
  const int moves = movesOf(ct);
  // A move reaches one row further (a distance step), or a level further (n_l rows more).
  const int row_reach = ct.n_h > 1 ? l_count + 1 : 1;
  const double inf = std::numeric_limits<double>::infinity();
  // Costs and camera positions [m] of slice k (cur, u_m, v_m) and k + 1 (next, next_u_m,
  // next_v_m). Only the cells inside each slice's box are written and read.
  std::vector<double> cur(slice_cells, inf), next(slice_cells, inf), u_m(slice_cells), v_m(slice_cells),
      next_u_m(slice_cells), next_v_m(slice_cells);
  // With levels: slice k's costs as a level change sees them, inf where the cell's body is
  // not free at the level it moves to (cur_down: to the level below; cur_up: above).
  std::vector<double> cur_down(ct.n_h > 1 ? slice_cells : 0, inf), cur_up(ct.n_h > 1 ? slice_cells : 0, inf);
  // The move into every reached cell (the path is read back through them; the rest is
  // never read, so it is not initialised).
  std::unique_ptr<uint8_t[]> move(new uint8_t[ct.size()]);
  cur[si * alpha_count + sj] = 0;
  legality.observerAt(0, si % l_count, sj, u_m[si * alpha_count + sj], v_m[si * alpha_count + sj]);
  Box reached;  // the finite cells of slice k
  reached.add(si, sj);
  const bool in3d = sight.columns() != nullptr;  // then the bodies of slice k (cur) and k + 1 (next)
  SliceBodies bodies_cur(legality, ct), bodies_next(legality, ct);
  if (in3d) bodies_cur.fill(0, 0, l_count, 0, alpha_count - 1);
  const double step_limit = stepLimit_m(p.v_max_mps, p.dt_s);
  const double inv_l = inverseRange(p.l_max_m - p.l_min_m), inv_a = inverseRange(2 * p.alpha_range_rad);
  const double inv_h = inverseRange(heightRange(p));
  const double inv_move = 1.0 / f4Range(p), dz2 = p.h_step_m * p.h_step_m;
  const bool world = p.f4 == F4Mode::World;
  const std::vector<double> f4_paper = world ? std::vector<double>() : paperF4Table(ct);
  // f2 of every row (its distance's; with levels plus f5), f3 per angle, directions (sliceTerms).
  std::vector<double> f2_of_l(rows_count), f3_of_alpha(alpha_count), dir_u(alpha_count), dir_v(alpha_count);
  // Pull form: every cell of slice k + 1 takes the best of its nine predecessors, so the
  // rows of a slice are independent and split between threads; each keeps the first
  // strictly better move in a fixed order, so the result does not depend on the split.
  // A team of threads for the whole plan pays off once a slice holds a thousand cells.
  const int automatic = slice_cells >= 1024 ? workerThreads(4) : 1;
  SliceTeam team(req.threads > 0 ? req.threads : automatic);
  const int threads = team.size();
  plan.threads = threads;
  std::size_t exact_total = exact_start, evaluated_total = 0;
  auto stop = [&](CameraStatus s, int at) { return stoppedPlan(plan, s, at, evaluated_total, exact_total, t0); };
  for (int k = 0; k + 1 < steps; ++k) {
    // Slice k + 1 can only be reached within one index step of slice k's reached box.
    const Box span{std::max(0, reached.i0 - row_reach), std::min(rows_count - 1, reached.i1 + row_reach),
                   std::max(0, reached.j0 - 1), std::min(alpha_count - 1, reached.j1 + 1)};
    // The budget, before the slice: the cells it may evaluate must fit, and the clock.
    const std::size_t span_cells = static_cast<std::size_t>(span.i1 - span.i0 + 1) * (span.j1 - span.j0 + 1);
    if ((req.max_nodes && evaluated_total + span_cells > req.max_nodes) ||
        (req.time_budget_s > 0 && secondsSince(t0) > req.time_budget_s))
      return stop(CameraStatus::BudgetExhausted, k + 1);
    const ViewPreference pref = preferenceAt(req.prefs, (k + 1) * p.dt_s, p);
    sliceTerms(ct, legality, pref, k + 1, inv_l, inv_a, inv_h, f2_of_l, f3_of_alpha, dir_u, dir_v);
    const double w4 = pref.w[3] * inv_move;
    const double tu = target[k + 1].u_m, tv = target[k + 1].v_m;
    std::vector<SlicePart> parts(threads);
    auto rows = [&](int r0, int r1, SlicePart* part) {
      std::vector<double> best(alpha_count), best_move(alpha_count);  // the move as a double (relaxMoveRow)
      // With levels, the moves from the level above and from below, kept apart: each also
      // needs this cell's body free at the level it comes from, asked only when it wins.
      std::vector<double> best_above(ct.n_h > 1 ? alpha_count : 0), move_above(ct.n_h > 1 ? alpha_count : 0);
      std::vector<double> best_below(ct.n_h > 1 ? alpha_count : 0), move_below(ct.n_h > 1 ? alpha_count : 0);
      for (int row = r0; row < r1; ++row) {
        const int lev = row / l_count, i = row - lev * l_count;
        const double l = ct.lOf(i);
        double* next_u_row = &next_u_m[static_cast<std::size_t>(row) * alpha_count];
        double* next_v_row = &next_v_m[static_cast<std::size_t>(row) * alpha_count];
        for (int j = span.j0; j <= span.j1; ++j) next_u_row[j] = tu + l * dir_u[j], next_v_row[j] = tv + l * dir_v[j];
        for (int j = span.j0; j <= span.j1; ++j) best[j] = inf, best_move[j] = -1;
        if (ct.n_h > 1)
          for (int j = span.j0; j <= span.j1; ++j) best_above[j] = best_below[j] = inf, move_above[j] = move_below[j] = -1;
        for (int m = 0; m < moves; ++m) {
          const int pm = m % kMoves, dh = kDh[m / kMoves], qi = i - kDi[pm], qlev = lev - dh, q = qlev * l_count + qi;
          if (qi < 0 || qi >= l_count || qlev < 0 || qlev >= ct.n_h || q < reached.i0 || q > reached.i1) continue;
          // Predecessor (row q, j - dj) inside slice k's reached box; a level change reads
          // the costs its body allows (cur_down from above, cur_up from below).
          const int ja = std::max(span.j0, reached.j0 + kDj[pm]), jb = std::min(span.j1, reached.j1 + kDj[pm]);
          const std::vector<double>& from = dh == 0 ? cur : dh < 0 ? cur_down : cur_up;
          double* group_best = dh == 0 ? best.data() : dh < 0 ? best_above.data() : best_below.data();
          double* group_move = dh == 0 ? best_move.data() : dh < 0 ? move_above.data() : move_below.data();
          const double* pred_cost = &from[static_cast<std::size_t>(q) * alpha_count - kDj[pm]];
          const double* pred_u = &u_m[static_cast<std::size_t>(q) * alpha_count - kDj[pm]];
          const double* pred_v = &v_m[static_cast<std::size_t>(q) * alpha_count - kDj[pm]];
          if (world && m < kMoves)
            relaxMoveRow(pred_cost, pred_u, pred_v, next_u_row, next_v_row, group_best, group_move, ja, jb,
                         WorldF4{w4}, step_limit, m);
          else if (world)
            relaxMoveRow(pred_cost, pred_u, pred_v, next_u_row, next_v_row, group_best, group_move, ja, jb,
                         WorldF4Z{w4, dz2}, step_limit, m);
          else
            relaxMoveRow(pred_cost, pred_u, pred_v, next_u_row, next_v_row, group_best, group_move, ja, jb,
                         PaperF4{pref.w[3] * f4_paper[static_cast<std::size_t>(m) * l_count + i]}, step_limit, m);
        }
        // The level changes in the fixed move order (from above, then from below), where
        // strictly better and this cell's body is free at the level they come from.
        if (ct.n_h > 1)
          for (int j = span.j0; j <= span.j1; ++j) {
            takeIfBetter(best[j], best_move[j], best_above[j], move_above[j], [&] { return bodies_next.free(i, j, lev + 1); });
            takeIfBetter(best[j], best_move[j], best_below[j], move_below[j], [&] { return bodies_next.free(i, j, lev - 1); });
          }
        double* out = &next[static_cast<std::size_t>(row) * alpha_count];
        uint8_t* mv = &move[ct.index(k + 1, row, 0)];
        for (int j = span.j0; j <= span.j1; ++j) {
          out[j] = inf;
          if (best_move[j] < 0) continue;
          ++part->evaluated;
          if (!(in3d ? bodies_next.free(i, j, lev) && legality.sightAt(k + 1, i, j, lev, &part->exact)
                     : legality.evaluate(k + 1, i, j, &part->exact, lev)))
            continue;
          ++part->legal;
          out[j] = best[j] + f2_of_l[row] + f3_of_alpha[j];
          mv[j] = static_cast<uint8_t>(best_move[j]);
          part->reached.add(row, j);
        }
      }
    };
    legality.buildRays(k + 1, span.j0, span.j1);  // then the team decides their lines of sight
    team.run([&](int w) { decideRaysOf(legality, k + 1, span, w, threads); });
    const int n_rows = span.i1 - span.i0 + 1;
    const int reached_rows = reached.i1 - reached.i0 + 1, r0 = reached.i0;
    if (in3d)  // the bodies of slice k + 1, every distance of the span's angles
      team.run([&](int w) { bodies_next.fill(k + 1, l_count * w / threads, l_count * (w + 1) / threads, span.j0, span.j1); });
    if (ct.n_h > 1)
      team.run([&](int w) { levelChangeCosts(bodies_cur, ct, reached, r0 + reached_rows * w / threads,
                                             r0 + reached_rows * (w + 1) / threads, cur, cur_down, cur_up); });
    team.run([&](int w) { rows(span.i0 + n_rows * w / threads, span.i0 + n_rows * (w + 1) / threads, &parts[w]); });
    Box now;
    for (const SlicePart& part : parts) {
      now.merge(part.reached);
      exact_total += part.exact, evaluated_total += part.evaluated, plan.cells_visited += part.legal;
    }
    if (now.empty()) return stop(CameraStatus::NoPath, k + 1);
    reached = now;
    std::swap(cur, next), std::swap(u_m, next_u_m), std::swap(v_m, next_v_m), std::swap(bodies_cur, bodies_next);
  }
  plan.legality_checks = evaluated_total;
  plan.exact_los_tests = exact_total;
  finishPath(plan, ct, legality, cheapestPathBack(ct, cur, reached, move.get()), req.prefs, p, t0);
  return plan;
}

CameraPlan reactive(const CameraRequest& req, std::chrono::steady_clock::time_point t0) {
  const SightIndex& sight = *req.sight;
  const std::vector<TargetState>& target = *req.target;
  const ObserverParams& p = req.params;
  CameraPlan plan;
  plan.kind = PlannerKind::Reactive;
  const CTSpace ct = makeCTSpace(static_cast<int>(target.size()), p);
  for (int k = 0; k < ct.steps; ++k) {
    const ViewPreference pref = preferenceAt(req.prefs, k * p.dt_s, p);
    const TargetState& t = target[k];
    const double a = t.heading_rad + M_PI + std::clamp(pref.alpha0_rad, -p.alpha_range_rad, p.alpha_range_rad);
    CameraStep s;
    s.alpha_rad = std::clamp(pref.alpha0_rad, -p.alpha_range_rad, p.alpha_range_rad);
    // With levels: the one nearest h0, held (a follow camera does not search heights).
    s.h = ct.n_h > 1 ? std::clamp(static_cast<int>(std::lround((pref.h0_m - p.h_min_m) / p.h_step_m)), 0, ct.n_h - 1) : 0;
    s.h_m = ct.hOf(s.h);
    s.legal = false;
    const bool in3d = sight.columns() != nullptr;
    // Pull forward along the line of sight towards the guide, to the first clear point.
    for (double l = std::clamp(pref.l0_m, p.l_min_m, p.l_max_m); l >= p.l_min_m - 1e-9; l -= p.l_step_m) {
      const double u = t.u_m + l * std::cos(a), v = t.v_m + l * std::sin(a);
      s.l_m = l, s.u_m = u, s.v_m = v;
      if (in3d ? sight.bodyFree3d(u, v, s.h_m) && sight.sight3d(u, v, s.h_m, t.u_m, t.v_m)
               : sight.cameraFree(u, v) && sight.lineOfSight(u, v, t.u_m, t.v_m)) {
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
  plan.status = CameraStatus::Found;  // a step for every time step (checked: at least one)
  sumCost(plan, req.prefs, p);
  if (sight.columns()) auditCameraPlanInColumns(sight, target, p, plan);
  else auditCameraPlan(sight.grid(), target, p, plan);
  plan.plan_s = secondsSince(t0);
  return plan;
}

}  // namespace

CameraPlan planCamera(const CameraRequest& req) {
  const auto t0 = std::chrono::steady_clock::now();
  CameraPlan plan;
  if (checkRequest(req, plan)) {
    switch (req.kind) {
      case PlannerKind::BestFirst: plan = bestFirst(req, t0); break;
      case PlannerKind::Optimal: plan = optimal(req, t0); break;
      case PlannerKind::Reactive: plan = reactive(req, t0); break;
      case PlannerKind::Receding: break;  // refused by checkRequest: planReceding (receding.h)
    }
  } else {
    plan.kind = req.kind;
    plan.fail_step = -1;
    plan.plan_s = secondsSince(t0);
  }
  plan.found = plan.status == CameraStatus::Found;
  return plan;
}

namespace {

CameraPlan planWith(PlannerKind kind, const SightIndex& sight, const std::vector<TargetState>& target,
                    const ObserverParams& p, const std::vector<ViewPreference>& prefs) {
  CameraRequest r;
  r.kind = kind, r.sight = &sight, r.target = &target, r.params = p, r.prefs = prefs;
  return planCamera(r);
}

}  // namespace

CameraPlan planBestFirst(const SightIndex& sight, const std::vector<TargetState>& target, const ObserverParams& p,
                         const std::vector<ViewPreference>& prefs) {
  return planWith(PlannerKind::BestFirst, sight, target, p, prefs);
}

CameraPlan planOptimal(const SightIndex& sight, const std::vector<TargetState>& target, const ObserverParams& p,
                       const std::vector<ViewPreference>& prefs) {
  return planWith(PlannerKind::Optimal, sight, target, p, prefs);
}

CameraPlan planBestFirst(const OccupancyGrid& sight, const std::vector<TargetState>& target, const ObserverParams& p,
                         const std::vector<ViewPreference>& prefs, const DistanceMap* dm) {
  const SightIndex index(sight, p.camera_radius_m, dm);
  return planBestFirst(index, target, p, prefs);
}

CameraPlan planOptimal(const OccupancyGrid& sight, const std::vector<TargetState>& target, const ObserverParams& p,
                       const std::vector<ViewPreference>& prefs, const DistanceMap* dm) {
  const SightIndex index(sight, p.camera_radius_m, dm);
  return planOptimal(index, target, p, prefs);
}

CameraPlan planReactive(const OccupancyGrid& sight, const std::vector<TargetState>& target, const ObserverParams& p,
                        const std::vector<ViewPreference>& prefs) {
  const SightIndex index(sight, p.camera_radius_m);
  return planWith(PlannerKind::Reactive, index, target, p, prefs);
}

void smoothViewAngles(CameraPlan& plan, const std::vector<TargetState>& target, double max_beta, double smoothing,
                      double framing) {
  double look = 0;
  for (std::size_t k = 0; k < plan.steps.size(); ++k) {
    CameraStep& s = plan.steps[k];
    const double to_guide = std::atan2(target[k].v_m - s.v_m, target[k].u_m - s.u_m);
    if (k == 0) look = to_guide + framing;
    look += smoothing * std::remainder(to_guide + framing - look, 2 * M_PI);
    double beta = std::remainder(look - to_guide, 2 * M_PI);
    beta = std::clamp(beta, -max_beta, max_beta);  // the guide stays in the frame
    look = to_guide + beta;
    s.beta_rad = beta;
  }
}

void lookPoint(double cu, double cv, double gu, double gv, double beta, double& u, double& v, double min_d) {
  const double d = std::max(min_d, std::hypot(gu - cu, gv - cv));
  const double yaw = std::atan2(gv - cv, gu - cu) + beta;
  u = cu + d * std::cos(yaw), v = cv + d * std::sin(yaw);
}

void auditCameraPlan(const OccupancyGrid& sight, const std::vector<TargetState>& target, const ObserverParams& p,
                     CameraPlan& plan) {
  auditCameraPlan(ObstacleAudit(sight), target, p, plan);
}

void auditCameraPlan(const ObstacleAudit& audit, const std::vector<TargetState>& target, const ObserverParams& p,
                     CameraPlan& plan) {
  // Against the obstacle outlines with CGAL's exact predicates, not the planners' checks;
  // v_max with the planners' own predicate (speed_limit.h), so a move they build is judged alike.
  const double step_limit = stepLimit_m(p.v_max_mps, p.dt_s);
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
      if (!moveWithinLimit(s.u_m - prev.u_m, s.v_m - prev.v_m, step_limit)) ++plan.vmax_violations;
    }
  }
}

void auditCameraPlanInColumns(const SightIndex& sight, const std::vector<TargetState>& target, const ObserverParams& p,
                              CameraPlan& plan) {
  const double step_limit = stepLimit_m(p.v_max_mps, p.dt_s), climb_limit = stepLimit_m(p.vz_max_mps, p.dt_s);
  plan.occluded_steps = 0;
  plan.vmax_violations = 0;
  for (std::size_t k = 0; k < plan.steps.size(); ++k) {
    CameraStep& s = plan.steps[k];
    const TargetState& t = target[k];
    s.legal = std::isfinite(s.h_m) && sight.bodyFree3d(s.u_m, s.v_m, s.h_m) &&
              sight.sight3d(s.u_m, s.v_m, s.h_m, t.u_m, t.v_m);
    plan.occluded_steps += !s.legal;
    if (k > 0) {
      const CameraStep& prev = plan.steps[k - 1];
      if (!moveWithinLimit(s.u_m - prev.u_m, s.v_m - prev.v_m, step_limit) ||
          !climbWithinLimit(s.h_m - prev.h_m, climb_limit))
        ++plan.vmax_violations;
    }
  }
}

}  // namespace tourgen
