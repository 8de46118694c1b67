#pragma once
// The intelligent observer (paper §3–4): a camera that keeps the guide in view, planned in
// the configuration-time space CT''(t, l, α, h). The observer stands at
//   guide + l · (cos(θ + π + α), sin(θ + π + α))      (map frame, θ = guide heading)
// at height h above the floor. With one height level (the paper's CT''(t, l, α)) it is
// legal when its disk is free in the sight layout, inside the map, and the segment from it
// to the guide is clear in the sight layout. With height levels (SightIndex::setColumns)
// its body and its lines of sight to the guide's chest and head are tested in the 3D
// height columns instead. Moves go from slice k to k + 1 with |Δl index|, |Δα index|,
// |Δh index| <= 1, a horizontal speed <= v_max and a vertical speed <= vz_max.
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "tourgen/layout/clearance.h"
#include "tourgen/layout/grid.h"
#include "tourgen/layout/height_columns.h"

namespace tourgen {

class ObstacleAudit;  // tourgen/layout/audit.h

class DistanceMap;
class SightProfiles;  // observer/sight_profiles.h (private)

struct TargetState {
  double u_m, v_m, heading_rad;
};

/// What f4, the motion term of equation (1), measures for the move from the parent (l_p, α_p)
/// at step k − 1 to (l, α) at step k. Both are normalised by their range, like f2 and f3,
/// so f4 lies in [0, 1] for every legal move of the grid (f4Range gives the divisor).
///  Paper — the paper's f4 = dist(p(l, α, dir), p(l, α, 0)): the distance between the
///   parent's position and the position the camera would have had at the parent's time for
///   direction 0 (l, α unchanged), both relative to the guide's pose at the parent's time, so
///   the guide's own motion does not count: sqrt(l_p² + l² − 2 l_p l cos(α − α_p)) [m]
///   (guideFrameDistance). It does not depend on the heading. Divided by the largest such
///   distance of any move in the grid (the diagonal or sideways step at the largest l).
///  World — the camera's displacement in the world between its positions at k − 1 and k,
///   the guide's own motion included [m]. Divided by v_max · dt, the longest legal move.
/// With height levels a level change counts as motion in both: the distance becomes
/// sqrt(d² + Δh²), and the divisor sqrt(d_max² + h_step²).
/// The v_max constraint is the world displacement in both modes (legality, not cost).
enum class F4Mode { Paper, World };

/// The camera's configuration space and motion (paper §3). Every planner checks the limits
/// below once, before it allocates (request_checks.h), and answers BadRequest naming the
/// first field outside them.
struct ObserverParams {
  /// View distance l from the guide [m] [Limit: 0 <= l_min <= l_max, finite; step > 0].
  double l_min_m = 1.0, l_max_m = 6.0, l_step_m = 0.1;
  double alpha_range_rad = 1.91986;   ///< tracking angle α in [−range, +range], ±110° [rad] [Limit: 0..π]
  double alpha_step_rad = 0.0523599;  ///< α step of CT'', 3° [rad] [Limit: > 0]
  /// The camera's top speed [m/s] [Limit: > 0, finite]: a move is legal when within
  /// stepLimit_m(v_max, dt) (speed_limit.h), in every planner and audit alike.
  double v_max_mps = 2.0;
  double dt_s = 0.1;  ///< time step of CT'' [s] [Limit: > 0, finite]
  /// The camera is a disk of this radius in the sight layout [m] [Limit: >= 0]; the sight
  /// index must be built for max(radius, 1e-9).
  double camera_radius_m = 0.2;
  /// The start [m, rad] [Limit: finite]: the legal slice-0 configuration nearest to it in
  /// index steps (Chebyshev rings; ties: the smaller l index, then the smaller α index).
  double start_l_m = 3.0, start_alpha_rad = 0.0;
  F4Mode f4 = F4Mode::Paper;  ///< what equation (1)'s f4 measures
  /// Camera height levels above the floor [m]: h_min + n · h_step for n = 0 .. n_h − 1
  /// (makeCTSpace); one level when h_min == h_max (the 2D planner at that height)
  /// [Limit: finite, 0 < h_min <= h_max; step > 0; more than one level needs a sight index
  /// with height columns, and h_step <= vz_max · dt so that a level can change in a step].
  double h_min_m = 1.7, h_max_m = 1.7, h_step_m = 0.4;
  double vz_max_mps = 1.0;  ///< the camera's vertical speed limit [m/s] [Limit: > 0, finite]
  double start_h_m = 1.7;   ///< the start height [m] (the level nearest it first) [Limit: finite]
};

/// A viewing-preference set P = (l0, α0, w1..w4) in force for t in [from, to) (§3.2).
struct ViewPreference {
  double from_s = 0, to_s = 1e300;     ///< its time window [s] [Limit: not NaN]
  double l0_m = 3.0, alpha0_rad = 0.0; ///< preferred distance [m] and angle [rad] [Limit: finite]
  double w[4] = {1, 1, 1, 1};          ///< w1..w4 of equation (1) [Limit: finite, >= 0]
  /// Preferred camera height [m above the floor] and the weight w5 of the height term
  /// f5 = |h − h0| / (h_max − h_min) (0 with one level) [Limit: finite; w5 >= 0].
  double h0_m = 1.7, w5 = 1;
};

/// CT'' as a dense grid: index k·NR·NA + r·NA + j (DESIGN.md), where the row r = h·NL + i
/// holds height level h and distance i (with one level, r = i: the paper's CT''(t, l, α)).
/// The α grid is centred on 0 (straight behind): α_j = (j − n_half)·step for |α| <= range,
/// so with 3° steps a range of ±110° holds ±108°.
struct CTSpace {
  int steps = 0, n_l = 0, n_alpha = 0, n_half = 0;
  int n_h = 1;  ///< height levels
  ObserverParams p;
  int rows() const { return n_h * n_l; }
  double lOf(int i) const { return p.l_min_m + i * p.l_step_m; }
  double hOf(int h) const { return p.h_min_m + h * p.h_step_m; }
  double alphaOf(int j) const { return (j - n_half) * p.alpha_step_rad; }
  int alphaIndex(double alpha) const {
    const int j = n_half + static_cast<int>(std::lround(alpha / p.alpha_step_rad));
    return j < 0 ? 0 : (j >= n_alpha ? n_alpha - 1 : j);
  }
  /// The cell of step k, row i (= h·n_l + distance index; the distance index itself with
  /// one level) and angle index j.
  std::size_t index(int k, int i, int j) const {
    return (static_cast<std::size_t>(k) * rows() + i) * n_alpha + j;
  }
  std::size_t size() const { return static_cast<std::size_t>(steps) * rows() * n_alpha; }
};

CTSpace makeCTSpace(int steps, const ObserverParams& p);

/// The largest CT'' the planners take (best-first packs an index into 32 bits).
constexpr std::size_t kMaxCTCells = (std::size_t{1} << 32) - 1;

/// Obstacles that move (the tour's world.movers) as the camera planners see them, per time step
/// k (CT''s slice k): upright bodies standing on the floor up to top_m above it, each a box
/// (a rectangle half_length_m along the heading (cos_h, sin_h) in the map frame, half_width_m
/// across) or, when round, a disk of radius half_length_m. Each holds its mover over
/// [t_k − dt/2, t_k + dt/2]: its footprint at t_k lengthened by the speed · dt / 2 it goes either
/// way along its heading, or, when its heading changes in that window, the footprint's
/// circumscribed disk grown by speed · dt / 2. The guarantee Legality builds on it (moversAllow):
/// a camera whose disk, grown by v_max · dt / 2, misses every body of each step it stands at
/// misses the movers at every time between the steps too, moving straight at <= v_max; the
/// lines of sight are decided at the steps' times.
struct MovingBody {
  double u_m = 0, v_m = 0;
  double cos_h = 1, sin_h = 0;
  double half_length_m = 0, half_width_m = 0, top_m = 0;
  bool round = false;
};
struct MovingObstacles {
  std::vector<std::size_t> first;  ///< step k's bodies: bodies[first[k] .. first[k + 1]); steps + 1 entries
  std::vector<MovingBody> bodies;
  int steps() const { return first.empty() ? 0 : static_cast<int>(first.size()) - 1; }
};

/// Exact: the distance [m] from the map point (u, v) to body b's footprint (0 on or inside it).
double movingBodyDistance(const MovingBody& b, double u_m, double v_m);
/// Exact: whether the segment from (u0, v0) at height y0 to (u1, v1) at y1 (above the floor)
/// passes through body b (its footprint, from the floor to top_m; a segment only touching its
/// top or side does not).
bool segmentHitsMovingBody(double u0, double v0, double y0, double u1, double v1, double y1, const MovingBody& b);

/// What the planners ask of the sight layout, built once per layout and camera radius:
/// per cell, whether the camera's disk is certainly free, certainly not, or needs the
/// exact test (from the distance transform, the map's edge counted as a wall, which is not
/// kept: one byte per cell stays); the exact tests themselves; and, optionally, the
/// distance map for lines of sight.
class SightIndex {
 public:
  SightIndex(const OccupancyGrid& sight, double camera_radius_m, const DistanceMap* dm = nullptr);
  const OccupancyGrid& grid() const { return g_; }
  const DistanceMap* distanceMap() const { return dm_; }
  double cameraRadius() const { return r_; }
  double buildSeconds() const { return build_s_; }
  /// Lines of sight by exact rays from the guide, one per (step, alpha) and cached for
  /// every distance (as with a distance map), instead of a segment test per CT'' cell: for
  /// a map too large for a distance map (a plant), where the optimal planner would test
  /// tens of millions of segments. Always on with a distance map; the plans are the same.
  void setExactRays(bool on) { exact_rays_ = on; }
  bool exactRays() const { return exact_rays_ || dm_ != nullptr; }
  /// Exact: the camera's disk at (u, v) touches no blocked cell and stays inside the map.
  bool cameraFree(double u, double v) const;
  /// Exact: the segment touches no blocked cell square and stays inside the map (the
  /// direct segment-against-grid test, no distance map).
  bool lineOfSight(double u0, double v0, double u1, double v1) const;
  /// Exact: how far the ray from (u, v) along the unit vector (du, dv) stays clear of
  /// every blocked cell square and inside the map, up to max_len [m] (0 when the start
  /// is outside the map). A segment from (u, v) along it is clear iff shorter than this.
  double freeLength(double u_m, double v_m, double du, double dv, double max_len_m) const;
  /// Per cell (j * width + i): 0 the disk is certainly blocked, 1 certainly free, 2 ask
  /// cameraFree.
  uint8_t cameraClass(std::size_t cell) const { return camera_[cell]; }

  /// Planning with height levels: the 3D sight model (not owned, must outlive the index;
  /// built over the sight grid's frame) and the heights above the floor [m] of the guide's
  /// two points every line of sight must reach, its chest and its head. nullptr: the 2D
  /// sight layout alone, one height.
  void setColumns(const HeightColumns* columns, double chest_m, double head_m) {
    columns_ = columns, chest_m_ = chest_m, head_m_ = head_m;
  }
  const HeightColumns* columns() const { return columns_; }
  double chestHeight() const { return chest_m_; }
  double headHeight() const { return head_m_; }
  /// In the columns (precondition: columns() is set): the camera's body, a vertical
  /// cylinder of cameraRadius() from h − r to h + r above the floor, is free (bodyFree).
  bool bodyFree3d(double u_m, double v_m, double h_m) const;
  /// In the columns: the segments from the camera at (u, v) and height h to the guide at
  /// (gu, gv)'s chest and head are clear (sightLineClear).
  bool sight3d(double u_m, double v_m, double h_m, double gu_m, double gv_m) const;
  /// With columns: per grid cell (words per cell as the columns'), the levels occupied in any
  /// cell within `reach` cells of it (Chebyshev), made once per reach and kept (thread-safe;
  /// the planners' quick body test: Legality::bodyAt).
  const std::vector<uint64_t>& nearLevels(int reach) const;

  /// The movers every Legality made on this index sees (not owned, must outlive the plans;
  /// indexed by the plan's own steps, so only planners whose step k is the tour's step k take
  /// them: best-first, optimal and the on-line executor). nullptr: none.
  void setMovers(const MovingObstacles* movers) { movers_ = movers; }
  const MovingObstacles* movers() const { return movers_; }

 private:
  const OccupancyGrid& g_;
  double r_;
  const DistanceMap* dm_;
  std::vector<uint8_t> camera_;
  double build_s_ = 0;
  bool exact_rays_ = false;
  const HeightColumns* columns_ = nullptr;
  double chest_m_ = 1.3, head_m_ = 1.7;
  mutable std::mutex near_mutex_;
  mutable std::map<int, std::vector<uint64_t>> near_levels_;  // by reach
  const MovingObstacles* movers_ = nullptr;
};

/// Legality of CT'' cells (exact: camera disk against the blocked cells' squares; line
/// of sight against every cell it touches; the distance map only settles segments it
/// certifies, so the answer is the same with or without it).
class Legality {
 public:
  Legality(const SightIndex& sight, const std::vector<TargetState>& target, const CTSpace& ct);
  ~Legality();
  /// With height columns: decides the lines of sight of every (distance, level) of slice
  /// k's angles [j0, j1] at once (SightProfiles::clearAll, the same answers), so that threads
  /// may then evaluate its cells (evaluate otherwise walks a cell's lines itself, building
  /// what it needs, which is not thread-safe). Nothing to do without columns.
  void prepare(int k, int j0, int j1) const;
  /// prepare in two halves: buildRays (one thread) finds the rays' cells; decideRays then
  /// decides their lines of sight, and threads may run it on disjoint angle ranges at once.
  void buildRays(int k, int j0, int j1) const;
  void decideRays(int k, int j0, int j1) const;
  /// With height columns: evaluate decides a cell's lines of sight by preparing its whole
  /// (step, angle) ray the first time one of its cells is asked (a single thread's search
  /// that asks many cells of few rays: best-first). Off: a walk per cell.
  void sweepRays(bool on) { sweep_rays_ = on; }
  /// Computes the cell's legality; exact_tests counts the exact tests the distance map
  /// could not spare (segment tests without it; with it or SightIndex::exactRays, exact
  /// rays cast from the guide, one per (step, alpha) at most). Threads pass their own counter.
  /// With height levels, h is the level: the camera's body (bodyAt) and its lines of sight to
  /// the guide's chest and head in the height columns (each cell's pair counts as one exact
  /// test: the columns have no distance map).
  bool evaluate(int k, int i, int j, std::size_t* exact_tests, int h = 0) const;
  /// With height columns: the body of cell (k, i, j) at level h is free, tested with the
  /// move radius R = sqrt(r² + (v_max dt / 2)²) instead of r. The guarantee the planners
  /// build on it: a move between two cells whose bodies are free this way sweeps a free
  /// volume when it keeps its level (the capsule its disk sweeps lies within the two end
  /// disks of radius R); a move that changes level also needs each end's body free at the
  /// other end's level (then [h_lo − r, h_hi + r] is covered, as h_step <= 2r is checked).
  bool bodyAt(int k, int i, int j, int h) const;
  /// bodyAt for every level of (k, i, j) at once: `levels` (2 words) gets the occupied levels
  /// of the cells the body's disk of the move radius touches (bodyFree's cells), and the
  /// return says whether that disk stays on the grid. Then bodyFreeAt(levels, on_grid, h)
  /// answers bodyAt(k, i, j, h) exactly, for any h.
  bool bodyLevels(int k, int i, int j, uint64_t levels[2]) const;
  bool bodyFreeAt(const uint64_t levels[2], bool on_grid, int h) const;
  /// The lines of sight of evaluate alone (to the guide's chest and head), with height columns.
  bool sightAt(int k, int i, int j, int h, std::size_t* exact_tests) const;
  /// The movers (SightIndex::movers) at step k leave cell (i, j) at level h legal: the camera's
  /// disk grown by v_max · dt / 2 (its body from h − r to h + r) misses every moving body of
  /// step k, and its lines of sight at height h to the guide's chest and head pass through none
  /// (segmentHitsMovingBody). True without movers, or past their steps.
  /// evaluate, bodyAt and sightAt include it.
  bool moversAllow(int k, int i, int j, int h, bool body, bool sight) const;
  bool legal(int k, int i, int j, int h = 0) const {
    std::size_t exact = 0;
    return evaluate(k, i, j, &exact, h);
  }
  void observerAt(int k, int i, int j, double& u, double& v) const {
    const double l = ct_.lOf(i);
    u = target_[k].u_m + l * dir_u(k, j);
    v = target_[k].v_m + l * dir_v(k, j);
  }
  /// The unit vector from the guide to the camera at (k, alpha index j).
  double dir_u(int k, int j) const { return -(ch_[k] * ca_[j] - sh_[k] * sa_[j]); }
  double dir_v(int k, int j) const { return -(sh_[k] * ca_[j] + ch_[k] * sa_[j]); }
  const SightIndex& sight() const { return s_; }

 private:
  const SightIndex& s_;
  const std::vector<TargetState>& target_;
  const CTSpace& ct_;
  double inv_cell_;
  std::vector<double> ch_, sh_, ca_, sa_;  // cos, sin of the guide's heading per step; of alpha per index
  std::vector<double> bin_h_, bin_a_;      // the line of sight's direction in distance-map bins
  // With a distance map or exact rays: the exact free length of the ray from the guide per
  // (step, alpha), -1 until needed (atomic: threads may fill the same entry with the same value).
  std::unique_ptr<std::atomic<double>[]> ray_;
  // With height columns: the cells each (step, alpha) ray from the guide crosses, built when
  // first needed (sight_profiles.h).
  std::unique_ptr<SightProfiles> profiles_;
  void buildBodyMasks();
  bool evaluateStatic(int k, int i, int j, std::size_t* exact_tests) const;  // 2D: the layout alone
  double move_radius_m_ = 0;
  // prepare's answers: per (step, alpha) `mask_words_` words of row bits, and whether made.
  mutable std::vector<uint64_t> sight_masks_;
  mutable std::vector<uint8_t> mask_ready_;
  mutable int mask_words_ = 0;
  bool sweep_rays_ = false;
  // With height columns: per grid cell, the levels occupied within the move radius of any
  // point of it (so most body tests are one mask), and the mask of each level's body.
  const std::vector<uint64_t>* near_levels_ = nullptr;  // SightIndex::nearLevels
  std::vector<HeightRange> body_range_;  // per level: the columns' rule for its body
  std::vector<uint64_t> body_mask_;       // per level: 2 words (body_range_ Levels)
  int words_ = 1;
};

/// Receding: observer/receding.h (planReceding; planCamera does not take it).
enum class PlannerKind { BestFirst, Optimal, Reactive, Receding };

/// How a plan came out (a search outcome the caller decides on, not an error channel).
///  Found — a path through every time step (reactive: always, when there is a step).
///  NoPath — none exists (optimal; best-first's search is complete too); fail_step is the
///   first slice no reachable legal configuration sees (0: no legal start).
///  BudgetExhausted — max_nodes or time_budget_s ran out first; no steps. fail_step is the
///   slice after the deepest one best-first expanded, or the first one optimal did not compute.
///  TooLarge — CT'' holds more cells than the planners index (kMaxCTCells), or its l or α
///   axis more than kMaxAxisCells; nothing was allocated.
///  BadRequest — a null pointer, no time step, a parameter out of its limits, a non-finite
///   guide state, a negative weight, or a sight index built for another camera radius.
/// For the last two, CameraPlan::message says what, and fail_step is -1.
enum class CameraStatus { Found, NoPath, BudgetExhausted, TooLarge, BadRequest };
const char* toString(CameraStatus s);

/// The longest l or α axis the planners take [cells] (so a slice's index fits an int);
/// distances times height levels count as one axis (CTSpace's rows).
constexpr int kMaxAxisCells = 1 << 15;
/// The most camera height levels the planners take (a level step beyond a camera body's
/// height gains nothing; 64 levels of 0.1 m reach 6.4 m above the lowest).
constexpr int kMaxHeightLevelsPlanned = 64;

/// One planning request, for every planner (planCamera).
struct CameraRequest {
  PlannerKind kind = PlannerKind::BestFirst;
  /// The sight layout's index, built for params.camera_radius_m (the reactive planner uses
  /// its grid() and exact tests). Not owned; must outlive the call.
  const SightIndex* sight = nullptr;
  /// The guide, one state per time step, dt_s apart [Limit: >= 1 step]. Not owned.
  const std::vector<TargetState>* target = nullptr;
  ObserverParams params;
  std::vector<ViewPreference> prefs;
  /// Work limit, 0 = none. Best-first: expansions (cells_visited never exceeds it);
  /// optimal: cells evaluated (legality_checks never exceeds it: a slice is only started
  /// when all of its candidate cells fit). The reactive planner ignores it.
  std::size_t max_nodes = 0;
  /// Wall-clock limit [s], 0 = none. Checked every 1,024 expansions (best-first) and
  /// before every slice (optimal), so it may be overrun by that much work. Reactive: ignored.
  double time_budget_s = 0;
  /// The optimal planner's team [threads], 0 = automatic (min(4, hardware threads) once a
  /// slice holds 1,024 cells, else 1), n >= 1: exactly n [Limit: 0..64]. The path does not
  /// depend on it. Best-first and reactive run on the calling thread.
  int threads = 0;
};

struct CameraStep {
  int i = 0, j = 0;   ///< CT'' indices (reactive: the nearest ones)
  int h = 0;          ///< height level index
  double l_m = 0, alpha_rad = 0;
  /// The camera's height above the floor [m]: its level's (every planner sets it; NaN
  /// until then, so a step no planner made cannot pass for one at a height).
  double h_m = std::numeric_limits<double>::quiet_NaN();
  double u_m = 0, v_m = 0;
  double beta_rad = 0;  ///< view angle: the look direction minus the direction to the guide
  bool legal = true;  ///< reactive only may be false
};

/// The plan's summed step costs. f1 (the remaining time) is not summed: over a path through
/// every slice its sum is the same for every path, so it only steers best-first's order.
struct CostTerms {
  double f2 = 0, f3 = 0, f4 = 0;  ///< summed normalised terms, each weighted by its w
  double f5 = 0;                  ///< the height term, weighted by w5 (0 with one level)
  double total = 0;               ///< summed step cost w2 f2 + w3 f3 + w4 f4 + w5 f5 (stepCost)
};

struct CameraPlan {
  CameraStatus status = CameraStatus::NoPath;
  bool found = false;              ///< status == CameraStatus::Found
  PlannerKind kind = PlannerKind::BestFirst;
  std::string message;             ///< TooLarge, BadRequest: what is wrong
  std::vector<CameraStep> steps;   ///< one per time step when found
  std::size_t cells_visited = 0;   ///< expanded (best-first) or legal cells reached (optimal)
  std::size_t legality_checks = 0; ///< cells whose legality was decided (optimal: evaluated)
  std::size_t exact_los_tests = 0;  ///< segment tests the distance map could not settle
  CostTerms cost;
  int occluded_steps = 0, vmax_violations = 0;  ///< reactive; 0 for the others (audited)
  int fail_step = -1;              ///< NoPath, BudgetExhausted: see CameraStatus
  int threads = 1;                 ///< the team that ran it (optimal; 1 for the others)
  double plan_s = 0;
};

/// Plans the camera as the request says; checks the request once, then searches.
/// Best-first: the paper's search (§3.2) on equation (1), f = w1 f1 + w2 f2 + w3 f3 + w4 f4
/// with f1 = (t_e − t) / t_e, f2 = |l − l0| / (l_max − l_min), f3 = |α − α0| / (2 α_range)
/// and f4 as params.f4 says, all normalised to [0, 1], evaluated at each node on its own
/// (not summed along the path). Optimal: dynamic programming, the least summed step cost
/// w2 f2 + w3 f3 + w4 f4 (stepCost), or no path at all. Reactive: see planReactive.
CameraPlan planCamera(const CameraRequest& request);

/// The same as planCamera with that planner, no budget and automatic threads.
CameraPlan planBestFirst(const SightIndex& sight, const std::vector<TargetState>& target, const ObserverParams& p,
                         const std::vector<ViewPreference>& prefs);
CameraPlan planOptimal(const SightIndex& sight, const std::vector<TargetState>& target, const ObserverParams& p,
                       const std::vector<ViewPreference>& prefs);
/// The same, building the SightIndex for the call.
CameraPlan planBestFirst(const OccupancyGrid& sight, const std::vector<TargetState>& target, const ObserverParams& p,
                         const std::vector<ViewPreference>& prefs, const DistanceMap* dm = nullptr);
CameraPlan planOptimal(const OccupancyGrid& sight, const std::vector<TargetState>& target, const ObserverParams& p,
                       const std::vector<ViewPreference>& prefs, const DistanceMap* dm = nullptr);
/// A game engine's follow camera: hold (l0, α0), pull forward along the line of sight
/// when it is blocked; no look-ahead, no v_max.
CameraPlan planReactive(const OccupancyGrid& sight, const std::vector<TargetState>& target, const ObserverParams& p,
                        const std::vector<ViewPreference>& prefs);

/// The preference in force at time t (the last window containing t; defaults otherwise).
ViewPreference preferenceAt(const std::vector<ViewPreference>& prefs, double t_s, const ObserverParams& p);

/// f4's distance in the Paper mode [m]: from the camera at (l_from, α_from) to the camera at
/// (l_to, α_to), both relative to one and the same guide pose.
double guideFrameDistance(double l_from_m, double alpha_from_rad, double l_to_m, double alpha_to_rad);
/// What f4's distance is divided by [m] (F4Mode): v_max · dt (World), or the largest
/// guideFrameDistance of a move of the CT'' grid of p (Paper; 0 when the grid has one cell,
/// and then f4 is 0).
double f4Range(const ObserverParams& p);
/// f4's distance [m], by p.f4, of the move from one step of a plan (at k − 1) to the next.
double f4Distance(const ObserverParams& p, const CameraStep& from, const CameraStep& to);

/// Step cost of equation (1) without f1: w2 f2 + w3 f3 + w4 f4, normalised terms, with
/// f4 = f4_distance_m / f4Range(p) (f4_distance_m as f4Distance gives it). The optimal
/// planner minimises its sum; CameraPlan::cost sums it for every planner.
double stepCost(const ViewPreference& pref, const ObserverParams& p, double l, double alpha, double f4_distance_m);
/// The same with the height term: + w5 f5 at height h [m] (0 with one level).
double stepCost(const ViewPreference& pref, const ObserverParams& p, double l, double alpha, double h_m,
                double f4_distance_m);

/// Sums plan.cost (CostTerms) again from its steps, as the planners do: stepCost's terms of
/// every step after the first, with the preference in force at its time.
void sumCameraCost(CameraPlan& plan, const std::vector<ViewPreference>& prefs, const ObserverParams& p);

/// The view angle β (paper §3.1 post-processing): the camera looks at the guide
/// (β = 0) through a low-pass on its view direction, so small swings of the line of
/// sight do not shake the picture; β never exceeds `max_beta_rad` (keep it inside half
/// the horizontal field of view, so the guide never leaves the frame).
/// smoothing: the share of the remaining turn taken each step [Limit: (0, 1]].
/// framing_rad: the β aimed at (the guide sits that far right of the frame's centre)
/// [Limit: |framing| <= max_beta].
void smoothViewAngles(CameraPlan& plan, const std::vector<TargetState>& target, double max_beta_rad,
                      double smoothing = 0.35, double framing_rad = 0);

/// Where a camera at (cam_u, cam_v) with view angle β looks, in the map plane: along the
/// direction to the guide turned by β, as far away as the guide (at least min_distance_m).
/// camera.csv, the frames and the VRML/X3D export all aim this way.
void lookPoint(double cam_u, double cam_v, double guide_u, double guide_v, double beta_rad, double& u, double& v,
               double min_distance_m = 0);

/// Exact audit of a plan: every step legal, every move within v_max. Counts violations.
void auditCameraPlan(const OccupancyGrid& sight, const std::vector<TargetState>& target, const ObserverParams& p,
                     CameraPlan& plan);
/// The same against outlines already built (ObstacleAudit of the sight grid).
void auditCameraPlan(const ObstacleAudit& exact, const std::vector<TargetState>& target, const ObserverParams& p,
                     CameraPlan& plan);
/// A plan with heights against the height columns (precondition: sight.columns() set):
/// every step's body and lines of sight at its h_m (SightIndex::bodyFree3d, sight3d), and
/// every move within v_max horizontally and vz_max vertically. Counts violations. (The
/// exact audit against the model's triangles is audit3d's.)
void auditCameraPlanInColumns(const SightIndex& sight, const std::vector<TargetState>& target, const ObserverParams& p,
                              CameraPlan& plan);

}  // namespace tourgen
