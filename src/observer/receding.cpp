// The receding-horizon camera (see receding.h): per execution step, predict the guide over
// the window, best-first over the window's CT'' from the camera's real position, execute
// the first move, record whether the real guide is in sight.
#include "tourgen/observer/receding.h"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <unordered_map>

#include "tourgen/base/units.h"
#include "tourgen/base/limits.h"
#include "tourgen/observer/speed_limit.h"

#include "internal.h"
#include "request_checks.h"

namespace tourgen {
namespace {

/// Directions tried for the way out of a box that appeared over the camera.
constexpr int kEscapeDirections = 64;
/// WindowCells: windows of up to this many CT'' cells are kept dense, longer ones sparse.
constexpr std::size_t kDenseWindowCells = std::size_t{1} << 22;

/// (l, α) of a camera at (u, v) relative to the guide (observer.h's convention).
void relativeTo(const TargetState& g, double u, double v, double& l, double& alpha) {
  l = std::hypot(u - g.u_m, v - g.v_m);
  alpha = l > 0 ? wrapAngle(std::atan2(v - g.v_m, u - g.u_m) - g.heading_rad - M_PI) : 0.0;
}

uint64_t openKey(float f, uint32_t idx) {
  uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  return (static_cast<uint64_t>(bits) << 32) | idx;
}

/// What the window search keeps per CT'' cell it touched: the stamp of the step that
/// touched it (cells of older steps count as untouched), its legality once known, the move
/// that reached it. Dense for small windows, a hash map for long ones.
struct WindowCells {
  struct Cell {
    uint32_t stamp = 0;
    uint8_t legality = 0;  // 0 unknown, 1 legal, 2 illegal
    uint8_t move = 255;    // 255: not reached
  };
  std::vector<Cell> dense;
  std::unordered_map<uint32_t, Cell> sparse;
  bool use_dense = true;
  uint32_t stamp = 0;
  void begin(std::size_t cells) {
    ++stamp;
    use_dense = cells <= kDenseWindowCells;
    if (use_dense && dense.size() < cells) dense.resize(cells);
    if (!use_dense) sparse.clear();
  }
  Cell& at(uint32_t idx) {
    Cell& c = use_dense ? dense[idx] : sparse[idx];
    if (c.stamp != stamp) c = Cell{stamp, 0, 255};
    return c;
  }
};

std::string num(double x) { return requestNumber(x); }

/// planReceding's request, checked once as planCamera checks its own (planners.cpp's
/// checkRequest: the same parameter limits and sizes) before anything is allocated. False,
/// with plan.status (BadRequest or TooLarge) and plan.message set, when it cannot be planned.
bool checkRecedingRequest(const std::vector<SightChange>& sights, const std::vector<TargetState>& actual,
                          const ObserverParams& p, const std::vector<ViewPreference>& prefs, const RecedingParams& rp,
                          CameraPlan& plan) {
  auto bad = [&](CameraStatus st, const std::string& why) {
    plan.status = st, plan.message = why, plan.fail_step = -1;
    return false;
  };
  if (actual.empty()) return bad(CameraStatus::BadRequest, "the guide has no time step");
  if (sights.empty() || !sights[0].sight || sights[0].from_step != 0) return bad(CameraStatus::BadRequest, "no layout from step 0");
  const std::string problem = observerRequestProblem(
      p,
      {{"window", static_cast<double>(rp.window), rp.window >= 0, ">= 0 (0: the whole tour)"},
       {"budget_us", rp.budget_us, rp.budget_us >= 0 && std::isfinite(rp.budget_us), ">= 0"},
       {"max_window", static_cast<double>(rp.max_window), rp.max_window >= 1, ">= 1"},
       {"max_expansions", static_cast<double>(rp.max_expansions), rp.max_expansions >= 1, ">= 1"},
       {"margin_weight", rp.margin_weight, rp.margin_weight >= 0 && std::isfinite(rp.margin_weight), ">= 0"}},
      actual, prefs);
  if (!problem.empty()) return bad(CameraStatus::BadRequest, problem);
  for (std::size_t n = 0; n < sights.size(); ++n) {
    if (!sights[n].sight || (n > 0 && sights[n].from_step < sights[n - 1].from_step))
      return bad(CameraStatus::BadRequest, "layout " + std::to_string(n) + " is missing or out of order");
    const std::string radius = cameraRadiusProblem(sights[n].sight->cameraRadius(), p.camera_radius_m);
    if (!radius.empty()) return bad(CameraStatus::BadRequest, radius);
  }
  // Sizes, in floating point before anything is cast or allocated: one window's CT'' (the
  // largest window the run can search) must fit the 32-bit cell indices and the memory budget.
  double n_l = 0, n_alpha = 0, n_h = 1;
  const std::string axes = axisSizeProblem(p, n_l, n_alpha, n_h);
  if (!axes.empty()) {
    // With levels, a level step the camera cannot climb or sweep is a bad request; too many cells too large.
    const bool bad_step = n_h > 1 && n_h <= kMaxHeightLevelsPlanned && n_l * n_h <= kMaxAxisCells && n_alpha <= kMaxAxisCells;
    return bad(bad_step ? CameraStatus::BadRequest : CameraStatus::TooLarge, axes);
  }
  if (n_h > 1 && !sights[0].sight->columns())
    return bad(CameraStatus::BadRequest, "height levels need a sight index with height columns (SightIndex::setColumns)");
  if (n_h > 1 && sights.size() > 1)
    return bad(CameraStatus::BadRequest, "the receding camera with height levels plans in a world that does not change: "
                                         "give one layout (no boxes that appear), or one height");
  if (actual.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    return bad(CameraStatus::TooLarge, std::to_string(actual.size()) + " steps; the planners take at most " +
                                           std::to_string(std::numeric_limits<int>::max()));
  const double rest = static_cast<double>(actual.size()) - 1;
  const double window = rp.window > 0 ? std::min<double>(rp.window, rest)
                        : rp.budget_us > 0 ? std::min<double>(std::max(rp.max_window, 5), rest)
                                           : rest;
  const double slices = std::max(window, 1.0) + 1, cells = slices * n_l * n_alpha * n_h;
  const char* which = rp.window > 0 ? "window" : rp.budget_us > 0 ? "largest window (max_window)" : "whole-tour window";
  if (cells > static_cast<double>(kMaxCTCells))
    return bad(CameraStatus::TooLarge, std::string("the ") + which + "'s CT'' would have " + num(cells) + " cells (" +
                                           num(slices) + " steps); the planners take at most " +
                                           num(static_cast<double>(kMaxCTCells)) + "; give a smaller camera.window");
  // Memory: the window's cells (8 bytes each while dense; past kDenseWindowCells a hash map
  // of the cells one step's expansions touch, ~48 bytes each), Legality's ray cache and
  // trigonometry per slice, the prediction, and the per-step records.
  const double window_cells = cells <= static_cast<double>(kDenseWindowCells)
                                  ? 8.0 * cells
                                  : 8.0 * static_cast<double>(kDenseWindowCells) + 48.0 * 9 * rp.max_expansions;
  double bytes = window_cells + slices * (8.0 * n_alpha + 4 * 8.0 + 3 * 24.0) + 24.0 * n_alpha +
                 static_cast<double>(actual.size()) * (24.0 + 8.0 + 4.0 + 2.0);
  if (n_h > 1) {  // each window's Legality: two masks of column levels per grid cell, a profile per (slice, angle)
    const HeightColumns& c = *sights[0].sight->columns();
    bytes += 16.0 * c.frame.width * c.frame.height * c.words + slices * n_alpha * (24.0 * (p.l_max_m / c.frame.cell_m + 2) + 8);
  }
  std::string why;
  if (!fitsMemoryBudget(bytes, why))
    return bad(CameraStatus::TooLarge, std::string("the ") + which + "'s CT'' (" + num(slices) + " steps of " + num(n_l) +
                                           " x " + num(n_alpha) + ") " + why + "; give a smaller camera.window");
  return true;
}

}  // namespace

StepTimes summarizeStepTimes(std::vector<double> us) {
  StepTimes t;
  if (us.empty()) return t;
  std::sort(us.begin(), us.end());
  double sum = 0;
  for (double v : us) sum += v;
  t.mean_us = sum / us.size();
  t.p99_us = us[std::min(us.size() - 1, static_cast<std::size_t>(0.99 * us.size()))];
  t.max_us = us.back();
  return t;
}

void ConstantTurnPredictor::predict(const std::vector<TargetState>& seen, int steps, double dt, std::vector<TargetState>& out) {
  out.clear();
  const TargetState& g = seen.back();
  double speed = 0, turn = 0;  // [m per step], [rad per step]
  if (seen.size() >= 2) {
    const TargetState& q = seen[seen.size() - 2];
    speed = std::hypot(g.u_m - q.u_m, g.v_m - q.v_m);
    turn = wrapAngle(g.heading_rad - q.heading_rad);
  }
  (void)dt;
  double u = g.u_m, v = g.v_m, h = g.heading_rad;
  for (int m = 0; m < steps; ++m) {
    // Along the arc: the chord at the mean heading of the step.
    const double mid = h + turn / 2;
    u += speed * std::cos(mid), v += speed * std::sin(mid), h += turn;
    out.push_back({u, v, h});
  }
}

void KnownWalkPredictor::predict(const std::vector<TargetState>& seen, int steps, double, std::vector<TargetState>& out) {
  out.clear();
  const std::size_t k = seen.size() - 1;
  for (int m = 1; m <= steps; ++m) out.push_back(walk_[std::min(k + m, walk_.size() - 1)]);
}

CameraPlan planReceding(const SightIndex& sight, const std::vector<TargetState>& actual, const ObserverParams& p,
                        const std::vector<ViewPreference>& prefs, const RecedingParams& rp, GuidePredictor& predictor,
                        RecedingStats* stats) {
  return planReceding(std::vector<SightChange>{{0, &sight}}, actual, p, prefs, rp, predictor, stats);
}

struct RecedingCamera::Impl {
  std::vector<SightChange> sights;
  ObserverParams p;
  std::vector<ViewPreference> prefs;
  RecedingParams rp;
  GuidePredictor& predictor;
  std::size_t in_force = 0;  // sights[in_force] is the layout of the current step
  const SightIndex* current = nullptr;
  CTSpace slice_axes;  // one slice of CT'': the (l, α, h) axes every window's slices share
  int l_count = 0, alpha_count = 0, h_count = 1;
  std::size_t slice_cells = 0;  // cells per slice of CT'' (rows × angles; a row is level · l_count + distance)
  // Height levels: bodies and lines of sight in the sight index's height columns. The body
  // at a position off the window's grid (the camera's real one) is tested with the move
  // radius, as Legality::bodyAt tests a cell's, so that a move from it sweeps a free volume.
  bool in3d = false;
  double move_radius_m = 0, inv_h = 0;
  double step_m = 0;      // v_max · dt: the length of a full-speed move the camera makes [m]
  double step_limit = 0;  // stepLimit_m: the longest move it may make (speed_limit.h) [m]
  double f4_range = 0, inv_l = 0, inv_a = 0;
  double cam_u_m = 0, cam_v_m = 0;  // the camera's real position (decided at the step before)
  int cam_h = 0;                    // and its level
  // Leaving a box that appeared over the camera: the layout the camera was last free in
  // (the way out may not pass through its obstacles) and the exit it is moving to.
  const SightIndex* free_sight = nullptr;
  bool escaping = false;
  double exit_u = 0, exit_v = 0;
  int k = -1;             // the step executed last
  WindowCells cells;
  std::vector<uint64_t> open;
  std::vector<TargetState> seen, predicted, window_target;
  // The whole-tour window's last path (world positions for the steps after the current
  // one) and the prediction it was planned on: reused while the prediction stays the same.
  struct Place {
    double u_m, v_m;
    int h;
  };
  std::vector<Place> kept_path;
  std::vector<TargetState> kept_prediction;
  int window = 5, run = 0;
  RecedingStats st;
  std::size_t cells_visited = 0, legality_checks = 0, exact_los_tests = 0;
  std::string message;

  Impl(std::vector<SightChange> s, const ObserverParams& params, std::vector<ViewPreference> pr, const RecedingParams& r,
       GuidePredictor& pred)
      : sights(std::move(s)), p(params), prefs(std::move(pr)), rp(r), predictor(pred) {
    current = sights.empty() ? nullptr : sights[0].sight;
    if (!current || sights[0].from_step != 0) message = "no layout from step 0";
    slice_axes = makeCTSpace(1, p);
    l_count = slice_axes.n_l, alpha_count = slice_axes.n_alpha, h_count = slice_axes.n_h;
    slice_cells = static_cast<std::size_t>(slice_axes.rows()) * alpha_count;
    in3d = current && current->columns();
    if (h_count > 1 && message.empty() && !in3d) message = "height levels need a sight index with height columns";
    if (h_count > 1 && message.empty() && sights.size() > 1)
      message = "the receding camera with height levels plans in a world that does not change";
    const double radius = current ? current->cameraRadius() : p.camera_radius_m, half_move = 0.5 * p.v_max_mps * p.dt_s;
    move_radius_m = std::sqrt(radius * radius + half_move * half_move) + 1e-9;  // Legality's move radius
    inv_h = h_count > 1 ? 1 / (p.h_max_m - p.h_min_m) : 0;
    step_m = p.v_max_mps * p.dt_s;
    step_limit = stepLimit_m(p.v_max_mps, p.dt_s);
    f4_range = f4Range(p), inv_l = p.l_max_m > p.l_min_m ? 1 / (p.l_max_m - p.l_min_m) : 0;
    inv_a = p.alpha_range_rad > 0 ? 1 / (2 * p.alpha_range_rad) : 0;
    window = rp.window > 0 ? rp.window : (rp.budget_us > 0 ? 5 : 0);
  }

  static bool freeIn(const SightIndex& sight, double u, double v) {
    const OccupancyGrid& g = sight.grid();
    const int ci = g.cellU(u), cj = g.cellV(v);
    if (!g.inside(ci, cj)) return false;
    const uint8_t cls = sight.cameraClass(static_cast<std::size_t>(cj) * g.width + ci);
    return cls == 1 || (cls == 2 && sight.cameraFree(u, v));
  }
  /// The camera free at (u, v): its disk in the sight layout; with levels its body at the
  /// camera's level h (the move radius, see in3d).
  bool cameraFree(double u, double v) const { return cameraFree(u, v, cam_h); }
  bool cameraFree(double u, double v, int h) const {
    if (!in3d) return freeIn(*current, u, v);
    const HeightColumns& c = *current->columns();
    const double y = c.floor_y_m + slice_axes.hOf(h), r = current->cameraRadius();
    return bodyFree(c, u, -v, move_radius_m, y - r, y + r);
  }
  /// The guide at g in sight from (u, v) at level h: the sight layout's segment, or with
  /// levels the lines to its chest and head in the columns.
  bool sees(double u, double v, int h, double gu, double gv) const {
    return in3d ? current->sight3d(u, v, slice_axes.hOf(h), gu, gv) : current->lineOfSight(u, v, gu, gv);
  }
  /// A move between cells of a window (m, i, j, h) -> (m + 1, ni, nj, nh) that changes
  /// level also needs each end's body free at the other end's level (Legality::bodyAt).
  static bool levelChangeFree(const Legality& legality, int m, int i, int j, int h, int ni, int nj, int nh) {
    return nh == h || (legality.bodyAt(m, i, j, nh) && legality.bodyAt(m + 1, ni, nj, h));
  }

  /// The way out of a box that appeared over the camera (receding.h's guarantee): along each
  /// of kEscapeDirections straight lines from (cam_u_m, cam_v_m), sampled 1/8 cell apart, the first
  /// point free in the layout now in force, provided every sample before it is free in
  /// free_sight (the layout the camera was last free in: the line crosses the box only, no
  /// wall). Of the exits reachable in the fewest full-speed steps, one that sees the guide
  /// if any, then the nearest. Sets exit_u/exit_v; false when no line has an exit.
  bool chooseExit(const TargetState& guide) {
    const OccupancyGrid& g = current->grid();
    const double ds_m = g.cell_m / 8, reach_m = std::hypot(g.width, g.height) * g.cell_m;
    const long samples = static_cast<long>(std::ceil(reach_m / ds_m));
    long best_steps = std::numeric_limits<long>::max();
    bool best_sees = false;
    double best_d = 0;
    for (int q = 0; q < kEscapeDirections; ++q) {
      const double a = 2 * M_PI * q / kEscapeDirections, cq = std::cos(a), sq = std::sin(a);
      for (long n = 1; n <= samples; ++n) {
        double d = n * ds_m, u = cam_u_m + d * cq, v = cam_v_m + d * sq;
        if (cameraFree(u, v)) {
          // One sample further when it is free too: the first free sample may touch the box
          // exactly (grid-aligned geometry), which the exact audit counts as a hit.
          if (const double u2 = u + ds_m * cq, v2 = v + ds_m * sq; cameraFree(u2, v2)) d += ds_m, u = u2, v = v2;
          const long steps = static_cast<long>(std::ceil(d / step_m - 1e-9));
          const bool sees = current->lineOfSight(u, v, guide.u_m, guide.v_m);
          if (steps < best_steps || (steps == best_steps && (sees > best_sees || (sees == best_sees && d < best_d))))
            best_steps = steps, best_sees = sees, best_d = d, exit_u = u, exit_v = v;
          break;
        }
        if (!free_sight || !freeIn(*free_sight, u, v)) break;  // a wall that was there before, or the map's edge
      }
    }
    return best_steps != std::numeric_limits<long>::max();
  }
  void nearestIndices(double l, double alpha, int& i, int& j) const {
    i = std::clamp(static_cast<int>(std::lround((l - p.l_min_m) / p.l_step_m)), 0, l_count - 1);
    j = slice_axes.alphaIndex(alpha);
  }

  /// The start: the legal configuration nearest (in index steps) to (start_l, start_alpha,
  /// start_h) at step 0, as the other planners start.
  bool start(const TargetState& guide) {
    const std::vector<TargetState> first{guide};
    const CTSpace ct0 = makeCTSpace(1, p);
    const Legality L0(*current, first, ct0);
    int i0, j0;
    nearestIndices(p.start_l_m, p.start_alpha_rad, i0, j0);
    const int h0 = h_count > 1 ? std::clamp(static_cast<int>(std::lround((p.start_h_m - p.h_min_m) / p.h_step_m)), 0,
                                            h_count - 1)
                               : 0;
    for (int ring = 0; ring < std::max({l_count, alpha_count, h_count}); ++ring)
      for (int di = -ring; di <= ring; ++di)
        for (int dj = -ring; dj <= ring; ++dj)
          for (int dh = std::max(-ring, -h0); dh <= std::min(ring, h_count - 1 - h0); ++dh) {
            if (std::max({std::abs(di), std::abs(dj), std::abs(dh)}) != ring) continue;
            const int i = i0 + di, j = j0 + dj, h = h0 + dh;
            if (i < 0 || j < 0 || i >= l_count || j >= alpha_count || !L0.legal(0, i, j, h)) continue;
            L0.observerAt(0, i, j, cam_u_m, cam_v_m);
            cam_h = h;
            return true;
          }
    return false;
  }

  /// Calls f(q, ni, nj, nh, cell, nu_m, nv_m) for every move q (movesOf: with levels, the 27)
  /// from (m, i, j, h), at (u_m, v_m), into slice m + 1 that stays on the axes of CT'', reaches
  /// a cell not reached yet and is within v_max (and vz_max: one level step, the request's check).
  template <class F>
  void forEachNewMove(const Legality& legality, const CTSpace& ct, int m, int i, int j, int h, double u_m, double v_m,
                      F&& f) {
    const int moves = movesOf(ct);
    for (int q = 0; q < moves; ++q) {
      const int pm = q % kMoves, ni = i + kDi[pm], nj = j + kDj[pm], nh = h + kDh[q / kMoves];
      if (ni < 0 || nj < 0 || nh < 0 || ni >= l_count || nj >= alpha_count || nh >= h_count) continue;
      WindowCells::Cell& c = cells.at(static_cast<uint32_t>(ct.index(m + 1, nh * l_count + ni, nj)));
      if (c.move != 255) continue;
      double nu, nv;
      legality.observerAt(m + 1, ni, nj, nu, nv);
      if (moveWithinLimit(nu - u_m, nv - v_m, step_limit)) f(q, ni, nj, nh, c, nu, nv);
    }
  }
  /// Cell index idx of a window's slice m as (row's level h, distance i, angle j).
  void cellOf(uint32_t idx, int m, int& h, int& i, int& j) const {
    const int rem = static_cast<int>(idx - m * slice_cells), row = rem / alpha_count;
    j = rem - row * alpha_count, h = row / l_count, i = row - h * l_count;
  }
  /// The cell move q reached idx (slice m) from, in slice m − 1.
  uint32_t previousCell(const CTSpace& ct, uint32_t idx, int m, uint8_t q) const {
    int h, i, j;
    cellOf(idx, m, h, i, j);
    return static_cast<uint32_t>(ct.index(m - 1, h * l_count + i - rowStepOf(q, l_count), j - kDj[q % kMoves]));
  }
  /// The first move from the camera's real position (cam_u_m, cam_v_m, cam_h) to slice 1's
  /// cell (i, j, h), at (u, v): within v_max, and with a level change the real position's
  /// body free at the new level and the cell's at the old one.
  bool firstMoveFree(const Legality& legality, int i, int j, int h, double u, double v) const {
    if (!moveWithinLimit(u - cam_u_m, v - cam_v_m, step_limit)) return false;
    return h == cam_h || (cameraFree(cam_u_m, cam_v_m, h) && legality.bodyAt(1, i, j, cam_h));
  }

  /// Recovery, when no first move keeps the predicted guide in sight: over the window, moves
  /// that need only be free and within v_max, to the soonest configuration that sees the
  /// predicted guide again (ties: the usual terms). True, with (nu, nv) its first move, if any.
  bool recover(const Legality& legality, const CTSpace& ct, int window_steps, int i0, int j0, double& nu, double& nv,
               int& nh) {
    cells.begin(static_cast<std::size_t>(window_steps + 1) * slice_cells);
    std::vector<uint32_t> frontier, next;
    // Free: the disk in the sight layout, or with levels the cell's body (Legality::bodyAt).
    auto cellFree = [&](int m, int i, int j, int h, double u, double v) {
      return in3d ? legality.bodyAt(m, i, j, h) : cameraFree(u, v);
    };
    for (int q = 0; q < movesOf(ct); ++q) {
      const int pm = q % kMoves, i = i0 + kDi[pm], j = j0 + kDj[pm], h = cam_h + kDh[q / kMoves];
      if (i < 0 || j < 0 || h < 0 || i >= l_count || j >= alpha_count || h >= h_count) continue;
      double u, v;
      legality.observerAt(1, i, j, u, v);
      const uint32_t idx = static_cast<uint32_t>(ct.index(1, h * l_count + i, j));
      WindowCells::Cell& c = cells.at(idx);
      if (c.move != 255 || !firstMoveFree(legality, i, j, h, u, v) || !cellFree(1, i, j, h, u, v)) continue;
      c.move = static_cast<uint8_t>(q);
      frontier.push_back(idx);
    }
    std::size_t expansions = 0;
    for (int m = 1; m <= window_steps && !frontier.empty() && expansions < rp.max_expansions; ++m) {
      // The first of this slice that sees the predicted guide, nearest the preference.
      uint32_t goal = UINT32_MAX;
      double best = 1e300;
      for (uint32_t idx : frontier) {
        int h, i, j;
        cellOf(idx, m, h, i, j);
        double u, v;
        legality.observerAt(m, i, j, u, v);
        const TargetState& g = window_target[static_cast<std::size_t>(m)];
        if (!sees(u, v, h, g.u_m, g.v_m)) continue;
        const ViewPreference pref = preferenceAt(prefs, (k + m) * p.dt_s, p);
        double f = std::fabs(ct.lOf(i) - pref.l0_m) * inv_l + std::fabs(ct.alphaOf(j) - pref.alpha0_rad) * inv_a;
        if (h_count > 1) f += std::fabs(ct.hOf(h) - pref.h0_m) * inv_h;
        if (f < best) best = f, goal = idx;
      }
      if (goal != UINT32_MAX) {
        uint32_t idx = goal;
        for (int q = m; q > 1; --q) idx = previousCell(ct, idx, q, cells.at(idx).move);
        int i, j;
        cellOf(idx, 1, nh, i, j);
        legality.observerAt(1, i, j, nu, nv);
        return true;
      }
      if (m == window_steps) break;
      next.clear();
      for (uint32_t idx : frontier) {
        ++expansions;
        int h, i, j;
        cellOf(idx, m, h, i, j);
        double u, v;
        legality.observerAt(m, i, j, u, v);
        forEachNewMove(legality, ct, m, i, j, h, u, v,
                       [&](int q, int ni, int nj, int nh2, WindowCells::Cell& c, double wu, double wv) {
                         if (!cellFree(m + 1, ni, nj, nh2, wu, wv) || !levelChangeFree(legality, m, i, j, h, ni, nj, nh2))
                           return;
                         c.move = static_cast<uint8_t>(q);
                         next.push_back(static_cast<uint32_t>(ct.index(m + 1, nh2 * l_count + ni, nj)));
                       });
      }
      frontier.swap(next);
    }
    return false;
  }

  /// Else follow the guide's trail: towards the latest place the guide was seen at that the
  /// camera can see from where it is (the guide walked from there, so the way is passable),
  /// by the free move within v_max that gets nearest it (at the camera's level); (nu, nv)
  /// stays put if none.
  void breadcrumb(double& nu, double& nv) {
    const TargetState* mark = nullptr;
    for (std::size_t b = seen.size(); b-- > 0 && seen.size() - b <= 3000;)
      if (sees(cam_u_m, cam_v_m, cam_h, seen[b].u_m, seen[b].v_m)) {
        mark = &seen[b];
        break;
      }
    double best = mark ? std::hypot(cam_u_m - mark->u_m, cam_v_m - mark->v_m) : 0;
    nu = cam_u_m, nv = cam_v_m;
    if (!mark) return;
    for (int q = 0; q < 16; ++q) {  // 16 directions at full speed
      const double a = q * M_PI / 8, u = cam_u_m + step_m * std::cos(a), v = cam_v_m + step_m * std::sin(a);
      if (!cameraFree(u, v)) continue;
      const double d = std::hypot(u - mark->u_m, v - mark->v_m);
      if (d < best - 1e-12 && moveWithinLimit(u - cam_u_m, v - cam_v_m, step_limit)) best = d, nu = u, nv = v;
    }
  }

  /// Step k as executed: where the camera is, against the real guide, recorded in st. When
  /// the layout changed over the camera, the way out is chosen; false (message set) if none.
  bool record(const TargetState& guide, bool world_changed, CameraStep& s) {
    s.u_m = cam_u_m, s.v_m = cam_v_m, s.h = cam_h, s.h_m = h_count > 1 ? slice_axes.hOf(cam_h) : p.h_min_m;
    relativeTo(guide, cam_u_m, cam_v_m, s.l_m, s.alpha_rad);
    nearestIndices(s.l_m, s.alpha_rad, s.i, s.j);
    // With levels: the body at the camera radius (what receding.h promises), in the columns.
    const bool free_now = in3d ? current->bodyFree3d(cam_u_m, cam_v_m, s.h_m) : cameraFree(cam_u_m, cam_v_m);
    if (world_changed) {
      // A box appeared over the camera where it stands (or over it while it was leaving
      // one): it leaves (receding.h's guarantee), by a way out chosen now. The camera is
      // free at every other step (each move is checked in the layout in force).
      escaping = !free_now;
      if (escaping && !chooseExit(guide)) {
        st.caught_step = k, st.caught_u_m = cam_u_m, st.caught_v_m = cam_v_m;
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "at step %d an obstacle appeared over the camera at (%.2f, %.2f) and no free position can be "
                      "reached from there without crossing an obstacle that was there before",
                      k, cam_u_m, cam_v_m);
        message = buf;
        return false;
      }
    } else if (escaping && cam_u_m == exit_u && cam_v_m == exit_v) {
      escaping = false;  // out: at the exit (free: the layout has not changed since it was chosen)
    }
    if (free_now && !escaping) free_sight = current;
    // Else (not free, not leaving) a move was not checked against the layout in force: the
    // exact audit after planning (pipeline.cpp) reports it; the step is recorded as it is.
    s.legal = free_now && sees(cam_u_m, cam_v_m, cam_h, guide.u_m, guide.v_m);
    st.occluded.push_back(s.legal ? 0 : 1);
    st.escaping.push_back(escaping ? 1 : 0);
    st.escape_steps += escaping;
    run = s.legal ? 0 : run + 1;
    st.occluded_steps += !s.legal;
    st.longest_occlusion_steps = std::max(st.longest_occlusion_steps, run);
    return true;
  }

  /// Leaving a box that appeared over the camera: a full-speed move along the straight line
  /// to the exit, the last one shorter.
  void escapeMove() {
    const double du = exit_u - cam_u_m, dv = exit_v - cam_v_m, rest_m = std::hypot(du, dv);
    const double nu = rest_m <= step_m ? exit_u : cam_u_m + du / rest_m * step_m;
    const double nv = rest_m <= step_m ? exit_v : cam_v_m + dv / rest_m * step_m;
    assert(moveWithinLimit(nu - cam_u_m, nv - cam_v_m, step_limit));
    cam_u_m = nu, cam_v_m = nv;
    kept_path.clear(), kept_prediction.clear();
    st.window_used.push_back(0);
  }

  /// The window searched at this step [steps], and the guide predicted over it (predicted).
  int windowSteps(int steps_left) {
    const int ahead = steps_left < 0 ? std::max(window, rp.max_window) : steps_left;  // unknown end: the largest window
    int window_steps = std::max(1, std::min(window > 0 ? window : ahead, ahead));
    predictor.predict(seen, window_steps, p.dt_s, predicted);
    if (rp.window == 0 && rp.budget_us <= 0) {
      // The whole-tour window ends where the predicted guide would stand in an obstacle or
      // off the map: it cannot walk there, and no camera sees it there, so a search past it
      // could only spend max_expansions and fail (constant turn runs into a wall within
      // tens of metres; the rest of a tour is hundreds of steps).
      const OccupancyGrid& g = current->grid();
      for (int m = 0; m < window_steps; ++m) {
        const int ci = g.cellU(predicted[static_cast<std::size_t>(m)].u_m), cj = g.cellV(predicted[static_cast<std::size_t>(m)].v_m);
        if (!g.inside(ci, cj) || g.isBlocked(ci, cj)) {
          window_steps = std::max(1, m);
          break;
        }
      }
      predicted.resize(static_cast<std::size_t>(window_steps));
    }
    return window_steps;
  }

  /// Whole-tour window, same prediction as last step: the kept path still holds, and the
  /// camera moves along it (true). (Kept while it is merely legal for a new prediction, it
  /// cost an O(window) check a step and lost the guide more often than searching again:
  /// bench horizon, demo, 98.8 % in view against 99.7 %.)
  bool followKeptPath(int window_steps) {
    if (rp.window == 0 && rp.budget_us <= 0 && kept_path.size() >= static_cast<std::size_t>(window_steps) + 1 &&
        kept_prediction.size() == kept_path.size()) {  // kept at the last step: from the step now executed on
      bool same = true;
      for (int m = 0; m < window_steps && same; ++m) {
        const TargetState &a = kept_prediction[static_cast<std::size_t>(m) + 1], &b = predicted[static_cast<std::size_t>(m)];
        same = a.u_m == b.u_m && a.v_m == b.v_m && a.heading_rad == b.heading_rad;
      }
      if (same) {
        kept_path.erase(kept_path.begin());
        kept_prediction.erase(kept_prediction.begin());
        cam_u_m = kept_path[0].u_m, cam_v_m = kept_path[0].v_m, cam_h = kept_path[0].h;
        ++st.reused_steps;
        return true;
      }
    }
    return false;
  }

  /// Best-first over the window's CT'' from the camera's real position (within the step's
  /// time budget, from t0): the camera moves to the first configuration of the best path
  /// found or, with no legal first move, as recover (else breadcrumb) says.
  void searchWindow(const TargetState& guide, int window_steps, std::chrono::steady_clock::time_point t0) {
    kept_path.clear(), kept_prediction.clear();
    window_target.assign(1, guide);
    window_target.insert(window_target.end(), predicted.begin(), predicted.end());
    const CTSpace ct = makeCTSpace(window_steps + 1, p);
    const Legality legality(*current, window_target, ct);
    double l_now, a_now;
    relativeTo(guide, cam_u_m, cam_v_m, l_now, a_now);
    int i0, j0;
    nearestIndices(l_now, a_now, i0, j0);
    cells.begin(static_cast<std::size_t>(window_steps + 1) * slice_cells);
    std::size_t exact = 0;
    auto cellAt = [&](int m, int i, int j, int h) -> WindowCells::Cell& {
      return cells.at(static_cast<uint32_t>(ct.index(m, h * l_count + i, j)));
    };
    auto legalAt = [&](WindowCells::Cell& c, int m, int i, int j, int h) {
      if (c.legality == 0) {
        ++legality_checks;
        c.legality = legality.evaluate(m, i, j, &exact, h) ? 1 : 2;
      }
      return c.legality == 1;
    };
    auto termsOf = [&](int m, int i, int j, int h, double f4_m) {
      const ViewPreference pref = preferenceAt(prefs, (k + m) * p.dt_s, p);
      double f = pref.w[0] * double(window_steps - m) / window_steps + pref.w[1] * std::fabs(ct.lOf(i) - pref.l0_m) * inv_l +
                 pref.w[2] * std::fabs(ct.alphaOf(j) - pref.alpha0_rad) * inv_a +
                 (f4_range > 0 ? pref.w[3] * f4_m / f4_range : 0.0);
      if (h_count > 1) f += pref.w5 * std::fabs(ct.hOf(h) - pref.h0_m) * inv_h;  // f5
      return f;
    };
    // The window's last slice: the share of the 8 neighbours at the same level that are illegal.
    auto marginAt = [&](int m, int i, int j, int h) {
      int illegal = 0;
      for (int q = 1; q < kMoves; ++q) {
        const int ni = i + kDi[q], nj = j + kDj[q];
        if (ni < 0 || nj < 0 || ni >= l_count || nj >= alpha_count) {
          ++illegal;
          continue;
        }
        illegal += !legalAt(cellAt(m, ni, nj, h), m, ni, nj, h);
      }
      return rp.margin_weight * illegal / 8.0;
    };
    // f4 of a move from (l_a, α_a) at slice m − 1 to (l_b, α_b) at m, as p.f4 says; with
    // levels a level change (dh) adds its step to the distance (f4Distance).
    auto f4Of = [&](double l_a, double a_a, double l_b, double a_b, double moved_m, int dh) {
      if (h_count == 1)
        return p.f4 == F4Mode::World ? moved_m * f4_range / (p.v_max_mps * p.dt_s) : guideFrameDistance(l_a, a_a, l_b, a_b);
      const double d = p.f4 == F4Mode::World ? moved_m : guideFrameDistance(l_a, a_a, l_b, a_b);
      return dh ? std::hypot(d, p.h_step_m) : d;
    };
    auto push = [&](int m, int i, int j, int h, uint8_t move, double f4_m) {
      WindowCells::Cell& c = cellAt(m, i, j, h);
      if (c.move != 255) return;
      c.move = move;
      double f = termsOf(m, i, j, h, f4_m);
      if (m == window_steps) f += marginAt(m, i, j, h);
      open.push_back(openKey(static_cast<float>(f), static_cast<uint32_t>(ct.index(m, h * l_count + i, j))));
      std::push_heap(open.begin(), open.end(), std::greater<uint64_t>());
    };
    // Slice 1: the moves from the camera's real position, v_max exact in the world.
    open.clear();
    for (int q = 0; q < movesOf(ct); ++q) {
      const int pm = q % kMoves, dh = kDh[q / kMoves], i = i0 + kDi[pm], j = j0 + kDj[pm], h = cam_h + dh;
      if (i < 0 || j < 0 || h < 0 || i >= l_count || j >= alpha_count || h >= h_count) continue;
      double u, v;
      legality.observerAt(1, i, j, u, v);
      const double moved = std::hypot(u - cam_u_m, v - cam_v_m);
      WindowCells::Cell& c = cellAt(1, i, j, h);
      if (!moveWithinLimit(u - cam_u_m, v - cam_v_m, step_limit) || !legalAt(c, 1, i, j, h) ||
          !firstMoveFree(legality, i, j, h, u, v))
        continue;
      push(1, i, j, h, static_cast<uint8_t>(q), f4Of(l_now, a_now, ct.lOf(i), ct.alphaOf(j), moved, dh));
    }
    uint32_t goal = UINT32_MAX, best = UINT32_MAX;
    int best_m = 0;
    std::size_t expansions = 0;
    const double budget_us = rp.budget_us;
    while (!open.empty() && expansions < rp.max_expansions) {
      if (budget_us > 0 && (expansions & 3) == 3 &&
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() > budget_us)
        break;
      std::pop_heap(open.begin(), open.end(), std::greater<uint64_t>());
      const uint32_t idx = static_cast<uint32_t>(open.back());
      open.pop_back();
      ++expansions;
      const int m = static_cast<int>(idx / slice_cells);
      int h, i, j;
      cellOf(idx, m, h, i, j);
      if (m > best_m) best_m = m, best = idx;  // the deepest first reached: its f was the least there
      if (m == window_steps) {
        goal = idx;
        break;
      }
      double u, v;
      legality.observerAt(m, i, j, u, v);
      forEachNewMove(legality, ct, m, i, j, h, u, v,
                     [&](int q, int ni, int nj, int nh, WindowCells::Cell& c, double nu, double nv) {
                       if (!legalAt(c, m + 1, ni, nj, nh) || !levelChangeFree(legality, m, i, j, h, ni, nj, nh)) return;
                       const double moved = std::hypot(nu - u, nv - v);
                       push(m + 1, ni, nj, nh, static_cast<uint8_t>(q),
                            f4Of(ct.lOf(i), ct.alphaOf(j), ct.lOf(ni), ct.alphaOf(nj), moved, nh - h));
                     });
    }
    st.expansions += expansions;
    cells_visited += expansions;
    exact_los_tests += exact;
    const uint32_t end = goal != UINT32_MAX ? goal : best;
    if (end != UINT32_MAX) {
      executeFirstMove(legality, ct, end, goal != UINT32_MAX);
    } else {
      // No legal first move: the least bad one (recover).
      ++st.fallback_steps;
      double nu = cam_u_m, nv = cam_v_m;
      int nh = cam_h;
      if (!recover(legality, ct, window_steps, i0, j0, nu, nv, nh)) breadcrumb(nu, nv);
      cam_u_m = nu, cam_v_m = nv, cam_h = nh;
    }
  }

  /// The path the window search found, back from its last cell `end` to slice 1: that
  /// configuration is the step executed. A whole-tour window's path to its end (reached) is
  /// kept with the prediction it was planned on.
  void executeFirstMove(const Legality& legality, const CTSpace& ct, uint32_t end, bool reached) {
    std::vector<Place> path;  // slices m .. 1
    uint32_t idx = end;
    for (;;) {
      const int m = static_cast<int>(idx / slice_cells);
      int h, i, j;
      cellOf(idx, m, h, i, j);
      double u, v;
      legality.observerAt(m, i, j, u, v);
      path.push_back({u, v, h});
      if (m == 1) break;
      idx = previousCell(ct, idx, m, cells.at(idx).move);
    }
    cam_u_m = path.back().u_m, cam_v_m = path.back().v_m, cam_h = path.back().h;
    if (rp.window == 0 && rp.budget_us <= 0 && reached) {
      // A path to the window's end (the tour's, or where the prediction runs into an
      // obstacle): kept (slices 1..W, steps k + 1 .. k + W, W = window_steps) with the
      // prediction it was planned on.
      kept_path.assign(path.rbegin(), path.rend());
      kept_prediction = predicted;
    }
  }

  std::optional<CameraStep> step(const TargetState& guide, int steps_left) {
    if (!message.empty()) return std::nullopt;
    // The layout in force at the step about to be executed (a box may appear at step 0).
    bool world_changed = false;
    while (in_force + 1 < sights.size() && sights[in_force + 1].from_step <= k + 1) {
      current = sights[++in_force].sight;
      kept_path.clear(), kept_prediction.clear();  // planned in a world that changed
      world_changed = true;
    }
    if (k < 0 && !start(guide)) {
      message = "no legal camera configuration at the start";
      return std::nullopt;
    }
    ++k;
    seen.push_back(guide);
    const auto t0 = std::chrono::steady_clock::now();
    CameraStep s;
    if (!record(guide, world_changed, s)) return std::nullopt;
    if (steps_left == 0) return s;
    if (escaping) {
      escapeMove();
      st.step_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
      return s;
    }
    const int window_steps = windowSteps(steps_left);
    st.window_used.push_back(window_steps);
    if (followKeptPath(window_steps)) {
      st.step_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
      return s;
    }
    searchWindow(guide, window_steps, t0);
    const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    st.step_us.push_back(us);
    if (rp.budget_us > 0) {  // anytime: the window follows the budget
      if (us < rp.budget_us / 2 && window < rp.max_window) ++window;
      else if (us > rp.budget_us && window > 1) --window;
      if (window <= 0) window = 1;
    }
    return s;
  }
};

RecedingCamera::RecedingCamera(std::vector<SightChange> sights, const ObserverParams& p, std::vector<ViewPreference> prefs,
                               const RecedingParams& rp, GuidePredictor& predictor)
    : impl_(std::make_unique<Impl>(std::move(sights), p, std::move(prefs), rp, predictor)) {}
RecedingCamera::~RecedingCamera() = default;
std::optional<CameraStep> RecedingCamera::step(const TargetState& guide, int steps_left) { return impl_->step(guide, steps_left); }
const RecedingStats& RecedingCamera::stats() const { return impl_->st; }
std::size_t RecedingCamera::cellsVisited() const { return impl_->cells_visited; }
std::size_t RecedingCamera::legalityChecks() const { return impl_->legality_checks; }
std::size_t RecedingCamera::exactLosTests() const { return impl_->exact_los_tests; }
const std::string& RecedingCamera::message() const { return impl_->message; }

CameraPlan planReceding(const std::vector<SightChange>& sights, const std::vector<TargetState>& actual, const ObserverParams& p,
                        const std::vector<ViewPreference>& prefs, const RecedingParams& rp, GuidePredictor& predictor,
                        RecedingStats* stats) {
  const auto t_start = std::chrono::steady_clock::now();
  CameraPlan plan;
  plan.kind = PlannerKind::Receding;
  if (!checkRecedingRequest(sights, actual, p, prefs, rp, plan)) {
    if (stats) *stats = RecedingStats{};
    return plan;
  }
  const int N = static_cast<int>(actual.size());
  RecedingCamera camera(sights, p, prefs, rp, predictor);
  for (int k = 0; k < N; ++k) {
    const std::optional<CameraStep> s = camera.step(actual[static_cast<std::size_t>(k)], N - 1 - k);
    if (!s) {  // no legal start (step 0), or a box shut the camera in (caught_step)
      plan.status = CameraStatus::NoPath;
      plan.fail_step = k;
      plan.message = camera.message();
      if (stats) *stats = camera.stats();
      return plan;
    }
    plan.steps.push_back(*s);
  }
  const RecedingStats& st = camera.stats();
  if (stats) *stats = st;
  plan.cells_visited = camera.cellsVisited();
  plan.legality_checks = camera.legalityChecks();
  plan.exact_los_tests = camera.exactLosTests();
  plan.status = CameraStatus::Found;
  plan.found = true;
  plan.occluded_steps = st.occluded_steps;
  sumCameraCost(plan, prefs, p);
  plan.plan_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return plan;
}

}  // namespace tourgen
