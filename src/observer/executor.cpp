// On-line execution of a camera plan under user commands. Paper mode: the paper's §4.1 and
// Figure 5 (ExecuteSafePath, StartTime, FindPath), with the CT'' marks kept between steps
// ("this region is visited incrementally"). Viability mode, beyond the paper: the optimal
// planner's dynamic programming (planners.cpp) run backward from the last slice, so every
// cell knows whether the end of the tour is reachable from it, its cost-to-go and its move.
// With height levels the cells are CT''(t, l, α, h) and the moves the planners' 27 (a level
// change also needs each end's body free at the other end's level, Legality::bodyAt).
//
// What persists in Paper mode, and why it stays correct. One byte per CT'' cell (pstate):
//  - legality, once computed (kKnown, kLegal): a fixed property of the cell;
//  - a successor move (low five bits: one of movesOf's 9 or 27, kNoSucc when none, kEndSucc
//    in the last slice), set only when the cell is proven safe: it is legal and the move
//    leads, within v_max and one index step (a level change with its bodies free), to a
//    cell that is itself safe (or it is a legal cell of the last
//    slice). The cells of every safe path the executor adopts (the plan's, then each new
//    one) are marked so, and FindPath marks every cell it generates, with the move towards
//    the cell it was generated from (that cell is safe: q(t_s) on the safe path, or one
//    generated before). Marks are never removed, and a mark is never overwritten, so by
//    induction over the slices (moves only point forward in time) following the moves from
//    any marked cell is a legal path to the last slice. This is the part of R_b (§4.1) the
//    searches have visited; a q'' inside it is connected without a search ("settled").
// A second byte per cell (search) holds FindPath's own visited flag and the move towards
// the cell it was generated from in this search (so the new safe path is exactly the
// returning sub-path t_r plus the old path from t_s, Figure 5 line 11); it is cleared after
// every search through the search's own queue, so no step pays for clearing the grid.
// What does not persist: a failed search proves only that q'' cannot reach q(t_s) through
// that cone, not that it is unsafe, so nothing negative is kept beyond illegality.
#include "tourgen/observer/executor.h"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <thread>

#include "tourgen/base/threads.h"
#include "tourgen/base/timing.h"
#include "tourgen/observer/speed_limit.h"

#include "internal.h"
#include "tourgen/base/limits.h"

namespace tourgen {
namespace {

// Paper marks (pstate), one byte per cell: a successor move 0..26 (movesOf), kEndSucc or
// kNoSucc in the low five bits; legality above them.
constexpr uint8_t kSuccMask = 0x1F, kNoSucc = 0x1F, kEndSucc = kMoves3;
constexpr uint8_t kKnown = 0x40, kLegal = 0x80;
// FindPath's per-search byte: visited, and the move towards the cell it was generated from.
constexpr uint8_t kVisited = 0x80;
// Viability table (vmove), one byte per cell: 0..26 viable with that next move, kVEnd a
// viable cell of the last slice, else not viable: kVIllegal, kVLegalDead (legal, in R_f,
// no way to the end), kVUnknown (outside R_f: no execution gets there; not evaluated).
constexpr uint8_t kVEnd = kMoves3, kVLegalDead = 0xFD, kVIllegal = 0xFE, kVUnknown = 0xFF;

/// The move with index steps (di, dj) and level step dh (each -1, 0 or +1; movesOf's order).
int moveOf3(int di, int dj, int dh) { return moveOf(di, dj) + kMoves * (dh == 0 ? 0 : dh < 0 ? 1 : 2); }

/// One move m of the forward sweep over a row: a cell is reached when its predecessor is
/// (pred_reached: 1 reached, 0 not) and the move from (pred_u, pred_v) to (u_row, v_row) [m]
/// stays within v_max. Branch-free, so it vectorises.
__attribute__((target_clones("avx2", "default"))) void reachMove(
    const double* __restrict pred_reached, const double* __restrict pred_u, const double* __restrict pred_v,
    const double* __restrict u_row, const double* __restrict v_row, double* __restrict reach, int ja, int jb,
    double limit_m) {
  for (int j = ja; j <= jb; ++j) {
    const double du = u_row[j] - pred_u[j], dv = v_row[j] - pred_v[j];
    const double r = moveWithinLimit(du, dv, limit_m) ? pred_reached[j] : 0.0;
    reach[j] = r > reach[j] ? r : reach[j];
  }
}

}  // namespace

const char* toString(OnlineMode m) {
  switch (m) {
    case OnlineMode::Paper: return "paper";
    case OnlineMode::Viability: return "viability";
  }
  return "unknown";
}

const char* toString(OnlineReason r) {
  switch (r) {
    case OnlineReason::None: return "accepted";
    case OnlineReason::Collision: return "collision";
    case OnlineReason::NoReturn: return "no return";
    case OnlineReason::Speed: return "speed";
    case OnlineReason::OutOfRange: return "out of range";
    case OnlineReason::Finished: return "finished";
    case OnlineReason::NoPlan: return "no plan";
  }
  return "unknown";
}

struct OnlineExecutor::Impl {
  Impl(const SightIndex& s, const std::vector<TargetState>& t, const ObserverParams& params,
       const std::vector<ViewPreference>& w, OnlineMode m, bool cmp)
      : sight(s), target(t), p(params), prefs(w), mode(m), compare(cmp && m == OnlineMode::Viability) {}

  const SightIndex& sight;
  const std::vector<TargetState>& target;
  const ObserverParams p;
  const std::vector<ViewPreference> prefs;
  const OnlineMode mode;
  const bool compare;  // Viability: also decide every command as Figure 5 does
  CTSpace ct;
  std::unique_ptr<Legality> legality;
  bool ready = false;
  std::string message;
  int steps = 0, l_count = 0, alpha_count = 0;
  int levels = 1, rows_count = 0, moves = kMoves;  // height levels; CT'' rows (level · l_count + i); movesOf
  std::size_t slice_cells = 0;  // cells per slice
  double step_limit_m = 0;  // one step's longest move [m]: stepLimit_m (speed_limit.h), as the planners
  double climb_limit_m = 0;  // one step's longest climb [m]: stepLimit_m(vz_max, dt)

  // path[k]: the executed configuration for k <= tc, the safe path's for k > tc.
  std::vector<CameraStep> path;
  std::vector<CameraStep> executed;
  int tc = 0;
  OnlineCounts counts;
  double precompute_s = 0;

  // Paper marks (see the top of this file) and FindPath's queue.
  struct Node {
    int k, i, j;  // i: the row
  };
  std::vector<uint8_t> pstate, search;
  std::vector<Node> queue;

  // Viability: the table and the cost-to-go; path[k] for k >= chain_from follows vmove.
  std::vector<uint8_t> vmove;
  int threads = 0, pass_threads = 1;  // the pass's team: asked (0 = automatic), used
  int chain_from = 0;

  // Cells are (k, row, j), row = level · l_count + i (CTSpace); with one level row = i.
  int rowOf(const CameraStep& s) const { return s.h * l_count + s.i; }
  CameraStep makeStep(int k, int row, int j) const {
    CameraStep s;
    s.h = row / l_count, s.i = row - s.h * l_count, s.j = j;
    s.l_m = ct.lOf(s.i), s.alpha_rad = ct.alphaOf(j), s.h_m = ct.hOf(s.h);
    legality->observerAt(k, s.i, j, s.u_m, s.v_m);
    return s;
  }
  /// The move from (k, row_a, j_a) to (k + 1, row_b, j_b), when it changes the level: each
  /// end's body is free at the other end's level too (Legality::bodyAt, as the planners).
  bool levelChangeFree(int k, int row_a, int j_a, int row_b, int j_b) const {
    const int ha = row_a / l_count, hb = row_b / l_count;
    if (ha == hb) return true;
    return legality->bodyAt(k, row_a - ha * l_count, j_a, hb) && legality->bodyAt(k + 1, row_b - hb * l_count, j_b, ha);
  }
  /// Rows [r0, r1) of box b in slice k, with levels: src where the cell's body is also free at
  /// the level below (down) or above (up), else `none` (also where src is `none`).
  void levelGates(int k, const Box& b, int r0, int r1, const std::vector<double>& src, double none,
                  std::vector<double>& down, std::vector<double>& up) const {
    for (int row = r0; row < r1; ++row) {
      const int lev = row / l_count, i = row - lev * l_count;
      for (int j = b.j0; j <= b.j1; ++j) {
        const std::size_t c = static_cast<std::size_t>(row) * alpha_count + j;
        const bool any = src[c] != none;
        down[c] = any && lev > 0 && legality->bodyAt(k, i, j, lev - 1) ? src[c] : none;
        up[c] = any && lev + 1 < levels && legality->bodyAt(k, i, j, lev + 1) ? src[c] : none;
      }
    }
  }

  bool fail(const std::string& why) {
    message = why;
    return false;
  }
  bool setUp(const CameraPlan& plan);
  void viabilityPass();
  // The viability pass, in two sweeps over CT'' (PassScratch: what they share).
  struct PassScratch;
  /// Forward from the plan's start: the box of R_f's cells in every slice; vmove marks them
  /// kVLegalDead (the cells reached and illegal kVIllegal).
  std::vector<Box> reachableSweep(PassScratch& s);
  /// Backward from the last slice over R_f (reachable): vmove gets every viable cell's next move.
  void costToGoSweep(PassScratch& s, const std::vector<Box>& reachable);
  /// The forward sweep's sources of slice k: reached (1) or not (0), and with levels the same
  /// where the cell's body is also free at the level below (down) or above (up).
  struct ReachSources {
    const std::vector<double>*same, *down, *up;
  };
  void reachRow(PassScratch& s, int w, int k, int row, const Box& r, const Box& span,
                const ReachSources& from, std::vector<double>& reached_next, Box& got, std::size_t& exact);
  /// The backward sweep's successors of slice k + 1: cost-to-go plus their f2, f3 (f5) (inf:
  /// not viable), the same gated by the body one level down (up), and the slice's f4 weights.
  struct CostSources {
    const std::vector<double>*same, *down, *up;
    bool world;
    double w4, dz2, w4_paper;  // World: w4 · distance (dz2 the level step squared); Paper: w4 · table
    const std::vector<double>* f4_paper;
  };
  void costRow(PassScratch& s, int w, int k, int row, const Box& span, const Box& viable,
               const CostSources& from, std::vector<double>& cost_to_go, Box& got);
  /// The camera's direction from the guide in slice k, for the α indices of b, into s.dir_u, s.dir_v.
  void directions(PassScratch& s, int k, const Box& b) const;
  /// Row `row` (level · l_count + i) of slice k's camera positions [m] over the α indices of
  /// b, from s's directions.
  void positionsRow(const PassScratch& s, int k, int i, const Box& b, std::vector<double>& u_m,
                    std::vector<double>& v_m) const;

  // Paper mode.
  bool legalP(std::size_t idx, int k, int row, int j, std::size_t& checks) {
    uint8_t& s = pstate[idx];
    if (!(s & kKnown)) {
      std::size_t exact = 0;
      ++checks;
      const int lev = row / l_count;
      s |= kKnown | (legality->evaluate(k, row - lev * l_count, j, &exact, lev) ? kLegal : 0);
    }
    return (s & kLegal) != 0;
  }
  bool safeP(std::size_t idx) const { return (pstate[idx] & kSuccMask) != kNoSucc; }
  void markSafeP(std::size_t idx, uint8_t succ) {
    uint8_t& s = pstate[idx];
    s |= kKnown | kLegal;
    if ((s & kSuccMask) == kNoSucc) s = static_cast<uint8_t>((s & ~kSuccMask) | succ);
  }
  void markPathP(int from, int to) {  // the path's cells from..to (inclusive) as safe
    for (int k = from; k <= to; ++k) {
      const CameraStep& a = path[k];
      const CameraStep* b = k + 1 < steps ? &path[k + 1] : nullptr;
      const uint8_t succ = b ? static_cast<uint8_t>(moveOf3(b->i - a.i, b->j - a.j, b->h - a.h)) : kEndSucc;
      markSafeP(ct.index(k, rowOf(a), a.j), succ);
    }
  }
  // q'' is given by its row qr (level · l_count + i) and α index qj.
  int startTime(int qr, int qj, double qu, double qv) const;
  bool findPath(int ts, int qr, int qj, double qu, double qv, std::size_t& visited, std::size_t& checks);
  void clearSearch() {
    for (const Node& n : queue) search[ct.index(n.k, n.i, n.j)] = 0;
    queue.clear();
  }
  struct PaperDecision {
    bool accept = false, on_path = false, settled = false, searched = false;
    int ts = -1;
  };
  PaperDecision decidePaper(int qr, int qj, double qu, double qv, std::size_t& visited, std::size_t& checks);
  void executeSafePath(int qr, int qj, double qu, double qv, OnlineStepResult& r);
  void followMarksP(int qr, int qj);

  // Viability mode.
  void executeViable(int qr, int qj, double qu, double qv, OnlineStepResult& r);

  OnlineStepResult step(const OnlineCommand& u);
};

bool OnlineExecutor::Impl::setUp(const CameraPlan& plan) {
  auto num = [](double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", x);
    return std::string(b);
  };
  if (mode != OnlineMode::Paper && mode != OnlineMode::Viability) return fail("unknown on-line mode");
  if (target.empty()) return fail("the guide trajectory has no time step");
  if (!plan.found || plan.status != CameraStatus::Found)
    return fail(std::string("the camera plan was not found (status: ") + toString(plan.status) + ")");
  if (plan.kind != PlannerKind::BestFirst && plan.kind != PlannerKind::Optimal)
    return fail("only best-first and optimal plans can be executed (the reactive one is not safe)");
  if (plan.steps.size() != target.size())
    return fail("the plan has " + std::to_string(plan.steps.size()) + " steps, the guide " +
                std::to_string(target.size()));
  const bool params_ok = p.l_min_m >= 0 && std::isfinite(p.l_max_m) && p.l_max_m >= p.l_min_m && p.l_step_m > 0 &&
                         std::isfinite(p.l_step_m) && p.alpha_range_rad >= 0 && p.alpha_range_rad <= M_PI &&
                         p.alpha_step_rad > 0 && std::isfinite(p.alpha_step_rad) && p.v_max_mps > 0 &&
                         std::isfinite(p.v_max_mps) && p.dt_s > 0 && std::isfinite(p.dt_s) &&
                         p.camera_radius_m >= 0 && std::isfinite(p.camera_radius_m) && p.h_step_m > 0 &&
                         std::isfinite(p.h_step_m) && p.vz_max_mps > 0 && std::isfinite(p.vz_max_mps);
  if (!params_ok) return fail("the observer parameters are out of their limits (observer.h)");
  if (std::fabs(sight.cameraRadius() - std::max(p.camera_radius_m, 1e-9)) > 1e-12)
    return fail("the sight index was built for a camera radius of " + num(sight.cameraRadius()) + " m, the params say " +
                num(p.camera_radius_m) + " m");
  ct = makeCTSpace(static_cast<int>(target.size()), p);
  climb_limit_m = stepLimit_m(p.vz_max_mps, p.dt_s);
  if (ct.n_h > 1) {
    // Height levels: the planners' own conditions (request_checks.h).
    if (!sight.columns()) return fail("height levels need a sight index with height columns (SightIndex::setColumns)");
    if (ct.n_h > kMaxHeightLevelsPlanned)
      return fail("more than " + std::to_string(kMaxHeightLevelsPlanned) + " height levels");
    if (!climbWithinLimit(p.h_step_m, climb_limit_m))
      return fail("the level step " + num(p.h_step_m) + " m is more than vz_max · dt = " + num(p.vz_max_mps * p.dt_s) +
                  " m: no level change fits in a step");
  }
  if (ct.rows() > kMaxAxisCells || ct.n_alpha > kMaxAxisCells ||
      static_cast<double>(ct.steps) * ct.rows() * ct.n_alpha > static_cast<double>(kMaxCTCells))
    return fail("CT'' is larger than the planners take");
  {
    // The paper's marks and the search's are a byte per cell each, the viability table one.
    std::string why;
    if (!fitsMemoryBudget(3.0 * ct.steps * ct.rows() * ct.n_alpha, why)) return fail("CT'''s marks " + why);
  }
  steps = ct.steps, l_count = ct.n_l, alpha_count = ct.n_alpha;
  levels = ct.n_h, rows_count = ct.rows(), moves = movesOf(ct);
  slice_cells = static_cast<std::size_t>(rows_count) * alpha_count;
  legality = std::make_unique<Legality>(sight, target, ct);
  step_limit_m = stepLimit_m(p.v_max_mps, p.dt_s);
  // The plan must be safe itself: every step inside CT'' and legal, every move one index
  // step at most, within v_max and vz_max, and a level change's bodies free.
  path.resize(steps);
  for (int k = 0; k < steps; ++k) {
    const CameraStep& s = plan.steps[k];
    if (s.i < 0 || s.i >= l_count || s.j < 0 || s.j >= alpha_count || s.h < 0 || s.h >= levels)
      return fail("plan step " + std::to_string(k) + " lies outside CT'' (another grid?)");
    path[k] = makeStep(k, s.h * l_count + s.i, s.j);
    if (!legality->legal(k, s.i, s.j, s.h)) return fail("plan step " + std::to_string(k) + " is not legal here");
    if (k > 0) {
      const CameraStep& a = path[k - 1];
      if (std::abs(s.i - a.i) > 1 || std::abs(s.j - a.j) > 1 || std::abs(s.h - a.h) > 1)
        return fail("plan step " + std::to_string(k) + " moves more than one CT'' index step");
      if (!moveWithinLimit(path[k].u_m - a.u_m, path[k].v_m - a.v_m, step_limit_m))
        return fail("plan step " + std::to_string(k) + " moves faster than v_max");
      if (!climbWithinLimit(path[k].h_m - a.h_m, climb_limit_m))
        return fail("plan step " + std::to_string(k) + " climbs faster than vz_max");
      if (!levelChangeFree(k - 1, rowOf(a), a.j, rowOf(path[k]), s.j))
        return fail("plan step " + std::to_string(k) + " changes level where the camera's body is not free");
    }
  }
  executed.reserve(steps);
  executed.push_back(path[0]);
  if (mode == OnlineMode::Paper || compare) {
    pstate.assign(ct.size(), kNoSucc);
    search.assign(ct.size(), 0);
    queue.reserve(4096);
    markPathP(0, steps - 1);
  }
  if (mode == OnlineMode::Viability) {
    viabilityPass();
    chain_from = steps;  // the plan is not the cheapest continuation: no merging with it
  }
  return true;
}

/// What the viability pass's two sweeps share: the team and each member's row scratch, the
/// camera positions of slices k and k + 1 (swapped as a sweep moves on), and the camera's
/// direction from the guide per α index, of the slice being positioned.
struct OnlineExecutor::Impl::PassScratch {
  struct alignas(64) Part {  // one cache line each
    Box box;
    std::vector<double> a, b;  // per-row scratch
    std::vector<double> c, d, e, f;  // with levels: the level changes' per-row scratch
  };
  PassScratch(int threads, std::size_t slice_cells, int alpha_count, bool with_levels)
      : team(threads), parts(team.size()), u_m(slice_cells), v_m(slice_cells), next_u_m(slice_cells),
        next_v_m(slice_cells), dir_u(alpha_count), dir_v(alpha_count) {
    for (Part& part : parts) {
      part.a.resize(alpha_count), part.b.resize(alpha_count);
      if (with_levels) part.c.resize(alpha_count), part.d.resize(alpha_count), part.e.resize(alpha_count), part.f.resize(alpha_count);
    }
  }
  /// Member w's rows of b: [r0, r1).
  void rows(const Box& b, int w, int& r0, int& r1) const {
    const int n = b.i1 - b.i0 + 1, members = team.size();
    r0 = b.i0 + n * w / members, r1 = b.i0 + n * (w + 1) / members;
  }
  /// The union of the members' boxes.
  Box merged() const {
    Box all;
    for (const Part& part : parts) all.merge(part.box);
    return all;
  }
  SliceTeam team;
  std::vector<Part> parts;
  std::vector<double> u_m, v_m, next_u_m, next_v_m;  // [row * alpha_count + j], slices k and k + 1 [m]
  std::vector<double> dir_u, dir_v;                  // [j]
};

void OnlineExecutor::Impl::directions(PassScratch& s, int k, const Box& b) const {
  for (int j = b.j0; j <= b.j1; ++j) s.dir_u[j] = legality->dir_u(k, j), s.dir_v[j] = legality->dir_v(k, j);
}

void OnlineExecutor::Impl::positionsRow(const PassScratch& s, int k, int row, const Box& b, std::vector<double>& u_m,
                                        std::vector<double>& v_m) const {
  const double l = ct.lOf(row % l_count), tu = target[k].u_m, tv = target[k].v_m;
  double* ur = &u_m[static_cast<std::size_t>(row) * alpha_count];
  double* vr = &v_m[static_cast<std::size_t>(row) * alpha_count];
  for (int j = b.j0; j <= b.j1; ++j) ur[j] = tu + l * s.dir_u[j], vr[j] = tv + l * s.dir_v[j];
}

void OnlineExecutor::Impl::viabilityPass() {
  // Two sweeps over CT''. Forward from the plan's start: the cells some legal path within
  // v_max (and vz_max, a level change's bodies free) reaches (R_f, §4.1), each evaluated
  // once, as the optimal planner does; every configuration an execution can be in lies in
  // R_f (q' does, and q'' passed the speed, legality and level-change checks). Backward from
  // the last slice, on R_f only and without a legality test: cost-to-go and next move, the
  // optimal planner's pull step with the successors' costs. Both pull into a slice from the
  // one before (after), so its rows are independent and split between threads; the result
  // does not depend on the split.
  vmove.assign(ct.size(), kVUnknown);
  PassScratch scratch(threads > 0 ? threads : (slice_cells >= 1024 ? workerThreads(4) : 1), slice_cells, alpha_count,
                      levels > 1);
  pass_threads = scratch.team.size();
  const std::vector<Box> reachable = reachableSweep(scratch);
  costToGoSweep(scratch, reachable);
}

void OnlineExecutor::Impl::reachRow(PassScratch& s, int w, int k, int row, const Box& r,
                                    const Box& span, const ReachSources& from, std::vector<double>& reached_next,
                                    Box& got, std::size_t& exact) {
  // Slice k + 1's row: which cells a reached, legal cell of slice k moves to (within v_max, one
  // index step on each axis); then their legality, once. With levels, a move from the level
  // below (above) reads the sources whose body is free one level up (down), and needs this
  // cell's body free at the level it comes from, asked only for a legal cell not reached otherwise.
  PassScratch::Part& part = s.parts[w];
  const int lev = row / l_count, i = row - lev * l_count;
  positionsRow(s, k + 1, row, span, s.next_u_m, s.next_v_m);
  double* reached_row = &reached_next[static_cast<std::size_t>(row) * alpha_count];
  double* reach = part.a.data();
  double* from_below = levels > 1 ? part.c.data() : nullptr;
  double* from_above = levels > 1 ? part.d.data() : nullptr;
  for (int j = span.j0; j <= span.j1; ++j) reach[j] = 0;
  if (levels > 1)
    for (int j = span.j0; j <= span.j1; ++j) from_below[j] = from_above[j] = 0;
  for (int m = 0; m < moves; ++m) {
    const int pm = m % kMoves, dh = kDh[m / kMoves];
    const int qi = i - kDi[pm], qlev = lev - dh, q = qlev * l_count + qi;  // the predecessor's row in slice k
    if (qi < 0 || qi >= l_count || qlev < 0 || qlev >= levels || q < r.i0 || q > r.i1) continue;
    const int ja = std::max(span.j0, r.j0 + kDj[pm]), jb = std::min(span.j1, r.j1 + kDj[pm]);
    const std::ptrdiff_t off = static_cast<std::ptrdiff_t>(q) * alpha_count - kDj[pm];
    const std::vector<double>& src = dh == 0 ? *from.same : dh > 0 ? *from.up : *from.down;
    double* acc = dh == 0 ? reach : dh > 0 ? from_below : from_above;
    reachMove(src.data() + off, s.u_m.data() + off, s.v_m.data() + off,
              &s.next_u_m[static_cast<std::size_t>(row) * alpha_count],
              &s.next_v_m[static_cast<std::size_t>(row) * alpha_count], acc, ja, jb, step_limit_m);
  }
  for (int j = span.j0; j <= span.j1; ++j) {
    reached_row[j] = 0;
    const bool level_change = levels > 1 && (from_below[j] != 0 || from_above[j] != 0);
    if (reach[j] == 0 && !level_change) continue;
    const std::size_t idx = ct.index(k + 1, row, j);
    if (!legality->evaluate(k + 1, i, j, &exact, lev)) {
      vmove[idx] = kVIllegal;
      continue;
    }
    const bool in = reach[j] != 0 || (from_below[j] != 0 && legality->bodyAt(k + 1, i, j, lev - 1)) ||
                    (from_above[j] != 0 && legality->bodyAt(k + 1, i, j, lev + 1));
    if (!in) continue;  // legal, but only level changes its body cannot make lead here: outside R_f
    vmove[idx] = kVLegalDead;
    reached_row[j] = 1;
    got.add(row, j);
  }
}

std::vector<Box> OnlineExecutor::Impl::reachableSweep(PassScratch& s) {
  std::vector<Box> box(steps);  // the R_f cells of each slice
  // reached, reached_next: 1 where slice k (k + 1) is reached and legal, 0 elsewhere inside its span.
  std::vector<double> reached(slice_cells, 0.0), reached_next(slice_cells, 0.0);
  // With levels: reached where the cell's body is also free at the level below (above).
  std::vector<double> reached_down(levels > 1 ? slice_cells : 0, 0.0), reached_up(levels > 1 ? slice_cells : 0, 0.0);
  const ReachSources from{&reached, &reached_down, &reached_up};
  const int row0 = rowOf(path[0]);
  box[0].add(row0, path[0].j);
  vmove[ct.index(0, row0, path[0].j)] = kVLegalDead;  // legal, reached; the backward sweep decides
  reached[static_cast<std::size_t>(row0) * alpha_count + path[0].j] = 1;
  directions(s, 0, box[0]);
  positionsRow(s, 0, row0, box[0], s.u_m, s.v_m);
  const int row_reach = levels > 1 ? l_count + 1 : 1;  // a move reaches a distance step, or a level, further
  for (int k = 0; k + 1 < steps; ++k) {
    const Box& r = box[k];
    const Box span{std::max(0, r.i0 - row_reach), std::min(rows_count - 1, r.i1 + row_reach), std::max(0, r.j0 - 1),
                   std::min(alpha_count - 1, r.j1 + 1)};
    directions(s, k + 1, span);
    legality->prepare(k + 1, span.j0, span.j1);  // the threads only read the lines of sight
    if (levels > 1)
      s.team.run([&](int w) {
        int r0, r1;
        s.rows(r, w, r0, r1);
        levelGates(k, r, r0, r1, reached, 0.0, reached_down, reached_up);
      });
    s.team.run([&](int w) {
      PassScratch::Part& part = s.parts[w];
      Box got;  // local: the parts' boxes share cache lines
      std::size_t exact = 0;
      int r0, r1;
      s.rows(span, w, r0, r1);
      for (int row = r0; row < r1; ++row) reachRow(s, w, k, row, r, span, from, reached_next, got, exact);
      part.box = got;
    });
    box[k + 1] = s.merged();
    assert(!box[k + 1].empty());  // the plan's own path lies in R_f
    std::swap(s.u_m, s.next_u_m), std::swap(s.v_m, s.next_v_m), std::swap(reached, reached_next);
  }
  return box;
}

void OnlineExecutor::Impl::costRow(PassScratch& s, int w, int k, int row, const Box& span,
                                   const Box& viable, const CostSources& from, std::vector<double>& cost_to_go,
                                   Box& got) {
  // Slice k's row: every R_f cell's cheapest move to a viable successor (within v_max, one
  // index step on each axis), and its cost-to-go. With levels, a move up (down) reads the
  // successors whose body is free one level down (up), kept apart and taken where strictly
  // better and this cell's body is free at the level it moves to (asked only then).
  const double inf = std::numeric_limits<double>::infinity();
  PassScratch::Part& part = s.parts[w];
  const int lev = row / l_count, i = row - lev * l_count;
  double *best = part.a.data(), *best_move = part.b.data();
  double *best_up = part.c.data(), *move_up = part.d.data(), *best_down = part.e.data(), *move_down = part.f.data();
  positionsRow(s, k, row, span, s.u_m, s.v_m);
  const double* u_row = &s.u_m[static_cast<std::size_t>(row) * alpha_count];
  const double* v_row = &s.v_m[static_cast<std::size_t>(row) * alpha_count];
  for (int j = span.j0; j <= span.j1; ++j) best[j] = inf, best_move[j] = -1;
  if (levels > 1)
    for (int j = span.j0; j <= span.j1; ++j) best_up[j] = best_down[j] = inf, move_up[j] = move_down[j] = -1;
  for (int m = 0; m < moves; ++m) {
    const int pm = m % kMoves, dh = kDh[m / kMoves];
    const int qi = i + kDi[pm], qlev = lev + dh, q = qlev * l_count + qi;  // the successor's row in slice k + 1
    if (qi < 0 || qi >= l_count || qlev < 0 || qlev >= levels || q < viable.i0 || q > viable.i1) continue;
    const int ja = std::max(span.j0, viable.j0 - kDj[pm]), jb = std::min(span.j1, viable.j1 - kDj[pm]);
    // Successor (q, j + dj): pointers shifted by dj, so index j reads it.
    const std::ptrdiff_t off = static_cast<std::ptrdiff_t>(q) * alpha_count + kDj[pm];
    const std::vector<double>& src = dh == 0 ? *from.same : dh > 0 ? *from.down : *from.up;
    double* group_best = dh == 0 ? best : dh > 0 ? best_up : best_down;
    double* group_move = dh == 0 ? best_move : dh > 0 ? move_up : move_down;
    const double* succ_base = src.data() + off;
    const double* succ_u = s.next_u_m.data() + off;
    const double* succ_v = s.next_v_m.data() + off;
    if (from.world && dh == 0)
      relaxMoveRow(succ_base, u_row, v_row, succ_u, succ_v, group_best, group_move, ja, jb, WorldF4{from.w4},
                   step_limit_m, m);
    else if (from.world)
      relaxMoveRow(succ_base, u_row, v_row, succ_u, succ_v, group_best, group_move, ja, jb, WorldF4Z{from.w4, from.dz2},
                   step_limit_m, m);
    else
      relaxMoveRow(succ_base, u_row, v_row, succ_u, succ_v, group_best, group_move, ja, jb,
                   PaperF4{from.w4_paper * (*from.f4_paper)[static_cast<std::size_t>(m) * l_count + qi]}, step_limit_m, m);
  }
  if (levels > 1)  // the level changes in the fixed move order (down, then up)
    for (int j = span.j0; j <= span.j1; ++j) {
      if (move_down[j] >= 0 && best_down[j] < best[j] && legality->bodyAt(k, i, j, lev - 1))
        best[j] = best_down[j], best_move[j] = move_down[j];
      if (move_up[j] >= 0 && best_up[j] < best[j] && legality->bodyAt(k, i, j, lev + 1))
        best[j] = best_up[j], best_move[j] = move_up[j];
    }
  double* out = &cost_to_go[static_cast<std::size_t>(row) * alpha_count];
  uint8_t* mv = &vmove[ct.index(k, row, 0)];
  for (int j = span.j0; j <= span.j1; ++j) {
    out[j] = inf;
    if (mv[j] != kVLegalDead || best_move[j] < 0) continue;  // outside R_f, or no viable successor
    out[j] = best[j];
    mv[j] = static_cast<uint8_t>(best_move[j]);
    got.add(row, j);
  }
}

void OnlineExecutor::Impl::costToGoSweep(PassScratch& s, const std::vector<Box>& reachable) {
  const double inf = std::numeric_limits<double>::infinity();
  // cost_to_go (slice k), cost_to_go_next (k + 1); base: cost_to_go_next plus the slice's f2, f3 (and f5).
  std::vector<double> cost_to_go(slice_cells, inf), cost_to_go_next(slice_cells, inf), base(slice_cells, inf);
  // With levels: base where the successor's body is also free at the level below (above).
  std::vector<double> base_down(levels > 1 ? slice_cells : 0, inf), base_up(levels > 1 ? slice_cells : 0, inf);
  std::vector<double> f2_of_row(rows_count), f3_of_alpha(alpha_count);  // weighted, normalised, per index
  const double inv_l = p.l_max_m > p.l_min_m ? 1 / (p.l_max_m - p.l_min_m) : 0;
  const double inv_a = p.alpha_range_rad > 0 ? 1 / (2 * p.alpha_range_rad) : 0;
  const double inv_h = levels > 1 && p.h_max_m > p.h_min_m ? 1 / (p.h_max_m - p.h_min_m) : 0;
  const bool world = p.f4 == F4Mode::World;
  // f4's divisor: v_max · dt; with levels f4Range's, which counts a level step too (observer.h).
  const double inv_move = levels > 1 ? 1 / f4Range(p) : 1 / (p.v_max_mps * p.dt_s);
  // The Paper f4 of move m into l index i (from i - kDi[m % 9]), normalised.
  const std::vector<double> f4_paper = world ? std::vector<double>() : paperF4Table(ct);
  CostSources from{&base, &base_down, &base_up, world, 0, p.h_step_m * p.h_step_m, 0, &f4_paper};
  // The last slice: every R_f cell is viable, at no cost. cost_to_go_next, next_u_m, next_v_m: slice k + 1.
  Box viable;
  {
    const int k = steps - 1;
    directions(s, k, reachable[k]);
    for (int row = reachable[k].i0; row <= reachable[k].i1; ++row) {
      positionsRow(s, k, row, reachable[k], s.next_u_m, s.next_v_m);
      for (int j = reachable[k].j0; j <= reachable[k].j1; ++j) {
        const std::size_t idx = ct.index(k, row, j), c = static_cast<std::size_t>(row) * alpha_count + j;
        cost_to_go_next[c] = inf;
        if (vmove[idx] != kVLegalDead) continue;
        vmove[idx] = kVEnd, cost_to_go_next[c] = 0;
        viable.add(row, j);
      }
    }
  }
  for (int k = steps - 2; k >= 0 && !viable.empty(); --k) {
    const ViewPreference pref = preferenceAt(prefs, (k + 1) * p.dt_s, p);
    for (int row = viable.i0; row <= viable.i1; ++row) {
      const int lev = row / l_count;
      f2_of_row[row] = pref.w[1] * std::fabs(ct.lOf(row - lev * l_count) - pref.l0_m) * inv_l;
      if (levels > 1) f2_of_row[row] += pref.w5 * std::fabs(ct.hOf(lev) - pref.h0_m) * inv_h;
    }
    for (int j = viable.j0; j <= viable.j1; ++j)
      f3_of_alpha[j] = pref.w[2] * std::fabs(ct.alphaOf(j) - pref.alpha0_rad) * inv_a;
    for (int row = viable.i0; row <= viable.i1; ++row)
      for (int j = viable.j0; j <= viable.j1; ++j) {
        const std::size_t c = static_cast<std::size_t>(row) * alpha_count + j;
        base[c] = cost_to_go_next[c] + f2_of_row[row] + f3_of_alpha[j];  // inf stays inf
      }
    if (levels > 1)
      s.team.run([&](int w) {
        int r0, r1;
        s.rows(viable, w, r0, r1);
        levelGates(k + 1, viable, r0, r1, base, inf, base_down, base_up);
      });
    const Box& span = reachable[k];
    directions(s, k, span);
    from.w4 = pref.w[3] * inv_move, from.w4_paper = pref.w[3];
    s.team.run([&](int w) {
      PassScratch::Part& part = s.parts[w];
      Box got;
      int r0, r1;
      s.rows(span, w, r0, r1);
      for (int row = r0; row < r1; ++row) costRow(s, w, k, row, span, viable, from, cost_to_go, got);
      part.box = got;
    });
    viable = s.merged();
    std::swap(cost_to_go, cost_to_go_next), std::swap(s.u_m, s.next_u_m), std::swap(s.v_m, s.next_v_m);
  }
}

int OnlineExecutor::Impl::startTime(int qr, int qj, double qu, double qv) const {
  // StartTime (Figure 5, line 8): the first t_s > t_c whose q(t_s) lies in the cone of q''
  // at t_n = t_c + 1: at most one index step per slice on each axis (the level's too), and
  // v_max in the world. The distances grow by at most one step per slice along the safe
  // path, so once inside, the safe path stays inside; the first slice is the nearest return.
  const int tn = tc + 1, qh = qr / l_count, qi = qr - qh * l_count;
  for (int k = tn; k < steps; ++k) {
    const CameraStep& s = path[k];
    const int d = std::max({std::abs(s.i - qi), std::abs(s.j - qj), std::abs(s.h - qh)});
    if (d <= k - tn && moveWithinLimit(s.u_m - qu, s.v_m - qv, step_limit_m * (k - tn))) return k;
  }
  return -1;
}

bool OnlineExecutor::Impl::findPath(int ts, int qr, int qj, double qu, double qv, std::size_t& visited,
                                    std::size_t& checks) {
  // FindPath (Figure 5, line 9): breadth-first, backward in time from q(t_s), inside the
  // cone of q'' (a cell at slice k further than k − t_n index steps on an axis, or v_max ·
  // dt · (k − t_n) metres, from q'' cannot be reached from it, so the cone holds every cell
  // the search needs). Success as soon as q'' is generated; failure when the cone is exhausted.
  const int tn = tc + 1, qh = qr / l_count, qi = qr - qh * l_count;
  assert(queue.empty());
  const CameraStep& s = path[ts];
  search[ct.index(ts, rowOf(s), s.j)] = kVisited | kNoSucc;
  queue.push_back({ts, rowOf(s), s.j});
  visited = 1;
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const Node x = queue[head];  // x.i: its row
    const int k = x.k - 1, left = k - tn;  // the predecessors' slice, its steps after t_n
    const int xh = x.i / l_count, xi = x.i - xh * l_count;
    double xu, xv;
    legality->observerAt(x.k, xi, x.j, xu, xv);
    for (int m = 0; m < moves; ++m) {
      const int pm = m % kMoves;
      const int i = xi - kDi[pm], j = x.j - kDj[pm], h = xh - kDh[m / kMoves];  // the predecessor, moving to x by m
      if (i < 0 || j < 0 || h < 0 || i >= l_count || j >= alpha_count || h >= levels) continue;
      if (std::abs(i - qi) > left || std::abs(j - qj) > left || std::abs(h - qh) > left) continue;
      const int row = h * l_count + i;
      const std::size_t idx = ct.index(k, row, j);
      if (search[idx] & kVisited) continue;
      double u, v;
      legality->observerAt(k, i, j, u, v);
      if (!moveWithinLimit(xu - u, xv - v, step_limit_m)) continue;
      if (!moveWithinLimit(u - qu, v - qv, step_limit_m * left)) continue;
      if (!legalP(idx, k, row, j, checks)) continue;
      if (h != xh && !levelChangeFree(k, row, j, x.i, x.j)) continue;
      search[idx] = static_cast<uint8_t>(kVisited | m);
      markSafeP(idx, static_cast<uint8_t>(m));  // it reaches x, which is safe
      queue.push_back({k, row, j});
      ++visited;
      if (left == 0) return true;  // the cone's apex at t_n is q'' itself
    }
  }
  return false;
}

/// Figure 5's decision on q'' (row qr) from the current state; visited and checks grow by
/// the cells FindPath marked and the legality it computed.
OnlineExecutor::Impl::PaperDecision OnlineExecutor::Impl::decidePaper(int qr, int qj, double qu, double qv,
                                                                      std::size_t& visited_total, std::size_t& checks) {
  PaperDecision d;
  const int tn = tc + 1;
  const std::size_t idx = ct.index(tn, qr, qj);
  if (rowOf(path[tn]) == qr && path[tn].j == qj) {  // the push lands on the safe path: nothing to find
    d.accept = d.on_path = true;
    return d;
  }
  if (safeP(idx)) {  // connected by an earlier search, or on a safe path adopted before
    d.accept = d.settled = true;
    return d;
  }
  if (tn == steps - 1) {  // the end of the tour: a legal q'' needs no way back
    markSafeP(idx, kEndSucc);
    d.accept = true;
    return d;
  }
  d.ts = startTime(qr, qj, qu, qv);
  if (d.ts < 0) return d;
  d.searched = true;
  std::size_t visited = 0;
  d.accept = findPath(d.ts, qr, qj, qu, qv, visited, checks);
  visited_total += visited;
  return d;
}

void OnlineExecutor::Impl::followMarksP(int qr, int qj) {
  // The new safe path from q'' along the marks, until it meets the old one (from there on
  // the old one is kept) or ends.
  int row = qr, j = qj;
  for (int k = tc + 1; k < steps; ++k) {
    if (k > tc + 1 && rowOf(path[k]) == row && path[k].j == j) break;
    path[k] = makeStep(k, row, j);
    const uint8_t m = pstate[ct.index(k, row, j)] & kSuccMask;
    if (k + 1 < steps) {
      assert(m < moves);
      row += rowStepOf(m, l_count), j += kDj[m % kMoves];
    }
  }
}

void OnlineExecutor::Impl::executeSafePath(int qr, int qj, double qu, double qv, OnlineStepResult& r) {
  // ExecuteSafePath's loop body (Figure 5, lines 8-14) for q'' = q' + u (legal, within speed).
  const int tn = tc + 1;
  const PaperDecision d = decidePaper(qr, qj, qu, qv, r.visited, r.legality_checks);
  r.t_s = d.ts;
  r.settled = d.settled;
  if (d.accept && d.searched) {
    // Line 11: t' <- t_r + t*(t_s), t_r read back from the search's own moves.
    int row = qr, j = qj;
    for (int k = tn; k < d.ts; ++k) {
      path[k] = makeStep(k, row, j);
      const uint8_t m = search[ct.index(k, row, j)] & kSuccMask;
      row += rowStepOf(m, l_count), j += kDj[m % kMoves];
    }
    assert(row == rowOf(path[d.ts]) && j == path[d.ts].j);
  } else if (d.accept && !d.on_path) {
    followMarksP(qr, qj);
  }
  clearSearch();
  r.accepted = d.accept;
  r.reason = d.accept ? OnlineReason::None : OnlineReason::NoReturn;
}

void OnlineExecutor::Impl::executeViable(int qr, int qj, double qu, double qv, OnlineStepResult& r) {
  const int tn = tc + 1;
  const std::size_t idx = ct.index(tn, qr, qj);
  uint8_t& v = vmove[idx];
  if (v == kVUnknown) {  // outside R_f: cannot happen for a q'' within v_max of q'; kept for safety
    std::size_t exact = 0;
    ++r.legality_checks;
    const int lev = qr / l_count;
    v = legality->evaluate(tn, qr - lev * l_count, qj, &exact, lev) ? kVLegalDead : kVIllegal;
  }
  if (v == kVIllegal || !levelChangeFree(tc, rowOf(path[tc]), path[tc].j, qr, qj)) {
    r.reason = OnlineReason::Collision;
    return;
  }
  const bool viable = v <= kVEnd;
  if (compare) {  // what Figure 5 would decide from this same state: its work counted apart
    const auto t0 = std::chrono::steady_clock::now();
    const PaperDecision d = decidePaper(qr, qj, qu, qv, r.paper_visited, r.paper_legality_checks);
    clearSearch();
    r.paper_micros = secondsSince(t0) * 1e6;
    r.paper_checked = true, r.paper_accepts = d.accept;
    ++counts.paper_compared;
    if (viable && !d.accept) ++counts.paper_refused_safe;
    if (!viable && d.accept) ++counts.paper_accepted_unsafe;
  }
  if (!viable) {
    r.reason = OnlineReason::NoReturn;
    return;
  }
  // The cheapest continuation from q'', until it meets the safe path where that one is
  // already the cheapest continuation (from chain_from on).
  int row = qr, j = qj;
  for (int k = tn; k < steps; ++k) {
    if (k > tn && k >= chain_from && rowOf(path[k]) == row && path[k].j == j) break;
    path[k] = makeStep(k, row, j);
    const std::size_t c = ct.index(k, row, j);
    const uint8_t m = vmove[c];
    if (compare) markSafeP(c, m);  // a safe path adopted: the paper's marks know it too
    if (k + 1 < steps) {
      assert(m < moves);
      row += rowStepOf(m, l_count), j += kDj[m % kMoves];
    }
  }
  chain_from = tn;
  r.accepted = true;
  r.reason = OnlineReason::None;
}

OnlineStepResult OnlineExecutor::Impl::step(const OnlineCommand& u) {
  const auto t0 = std::chrono::steady_clock::now();
  OnlineStepResult r;
  auto done = [&](OnlineStepResult& res) {
    res.micros = std::max(0.0, secondsSince(t0) * 1e6 - res.paper_micros);  // the mode's own, without the comparison
    return res;
  };
  if (!ready) {
    r.reason = OnlineReason::NoPlan;
    ++counts.no_plan;
    return done(r);
  }
  if (tc + 1 >= steps) {
    r.reason = OnlineReason::Finished;
    r.executed = path[tc];
    ++counts.finished;
    return done(r);
  }
  const int tn = tc + 1;
  r.t_n = tn;
  const CameraStep& q1 = path[tc];  // q'
  auto decide = [&] {
    if (!std::isfinite(u.dl_m) || !std::isfinite(u.dalpha_rad) || !std::isfinite(u.dh_m) ||
        std::fabs(u.dl_m) > 4 * p.l_step_m || std::fabs(u.dalpha_rad) > 4 * p.alpha_step_rad ||
        std::fabs(u.dh_m) > 4 * p.h_step_m)
      return (void)(r.reason = OnlineReason::Speed);  // far beyond one index step (and no overflow in lround)
    const long di = std::lround(u.dl_m / p.l_step_m), dj = std::lround(u.dalpha_rad / p.alpha_step_rad);
    const long dh = std::lround(u.dh_m / p.h_step_m);
    if (std::abs(di) > 1 || std::abs(dj) > 1 || std::abs(dh) > 1) return (void)(r.reason = OnlineReason::Speed);
    const int qi = q1.i + static_cast<int>(di), qj = q1.j + static_cast<int>(dj), qh = q1.h + static_cast<int>(dh);
    if (qi < 0 || qj < 0 || qh < 0 || qi >= l_count || qj >= alpha_count || qh >= levels)
      return (void)(r.reason = OnlineReason::OutOfRange);
    if (di == 0 && dj == 0 && dh == 0) {
      r.zero_command = r.accepted = true;
      return;
    }
    double qu, qv;
    legality->observerAt(tn, qi, qj, qu, qv);
    if (!moveWithinLimit(qu - q1.u_m, qv - q1.v_m, step_limit_m))  // the one predicate (speed_limit.h)
      return (void)(r.reason = OnlineReason::Speed);
    if (!climbWithinLimit(ct.hOf(qh) - q1.h_m, climb_limit_m)) return (void)(r.reason = OnlineReason::Speed);
    const int qr = qh * l_count + qi;
    if (mode == OnlineMode::Paper) {
      if (!legalP(ct.index(tn, qr, qj), tn, qr, qj, r.legality_checks) ||
          !levelChangeFree(tc, rowOf(q1), q1.j, qr, qj))
        return (void)(r.reason = OnlineReason::Collision);
      executeSafePath(qr, qj, qu, qv, r);
    } else {
      executeViable(qr, qj, qu, qv, r);
    }
  };
  decide();
  // Figure 5, line 14: the camera moves to the safe path's configuration at t_n (q'' when
  // accepted: the accepted branches put it there).
  r.executed = path[tn];
  executed.push_back(path[tn]);
  tc = tn;
  ++counts.executed;
  if (r.accepted) {
    ++counts.accepted;
    counts.zero += r.zero_command;
    counts.settled += r.settled;
  } else {
    switch (r.reason) {
      case OnlineReason::Collision: ++counts.collision; break;
      case OnlineReason::NoReturn: ++counts.no_return; break;
      case OnlineReason::Speed: ++counts.speed; break;
      case OnlineReason::OutOfRange: ++counts.out_of_range; break;
      default: assert(false && "a refused command has a reason"); break;
    }
  }
  return done(r);
}

OnlineExecutor::OnlineExecutor(const CameraPlan& plan, const SightIndex& sight, const std::vector<TargetState>& target,
                               const ObserverParams& params, const std::vector<ViewPreference>& prefs, OnlineMode mode,
                               bool compare_with_paper, int threads)
    : impl_(std::make_unique<Impl>(sight, target, params, prefs, mode, compare_with_paper)) {
  const auto t0 = std::chrono::steady_clock::now();
  impl_->threads = std::clamp(threads, 0, 64);
  impl_->ready = impl_->setUp(plan);
  impl_->precompute_s = secondsSince(t0);
}

OnlineExecutor::~OnlineExecutor() = default;
OnlineExecutor::OnlineExecutor(OnlineExecutor&&) noexcept = default;
OnlineExecutor& OnlineExecutor::operator=(OnlineExecutor&&) noexcept = default;

// A moved-from executor has no Impl: it answers as one whose plan was refused.
namespace {
const std::string kMovedFrom = "the executor was moved from";
const std::vector<CameraStep> kNoSteps;
const OnlineCounts kNoCounts;
}  // namespace

bool OnlineExecutor::ready() const { return impl_ && impl_->ready; }
const std::string& OnlineExecutor::message() const { return impl_ ? impl_->message : kMovedFrom; }
OnlineMode OnlineExecutor::mode() const { return impl_ ? impl_->mode : OnlineMode::Paper; }
OnlineStepResult OnlineExecutor::step(const OnlineCommand& u) {
  if (impl_) return impl_->step(u);
  OnlineStepResult r;
  r.reason = OnlineReason::NoPlan;
  return r;
}
int OnlineExecutor::currentStep() const { return impl_ ? impl_->tc : 0; }
int OnlineExecutor::steps() const { return impl_ ? impl_->steps : 0; }
const std::vector<CameraStep>& OnlineExecutor::executedPath() const { return impl_ ? impl_->executed : kNoSteps; }
const OnlineCounts& OnlineExecutor::counts() const { return impl_ ? impl_->counts : kNoCounts; }
double OnlineExecutor::precomputeSeconds() const { return impl_ ? impl_->precompute_s : 0; }
int OnlineExecutor::passThreads() const { return !impl_ || impl_->vmove.empty() ? 0 : impl_->pass_threads; }

std::vector<CameraStep> OnlineExecutor::safePath() const {
  if (!ready()) return {};
  return std::vector<CameraStep>(impl_->path.begin() + impl_->tc, impl_->path.end());
}

std::size_t OnlineExecutor::bytesPerCell() const {
  if (!impl_) return 0;
  const Impl& m = *impl_;
  return (m.pstate.empty() ? 0 : 2) + (m.vmove.empty() ? 0 : 1);
}

bool OnlineExecutor::viable(int k, int i, int j, int h) const {
  if (!impl_) return false;
  const Impl& m = *impl_;
  if (m.vmove.empty() || k < 0 || i < 0 || j < 0 || h < 0 || k >= m.steps || i >= m.l_count || j >= m.alpha_count ||
      h >= m.levels)
    return false;
  return m.vmove[m.ct.index(k, h * m.l_count + i, j)] <= kVEnd;
}

double OnlineExecutor::costToGo(int k, int i, int j, int h) const {
  if (!viable(k, i, j, h)) return std::numeric_limits<double>::infinity();
  // Not stored (four more bytes per cell): summed along the next moves, which the pass chose
  // as the least cost-to-go, with stepCost.
  const Impl& m = *impl_;
  double sum = 0;
  CameraStep a = m.makeStep(k, h * m.l_count + i, j);
  for (int t = k; t + 1 < m.steps; ++t) {
    const int row = m.rowOf(a);
    const uint8_t mv = m.vmove[m.ct.index(t, row, a.j)];
    assert(mv < m.moves);
    const CameraStep b = m.makeStep(t + 1, row + rowStepOf(mv, m.l_count), a.j + kDj[mv % kMoves]);
    const ViewPreference pref = preferenceAt(m.prefs, (t + 1) * m.p.dt_s, m.p);
    sum += m.levels > 1 ? stepCost(pref, m.p, b.l_m, b.alpha_rad, b.h_m, f4Distance(m.p, a, b))
                        : stepCost(pref, m.p, b.l_m, b.alpha_rad, f4Distance(m.p, a, b));
    a = b;
  }
  return sum;
}

}  // namespace tourgen
